"""The event-driven hard-disk engine (docs/event-engine.md): the t_c → 0 limit of the paper's model.

Hard disks of diameter d0 collide instantaneously with the rules that the linear
spring–dashpot contact of the soft engine gives in the limit t_c → 0 at fixed ε
(:func:`collision_rules`); the TC model (Luding & McNamara 1998) makes a collision elastic
when either partner collided less than t_c ago. The kernels (:mod:`vibrobed.engines.event.kernels`)
fly every grain exactly in the container frame and process events in time order; they read the
run's constants from one named record (``PARAMS``) and report in another (``REPORT``).

:class:`EventSimulation` has the engine interface the protocol uses (``advance``, ``time``,
``positions``, ``velocities``, ``averages``, ``get_state``/``set_state`` …), like
:class:`vibrobed.engines.soft.simulation.Simulation`. ``advance(n)`` moves the clock to (step + n)·dt by
processing every event up to then and flying every grain there; dt only fixes where the
protocol looks (series, stroboscopic flux), not the accuracy. The time averages ⟨z⟩, ⟨v²⟩,
``|v_cm|²`` are sampled analytically at ``samples_per_period`` fixed times per period.

Only the paper's model is supported: equal disks, the linear law with the viscous
tangential dashpot, no rotation (the config refuses other combinations). The start from a soft
bed (:func:`separate`, :func:`hard_rest_state`) is in :mod:`vibrobed.engines.event.preparation`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from vibrobed.contact.params import ContactParameters
from vibrobed.container import Container
from vibrobed.engines.base import ChunkStats, EngineError, StepClock, TimeAverages
from vibrobed.engines.event import kernels as ev
from vibrobed.engines.event.clock import reduced_phase
from vibrobed.engines.event.kernels.layout import (
    CELL_MARGIN,
    OVERLAP_TOLERANCE,
    ROOT_MIN_STEP,
    ROOT_TOLERANCE,
    ROUNDOFF_ULPS,
    ST_COS,
    ST_REST,
    ST_SIN,
    ST_T0,
    ST_VX,
    ST_VZ,
    ST_W,
    ST_X,
    ST_Z,
    Error,
)
from vibrobed.engines.event.preparation import hard_rest_state, separate  # noqa: F401  (importable from here as before)

DEFAULT_SAMPLES_PER_PERIOD = 2000
# the slots of EventSimulation.totals (int64; kept in a checkpoint as ev_totals)
TOTAL_EVENTS, TOTAL_PAIR, TOTAL_WALL, TOTAL_ELASTIC, TOTAL_REST, TOTAL_WAKE = range(6)


@dataclass(frozen=True)
class CollisionRules:
    """Restitutions of the hard-disk limit (docs/event-engine.md, "Collision rules"): normal ε and tangential
    factor per partner.

    A factor multiplies the relative velocity (normal: −ε; tangential: the factor) of the
    contact point in one collision.
    """

    pair_normal: float
    pair_tangential: float
    bottom_normal: float
    bottom_tangential: float
    side_normal: float
    side_tangential: float
    pair_time: float  # t_c of the pair (the TC model's duration)
    bottom_time: float
    side_time: float

    @classmethod
    def elastic(cls, contact_time: float = 0.0) -> CollisionRules:
        """Every collision elastic and frictionless (for conservation tests)."""
        return cls(1.0, 1.0, 1.0, 1.0, 1.0, 1.0, contact_time, contact_time, contact_time)


def collision_rules(p: ContactParameters) -> CollisionRules:
    """The t_c → 0 limits of the linear contact ``p`` (docs/event-engine.md, "Collision rules"), derived, not
    typed in.

    During a linear contact the normal and tangential motions decouple. Normal: the damped
    oscillator of Eqs. 4–6 gives (t_c, ε) per partner (:mod:`vibrobed.contact.params`). Tangential:
    the relative tangential velocity obeys m_red v̇_t = −D_t m0 v_t, so it decays as
    exp(−(m0/m_red) D_t t) over the contact: exp(−2 D_t t_c) for a pair (m_red = m0/2),
    exp(−D_t t_c,b) at the bottom and exp(−D̃_t t_c,w) at a side wall (m_red = m0,
    D̃_t = wall_factor · D_t, or wall_tangential_factor · D_t). An overdamped wall (t_c = ∞) stops the normal motion (ε = 0)
    and the tangential one too.
    """
    t_p, e_p = p.pair_contact()
    t_b, e_b = p.bottom_contact()
    t_w, e_w = p.side_wall_contact()
    dt = p.tangential_dissipation
    dt_side = p.side_tangential_factor * dt
    return CollisionRules(
        pair_normal=e_p, pair_tangential=math.exp(-2.0 * dt * t_p),
        bottom_normal=e_b, bottom_tangential=math.exp(-dt * t_b) if math.isfinite(t_b) else 0.0,
        side_normal=e_w, side_tangential=math.exp(-dt_side * t_w) if math.isfinite(t_w) else 0.0,
        pair_time=t_p, bottom_time=t_b, side_time=t_w,
    )


class RoughRules(NamedTuple):
    """Rough disks: Coulomb μ at each kind of partner (None or inf: that partner keeps its smooth, viscous rule) and
    the sticking restitution β0 there (:func:`sticking_restitutions`); ``rotation``: the grains spin (I = m d²/8)."""

    mu_pair: float | None
    mu_bottom: float | None
    mu_side: float | None
    beta_pair: float
    beta_bottom: float
    beta_side: float
    rotation: bool


def sticking_restitution(stiffness: float, dashpot: float, tangential_mass: float, contact_time: float) -> float:
    """β0 of a soft contact whose slip sticks on its tangential spring while the normal contact lasts.

    The slip g obeys m_t g'' = −K_t g − c_t m0 g' with g(0) = 0 (the spring starts unstretched), so over the
    contact time t_c its rate is multiplied by e^{−γ t_c} (cos ω_d t_c − (γ/ω_d) sin ω_d t_c), γ = c_t/(2 m_t),
    ω_d² = K_t/m_t − γ² (cosh and sinh where overdamped); β0 = −that factor. ``stiffness`` K_t/m0,
    ``dashpot`` c_t (per m0), ``tangential_mass`` m_t/m0 (1/6 for a pair of disks, 1/3 for a disk on a
    wall), ``contact_time`` the normal contact's duration. The Coulomb cap is left out: it binds where
    F_n → 0 at the contact's ends, which moves β0 by up to 0.006 at μ = 0.5 (lower at a pair and the
    bottom, higher at a side wall)."""
    w2 = stiffness / tangential_mass
    g = dashpot / (2.0 * tangential_mass)
    t = contact_time
    if not math.isfinite(t):
        return 0.0
    if w2 > g * g:
        wd = math.sqrt(w2 - g * g)
        return -math.exp(-g * t) * (math.cos(wd * t) - g / wd * math.sin(wd * t))
    if w2 == g * g:
        return -math.exp(-g * t) * (1.0 - g * t)
    wd = math.sqrt(g * g - w2)
    return -math.exp(-g * t) * (math.cosh(wd * t) - g / wd * math.sinh(wd * t))


def sticking_restitutions(p: ContactParameters, tangential_stiffness_ratio: float = 2.0 / 7.0) -> tuple[float, float, float]:
    """β0 of a sticking impact at a pair, the bottom and a side wall (docs/event-engine.md, "Rough disks"),
    derived from the soft model ``p`` with its tangential spring K_t = ``tangential_stiffness_ratio`` K and
    dashpots D_t (pairs, bottom) and the side walls' D̃_t, over each partner's own contact time."""
    k_t = tangential_stiffness_ratio * p.spring_per_mass
    d_t = p.tangential_dissipation
    return (sticking_restitution(k_t, d_t, 1.0 / 6.0, p.pair_contact()[0]),
            sticking_restitution(k_t, d_t, 1.0 / 3.0, p.bottom_contact()[0]),
            sticking_restitution(k_t, p.side_tangential_factor * d_t, 1.0 / 3.0, p.side_wall_contact()[0]))


class EventSimulation(StepClock, TimeAverages):
    """Hard disks in a (possibly shaken) box, advanced event by event.

    Parameters
    ----------
    positions, velocities : (N, 2) [mm], [mm/cs], container frame; no two grains closer than
        d0 and no grain closer than d0/2 to a wall (see :func:`separate` for a soft bed).
    rules : :class:`CollisionRules`, or :class:`~vibrobed.contact.params.ContactParameters` to derive them.
    tc_time : duration of the TC model [cs] (default: the rules' pair contact time; 0 = off).
    container, dt, diameter, gravity, step : as :class:`vibrobed.engines.soft.simulation.Simulation`.
    samples_per_period : samples of the time averages per vibration period (a still box:
        per ``dt``); independent of t_c.
    max_events_per_period : the event-storm cap (per vibration period; a still box: per cs).
    rough : :class:`RoughRules`: rough disks (Coulomb μ and β0 at the partners that have a μ, rotation or not);
        None: the smooth rules of ``rules`` everywhere.
    """

    def __init__(self, positions, velocities=None, *, rules: CollisionRules | ContactParameters,
                 container: Container, dt: float, diameter: float = 2.0, gravity: float = 1.0,
                 tc_time: float | None = None, samples_per_period: int = DEFAULT_SAMPLES_PER_PERIOD,
                 max_events_per_period: float = 1e8, step: int = 0, height_hint: float | None = None,
                 resting: bool = True, rough: RoughRules | None = None):
        pos = np.asarray(positions, dtype=np.float64)
        if pos.ndim != 2 or pos.shape[1] != 2 or pos.shape[0] < 1:
            raise ValueError(f"positions must have shape (N, 2) with N >= 1, got {pos.shape}")
        vel = np.zeros_like(pos) if velocities is None else np.asarray(velocities, dtype=np.float64)
        if vel.shape != pos.shape or not (np.all(np.isfinite(pos)) and np.all(np.isfinite(vel))):
            raise ValueError("velocities must match positions, and both be finite")
        if not dt > 0:
            raise ValueError("dt must be > 0")
        self.rules = collision_rules(rules) if isinstance(rules, ContactParameters) else rules
        self.tc_time = self.rules.pair_time if tc_time is None else float(tc_time)
        self.n = pos.shape[0]
        self.diameter = float(diameter)
        self.gravity = float(gravity)
        self.dt = float(dt)
        self.step = int(step)
        self.samples_per_period = int(samples_per_period)
        self.max_events_per_period = float(max_events_per_period)
        self.resting = bool(resting)
        self.rough = rough
        self.radii = np.full(self.n, 0.5 * self.diameter)
        self.masses = np.ones(self.n)
        self.max_diameter = self.diameter
        self.container = container
        width = float(container.width)
        self.cell_margin = CELL_MARGIN * self.diameter
        self.nx = max(1, int(width / (self.diameter + 4.0 * self.cell_margin)))
        top = max(float(pos[:, 1].max()), self.diameter) if height_hint is None else float(height_hint)
        self.nz = max(1, int(2.0 * top / self.diameter) + 2)
        self.st = np.zeros((self.n, ev.N_ST))  # one row per grain, columns ST_* (kernels/layout.py)
        self.tlast = np.full(self.n, -np.inf)
        self.count = np.zeros(self.n, np.int64)
        self.cx = np.zeros(self.n, np.int64)
        self.cz = np.zeros(self.n, np.int64)
        self.obs = np.zeros(4)
        self.sample_k = np.zeros(1, np.int64)
        self.totals = np.zeros(6, np.int64)  # TOTAL_*: events popped, pair, wall, elastic collisions, rests, lift-offs
        self._report = ev.new_report()
        self._params_array = ev.new_params()  # what the hot loop takes
        self.P = self._params_array[0]  # the kernels' parameter record (PARAMS; a view), filled by _params
        self._params()
        self._load(pos, vel)
        self.last = ChunkStats(0, 0, 0)
        self.reset_averages()

    # -- set-up ---------------------------------------------------------------------------
    def _params(self) -> None:
        c = self.container
        r = self.rules
        still = c.still
        amp = 0.0 if still else float(c.amplitude)
        omega = 0.0 if still else float(c.omega)
        period = c.period if not still else 1.0
        P = self.P
        P["radius"] = 0.5 * self.diameter
        P["diam"] = self.diameter
        P["width"] = float(c.width)
        P["grav"] = self.gravity
        P["amp"] = amp
        P["omega"] = omega
        P["tc"] = self.tc_time
        P["eps_pair"], P["tan_pair"] = r.pair_normal, r.pair_tangential
        P["eps_bottom"], P["tan_bottom"] = r.bottom_normal, r.bottom_tangential
        P["eps_side"], P["tan_side"] = r.side_normal, r.side_tangential
        P["cell_w"] = float(c.width) / self.nx
        P["cell_h"] = P["cell_w"]
        P["acc_bound"] = max(self.gravity + amp * omega * omega, 1e-300)
        P["overlap_tol"] = OVERLAP_TOLERANCE * self.diameter
        P["sample_dt"] = (period / self.samples_per_period) if not still else self.dt
        P["horizon"] = period if not still else 10.0
        # coordinates carry round-off of their size: a box 1300 d0 wide, 4.5e-13 mm (more than ROOT_TOLERANCE), and a
        # gap computed from them would dip below zero on a separating pair. The size: the width, or twice the bed's
        # depth N d0²/L (fixed by the set-up, so that a restored state gets the same tolerance).
        size = max(float(c.width), 2.0 * self.n * self.diameter**2 / float(c.width))
        P["root_tol"] = max(ROOT_TOLERANCE, ROUNDOFF_ULPS * np.finfo(np.float64).eps * size)
        P["root_min_step"] = ROOT_MIN_STEP
        P["cell_margin"] = self.cell_margin
        P["resting"] = 1 if self.resting else 0
        g = self.rough
        # rough partners (kernels/rough.py); μ < 0: the smooth rule of ``rules`` there
        for part in ("pair", "bottom", "side"):
            mu = None if g is None else getattr(g, f"mu_{part}")
            P[f"mu_{part}"] = -1.0 if mu is None or not math.isfinite(mu) else float(mu)
            P[f"beta_{part}"] = 0.0 if g is None else float(getattr(g, f"beta_{part}"))
        P["inertia"] = 0.125 * self.diameter**2 if g is not None and g.rotation else math.inf  # I/m of a solid disk
        P["nx"] = self.nx
        P["nz"] = self.nz
        self._events_unit = period

    def _load(self, pos, vel) -> None:
        t = self.time
        self.st[:, ST_X] = pos[:, 0]
        self.st[:, ST_Z] = pos[:, 1]
        self.st[:, ST_VX] = vel[:, 0]
        self.st[:, ST_VZ] = vel[:, 1]
        self.st[:, ST_REST] = 0.0
        self._set_clock(t)
        head = np.full(self.nx * self.nz, -1, np.int64)
        nxt = np.full(self.n, -1, np.int64)
        prv = np.full(self.n, -1, np.int64)
        cell = np.zeros(self.n, np.int64)
        ev.place_in_cells(self.st, self.cx, self.cz, head, nxt, prv, cell, self.P)

    def _set_clock(self, t: float) -> None:
        self._set_reference(t)
        ph = float(self.P["phase_ref"])
        self.st[:, ST_T0] = t
        self.st[:, ST_SIN] = math.sin(ph)
        self.st[:, ST_COS] = math.cos(ph)

    def _set_reference(self, t: float) -> None:
        """The kernels' clock reference: t_ref = t and its phase ω t mod 2π, reduced exactly (see
        :mod:`vibrobed.engines.event.clock`)."""
        self.P["t_ref"] = t
        self.P["phase_ref"] = reduced_phase(float(self.P["omega"]), t)

    def set_container(self, container: Container, step: int = 0) -> None:
        """Change the vibration (same width) and restart the clock at ``step``."""
        if container.width != self.container.width:
            raise ValueError("the container width cannot change during a simulation")
        self.container = container
        self.step = int(step)
        self._params()
        self._set_clock(self.time)
        self.reset_averages()

    def set_dt(self, dt: float) -> None:
        """Change the protocol's step (where it looks); the step number is kept."""
        self.dt = float(dt)
        self._params()
        self._set_clock(self.time)

    # -- stepping -----------------------------------------------------------------------
    def advance(self, n_steps: int) -> ChunkStats:
        """Process every event up to (step + n_steps)·dt and fly every grain there."""
        if n_steps <= 0:
            return self.last
        t0, t1 = self.time, (self.step + int(n_steps)) * self.dt
        cap = int(min(self.max_events_per_period * max((t1 - t0) / self._events_unit, 1.0), 2**62))
        self._set_reference(t0)  # a function of the chunk's start alone: a resumed run repeats it
        ev.run_events(self.st, self.tlast, self.count, self.cx, self.cz, t0, t1, cap, self.sample_k,
                      self._params_array, self.obs, self._report)
        rep = ev.read_report(self._report)
        self.totals += (rep.events, rep.pair, rep.wall, rep.elastic, rep.rest, rep.wake)
        if rep.status:
            self._raise(rep)
        self.step += int(n_steps)
        self.last = ChunkStats(rep.pair, rep.wall, 0)
        return self.last

    def _raise(self, rep: ev.Report) -> None:
        """The chunk from ``self.step`` stopped where ``rep`` says: raise its EventError."""
        code = Error(rep.status)
        i, j = rep.grain, rep.other
        t = rep.time
        x, z, _, _ = ev.flight(self.st, i, t, self.P) if 0 <= i < self.n else (math.nan,) * 4
        who = f"grain {i}" + (f" (with grain {j})" if j >= 0 else "")
        event = int(self.totals[TOTAL_EVENTS])
        raise EventError(code, event, self.step, t, i, j,
                         f"event {event} of the run ({rep.events} of the chunk from step {self.step}) at "
                         f"t = {t:.9g} cs: {who} {ev.ERROR_TEXT.get(code, code)}; its centre is at x = {x:.6g}, "
                         f"z = {z:.6g} mm")

    # -- state ------------------------------------------------------------------------------
    @property
    def positions(self) -> np.ndarray:
        """(N, 2) positions [mm], container frame (every grain's record is at the clock time)."""
        return self.st[:, :2].copy()

    @property
    def velocities(self) -> np.ndarray:
        return self.st[:, 2:4].copy()

    @property
    def angular_velocities(self) -> np.ndarray:
        """(N,) spins [1/cs] (rough disks with rotation; zeros otherwise)."""
        return self.st[:, ST_W].copy()

    def kinetic_energy(self) -> float:
        v = self.st[:, 2:4]
        return 0.5 * float(np.sum(v * v))

    def rotational_energy(self) -> float:
        i = float(self.P["inertia"])
        return 0.5 * i * float(np.sum(self.st[:, ST_W] ** 2)) if math.isfinite(i) else 0.0

    def mean_height(self) -> float:
        return float(np.mean(self.st[:, 1]))

    @property
    def collisions(self) -> int:
        """Collisions so far (pairs and walls)."""
        return int(self.totals[TOTAL_PAIR] + self.totals[TOTAL_WALL])

    @property
    def rests(self) -> int:
        """How many times a grain came to rest (resting contacts)."""
        return int(self.totals[TOTAL_REST])

    @property
    def resting_now(self) -> int:
        """Grains at rest on their supports now."""
        return int(np.count_nonzero(self.st[:, ST_REST]))

    @property
    def tc_elastic_fraction(self) -> float:
        """Share of the collisions the TC rule made elastic."""
        n = self.collisions
        return float(self.totals[TOTAL_ELASTIC]) / n if n else math.nan

    def diagnostics(self) -> dict:
        """The run's collisions (pairs and walls, transient included), the share the TC rule made elastic and
        the share that ended at rest, for the summary (``events``, ``tc_elastic_fraction``, ``rest_fraction``)."""
        events = self.collisions
        return {"events": events, "tc_elastic_fraction": self.tc_elastic_fraction,
                "rest_fraction": self.rests / events if events else None}

    def reset_averages(self) -> None:
        """Restart the averages; the next sample is the first grid time after now."""
        self.obs[:] = 0.0
        sdt = float(self.P["sample_dt"])
        self.sample_k[0] = int(math.floor(self.time / sdt + 1e-9)) + 1

    def get_state(self) -> dict[str, np.ndarray | int | float]:
        """The whole event state (the queue is rebuilt from it at every ``advance``; the parameter record is not
        part of it: it follows from the set-up). The keys and layouts are vibrobed 0.2's: its checkpoints restore."""
        return {"ev_st": self.st.copy(), "ev_tlast": self.tlast.copy(), "ev_count": self.count.copy(),
                "ev_cells": np.stack([self.cx, self.cz]), "ev_sample_k": self.sample_k.copy(),
                "ev_totals": self.totals.copy(), "step": self.step, "dt": self.dt, "obs": self.obs.copy()}

    def set_state(self, state) -> None:
        st = np.asarray(state["ev_st"], dtype=np.float64)
        if st.ndim == 2 and st.shape[0] == self.n and st.shape[1] in (ev.N_ST - 2, ev.N_ST - 1):
            # written before resting contacts (no flag) or before rough disks (no spin): flying, not spinning
            st = np.concatenate([st, np.zeros((self.n, ev.N_ST - st.shape[1]))], axis=1)
        if st.shape != self.st.shape:
            raise ValueError(f"state has shape {st.shape}, expected {self.st.shape}")
        self.step = int(state["step"])
        self.dt = float(state["dt"])
        self._params()
        self.st[...] = st
        self.tlast[...] = np.asarray(state["ev_tlast"], dtype=np.float64)
        self.count[...] = np.asarray(state["ev_count"], dtype=np.int64)
        cells = np.asarray(state["ev_cells"], dtype=np.int64)
        self.cx[...] = cells[0]
        self.cz[...] = cells[1]
        self.sample_k[...] = np.asarray(state["ev_sample_k"], dtype=np.int64)
        tot = np.asarray(state["ev_totals"], dtype=np.int64)
        self.totals[...] = 0
        self.totals[: tot.size] = tot
        self.obs[...] = np.asarray(state["obs"], dtype=np.float64)


class EventError(EngineError):
    """An event the engine cannot resolve: overlap, negative time, storm, root finder.

    ``code``: the :class:`~vibrobed.engines.event.kernels.layout.Error` member (101–105, disjoint from the soft
    engine's codes); ``event``: the number of the event where the engine stopped, counted from the start of the
    simulation (``totals[0]``, carried through checkpoints); ``step``: the protocol step the stopped chunk started
    at (the clock stands there: ``advance`` did not move it); ``time`` [cs], ``grain``, ``other`` (−1: none):
    where it stopped.
    """

    def __init__(self, code: Error, event: int, step: int, time: float, grain: int, other: int, detail: str):
        RuntimeError.__init__(self, f"event-driven run stopped: {detail}")
        self.code = code
        self.event = event
        self.step = step
        self.time = time
        self.grain = grain
        self.other = other
