"""Rigid disks by non-smooth contact dynamics (Moreau–Jean time stepping): lasting contacts with Coulomb friction.

The event engine (:mod:`vibrobed.engines.event`) resolves collisions one at a time and holds resting grains with a
rule that fixes them whatever their friction could hold. Contact dynamics (Moreau, Jean) steps rigid disks
instead and, at every step, solves the impulses of all contacts at once: Signorini's condition at the velocity
level with Newton's restitution for impacts, and Coulomb's cone for the friction. A resting grain is held by
exactly the contact impulses that balance it, and slides or rolls where they cannot; a row of touching grains
is one simultaneous problem, not a cascade of binary collisions. The step, the impact law and the solver are
in :mod:`vibrobed.engines.moreau.kernels`; docs/moreau-engine.md tells what it is for and where it is not the
soft model's t_c → 0 limit.

:class:`MoreauSimulation` has the engine interface the protocol uses (:class:`vibrobed.engines.base.Engine`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from vibrobed.container import Container
from vibrobed.engines.base import ChunkStats, EngineError, StepClock, TimeAverages
from vibrobed.engines.moreau import kernels as K

# a contact slower than this many steps' worth of the largest acceleration (g + A0 ω²) is a lasting one
REST_STEPS = 2.0
RELAX = 1.3  # the Gauss–Seidel sweeps' over-relaxation (1: none); 1.3 takes 0.7× the sweeps of 1 (seed 1, 20 periods)
OVERLAP_LIMIT = 0.05  # an overlap deeper than this × d0 stops the run (the solver has lost the contacts)


@dataclass(frozen=True)
class ImpactRules:
    """Per partner (pair, bottom, side wall): Newton's restitution ε, Coulomb μ (inf: no bound, the paper's viscous
    friction) and the slip's restitution b of a sticking impact, u_t⁺ = −b u_t⁻ (β0 of the soft tangential spring
    where μ is finite; minus the viscous factor exp(−D_t t_c …) where it is not)."""

    eps_pair: float
    eps_bottom: float
    eps_side: float
    mu_pair: float
    mu_bottom: float
    mu_side: float
    b_pair: float
    b_bottom: float
    b_side: float

    @classmethod
    def smooth(cls, eps: float = 1.0) -> ImpactRules:
        """Frictionless disks of restitution ``eps`` everywhere."""
        return cls(eps, eps, eps, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


class MoreauError(EngineError):
    """A step the engine could not take: more contacts than it holds, an overlap deeper than OVERLAP_LIMIT · d0, or
    a non-finite state. ``code``: 201–203."""

    def __init__(self, code: int, step: int, time: float, grain: int, other: int, detail: str):
        RuntimeError.__init__(self, f"contact-dynamics run stopped: {detail}")
        self.code = code
        self.step = step
        self.time = time
        self.grain = grain
        self.other = other


ERROR_TEXT = {K.TOO_MANY_CONTACTS: "more contacts than 5 per grain", K.OVERLAP: "an overlap deeper than "
              f"{OVERLAP_LIMIT:g} d0 (the contacts were lost: a smaller step or more sweeps)",
              K.NOT_FINITE: "a position or velocity is not finite"}
WALL_NAME = {K.BOTTOM: "the bottom", K.LEFT: "the left wall", K.RIGHT: "the right wall"}


class MoreauSimulation(StepClock, TimeAverages):
    """Rigid disks in a (possibly shaken) box, advanced by Moreau–Jean steps of ``dt``.

    Parameters
    ----------
    positions, velocities : (N, 2) [mm], [mm/cs], container frame.
    rules : :class:`ImpactRules`.
    container, dt, gravity, step : as :class:`vibrobed.engines.soft.simulation.Simulation` (``dt`` is the step h).
    diameters : (N,) [mm] or a number (equal disks); masses ∝ d² (m0 = 1 at ``diameter``).
    rotation : the disks spin (I = m d²/8); False: they slide only.
    tolerance : a Gauss–Seidel solve ends when no contact's conditions are violated by more than this × (g + A0 ω²) h
        (the speed the largest acceleration gives in one step).
    max_sweeps : at most this many sweeps a step (a step that needs more goes on, counted as not converged).
    """

    def __init__(self, positions, velocities=None, *, rules: ImpactRules, container: Container, dt: float,
                 diameters=2.0, diameter: float = 2.0, gravity: float = 1.0, rotation: bool = False,
                 tolerance: float = 1e-4, max_sweeps: int = 2000, step: int = 0):
        pos = np.asarray(positions, dtype=np.float64)
        if pos.ndim != 2 or pos.shape[1] != 2 or pos.shape[0] < 1:
            raise ValueError(f"positions must have shape (N, 2) with N >= 1, got {pos.shape}")
        vel = np.zeros_like(pos) if velocities is None else np.asarray(velocities, dtype=np.float64)
        if vel.shape != pos.shape or not (np.all(np.isfinite(pos)) and np.all(np.isfinite(vel))):
            raise ValueError("velocities must match positions, and both be finite")
        if not dt > 0:
            raise ValueError("dt must be > 0")
        self.n = pos.shape[0]
        self.rules = rules
        self.diameter = float(diameter)
        self.gravity = float(gravity)
        self.rotation = bool(rotation)
        self.tolerance = float(tolerance)
        self.max_sweeps = int(max_sweeps)
        self.dt = float(dt)
        self.step = int(step)
        d = np.broadcast_to(np.asarray(diameters, dtype=np.float64), (self.n,)).copy()
        self.radii = 0.5 * d
        self.masses = (d / self.diameter) ** 2
        self.max_diameter = float(d.max())
        self.invm = 1.0 / self.masses
        self.invi = 8.0 / (self.masses * d * d) if self.rotation else np.zeros(self.n)
        self.container = container
        self.x = pos.copy()
        self.v = vel.copy()
        self.w = np.zeros(self.n)
        cap = 5 * self.n + 8
        self.keep_keys = np.zeros(cap, np.int64)
        self.keep_pn = np.zeros(cap)
        self.keep_pt = np.zeros(cap)
        self.n_keep = np.zeros(1, np.int64)
        self.obs = np.zeros(4)
        self.totals = np.zeros(6, np.int64)  # steps, impacts, sweeps, steps not converged, plastic steps, their impacts
        self._report = np.zeros(K.N_REPORT, np.int64)
        self.par = np.zeros(K.N_PARAMS)
        self._params()
        self.last = ChunkStats(0, 0, 0)

    def _params(self) -> None:
        c, r, p = self.container, self.rules, self.par
        amp = 0.0 if c.still else float(c.amplitude)
        omega = 0.0 if c.still else float(c.omega)
        a_max = self.gravity + amp * omega * omega
        p[K.P_H] = self.dt
        p[K.P_WIDTH] = float(c.width)
        p[K.P_GRAV] = self.gravity
        p[K.P_AMP] = amp
        p[K.P_OMEGA] = omega
        p[K.P_VREST] = REST_STEPS * a_max * self.dt
        p[K.P_TOL] = self.tolerance * a_max * self.dt
        p[K.P_ITER] = self.max_sweeps
        p[K.P_RELAX] = RELAX
        p[K.P_OVERLAP] = OVERLAP_LIMIT * self.diameter
        p[K.P_CELL] = self.max_diameter
        p[K.P_EPS_PAIR], p[K.P_EPS_BOTTOM], p[K.P_EPS_SIDE] = r.eps_pair, r.eps_bottom, r.eps_side
        p[K.P_MU_PAIR], p[K.P_MU_BOTTOM], p[K.P_MU_SIDE] = r.mu_pair, r.mu_bottom, r.mu_side
        p[K.P_B_PAIR], p[K.P_B_BOTTOM], p[K.P_B_SIDE] = r.b_pair, r.b_bottom, r.b_side

    # -- the protocol's controls ---------------------------------------------------------
    def set_container(self, container: Container, step: int = 0) -> None:
        """Change the vibration (same width) and restart the clock at ``step``."""
        if container.width != self.container.width:
            raise ValueError("the container width cannot change during a simulation")
        self.container = container
        self.step = int(step)
        self._params()
        self.reset_averages()

    def set_dt(self, dt: float) -> None:
        """Change the step h; the step number is kept."""
        self.dt = float(dt)
        self._params()

    def advance(self, n_steps: int) -> ChunkStats:
        """Take ``n_steps`` Moreau–Jean steps."""
        if n_steps <= 0:
            return self.last
        rep = self._report
        K.run_steps(self.x, self.v, self.w, self.radii, self.invm, self.invi, self.par, self.step, int(n_steps),
                    self.obs, self.keep_keys, self.keep_pn, self.keep_pt, self.n_keep, rep)
        self.totals += (rep[K.R_STEPS], rep[K.R_IMPACTS], rep[K.R_SWEEPS], rep[K.R_UNCONVERGED], rep[K.R_PLASTIC],
                        rep[K.R_PLASTIC_IMPACTS])
        self.step += int(rep[K.R_STEPS])
        if rep[K.R_STATUS]:
            code = int(rep[K.R_STATUS])
            i, j = int(rep[K.R_GRAIN]), int(rep[K.R_OTHER])
            who = f"grain {i}" + (f" and {WALL_NAME[j]}" if j < 0 else f" and grain {j}") if code == K.OVERLAP else ""
            raise MoreauError(code, self.step, self.time, i if code == K.OVERLAP else -1,
                              j if code == K.OVERLAP and j >= 0 else -1,
                              f"step {self.step} (t = {self.time:.9g} cs): {ERROR_TEXT[code]}"
                              + (f": {who}" if who else ""))
        self.last = ChunkStats(int(rep[K.R_CONTACTS]), int(rep[K.R_WALLS]), 0)
        return self.last

    # -- state ---------------------------------------------------------------------------
    @property
    def positions(self) -> np.ndarray:
        return self.x.copy()

    @property
    def velocities(self) -> np.ndarray:
        return self.v.copy()

    @property
    def angular_velocities(self) -> np.ndarray:
        return self.w.copy()

    def kinetic_energy(self) -> float:
        return 0.5 * float(np.sum(self.masses[:, None] * self.v * self.v))

    def rotational_energy(self) -> float:
        if not self.rotation:
            return 0.0
        return 0.5 * float(np.sum(self.w * self.w / self.invi))

    def mean_height(self) -> float:
        return float(np.mean(self.x[:, 1]))

    @property
    def impacts(self) -> int:
        """Contacts that began a step approaching faster than the lasting contacts' speed, solved with restitution."""
        return int(self.totals[1])

    @property
    def plastic_impacts(self) -> int:
        """Impacts solved plastic (in :attr:`plastic_steps`)."""
        return int(self.totals[5])

    @property
    def sweeps_per_step(self) -> float:
        """Mean Gauss–Seidel sweeps a step."""
        return float(self.totals[2]) / self.totals[0] if self.totals[0] else math.nan

    @property
    def plastic_steps(self) -> int:
        """Steps whose impacts were solved plastic, because Newton's law at them made energy."""
        return int(self.totals[4])

    @property
    def unconverged_steps(self) -> int:
        """Steps whose solve stopped at ``max_sweeps`` above its tolerance."""
        return int(self.totals[3])

    def diagnostics(self) -> dict:
        """None: a time-stepped engine, its summary counts steps (``impacts``, ``sweeps_per_step`` and
        ``unconverged_steps`` are read from the engine)."""
        return {}

    def reset_averages(self) -> None:
        self.obs[:] = 0.0

    def get_state(self) -> dict:
        """Positions, velocities, spins, the clock, the averages, and the last step's contact impulses (the warm start:
        a resumed run repeats the solves bit for bit)."""
        k = int(self.n_keep[0])
        return {"md_x": self.x.copy(), "md_v": self.v.copy(), "md_w": self.w.copy(), "md_keys": self.keep_keys[:k].copy(),
                "md_pn": self.keep_pn[:k].copy(), "md_pt": self.keep_pt[:k].copy(), "md_totals": self.totals.copy(),
                "step": self.step, "dt": self.dt, "obs": self.obs.copy()}

    def set_state(self, state) -> None:
        x = np.asarray(state["md_x"], dtype=np.float64)
        if x.shape != self.x.shape:
            raise ValueError(f"state has {x.shape[0]} grains, expected {self.n}")
        self.step = int(state["step"])
        self.dt = float(state["dt"])
        self._params()
        self.x[...] = x
        self.v[...] = np.asarray(state["md_v"], dtype=np.float64)
        self.w[...] = np.asarray(state["md_w"], dtype=np.float64)
        keys = np.asarray(state["md_keys"], dtype=np.int64)
        k = keys.size
        self.keep_keys[:k] = keys
        self.keep_pn[:k] = np.asarray(state["md_pn"], dtype=np.float64)
        self.keep_pt[:k] = np.asarray(state["md_pt"], dtype=np.float64)
        self.n_keep[0] = k
        self.totals[...] = np.asarray(state["md_totals"], dtype=np.int64)
        self.obs[...] = np.asarray(state["obs"], dtype=np.float64)
