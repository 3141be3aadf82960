"""The simulation loop: grains in a (possibly shaken) box, advanced by a compiled kernel.

One step, in this order (see :mod:`vibrobed.engines.soft.kernels.integrators`):

    predict → neighbour list (rebuilt at chunk start and when a grain moved more
    than skin/2) → forces at the predicted state → correct → accumulate ⟨z⟩, ⟨v²⟩.

Python calls the kernel once per chunk of steps (``advance``) and observers run
between chunks, never inside the hot loop. Everything is in the container frame:
positions are measured from the bottom-left corner of the box, velocities relative
to the box.
"""

from __future__ import annotations

import math

import numpy as np

from vibrobed.contact.model import ContactModel
from vibrobed.contact.params import ContactParameters
from vibrobed.container import Container
from vibrobed.engines.base import ChunkStats, EngineError, StepClock, TimeAverages
from vibrobed.engines.soft import kernels as engine

INTEGRATORS = tuple(engine.INTEGRATORS)
_ERROR_TEXT = {int(k): v for k, v in engine.ERROR_TEXT.items()}


class SimulationError(EngineError):
    """The soft integration blew up; says when (time, step) and which grain (``code``: a soft-engine ``Error``)."""

    def __init__(self, code: int, step: int, time: float, grain: int, other: int, detail: str = ""):
        self.code = engine.Error(code)
        self.step = step
        self.time = time
        self.grain = grain
        self.other = other
        what = _ERROR_TEXT.get(code, f"error {code}")
        who = f"grain {grain}" + (f" (with grain {other})" if code == engine.Error.OVERLAP else "")
        msg = f"simulation blew up at t = {time:.6g} cs (step {step}): {who} {what}"
        if detail:
            msg += f"; {detail}"
        super().__init__(msg)


class Simulation(StepClock, TimeAverages):
    """Disks in a box, integrated by Gear-5 (default) or velocity Verlet, with any contact model.

    Parameters
    ----------
    positions, velocities : (N, 2) arrays [mm], [mm/cs], container frame
        (x from the left wall, z from the bottom).
    contact : a :class:`~vibrobed.contact.model.ContactModel` (law, friction, rotation), or
        the paper's linear constants as :class:`~vibrobed.contact.params.ContactParameters`.
    container : box width and vibration.
    dt : time step [cs].
    diameter : d0 [mm]; gravity : g [mm/cs²] (0 switches it off).
    diameters : (N,) grain diameters [mm] (polydisperse bed; masses ∝ d², m = 1 at d0);
        None: all d0.
    angular_velocities : (N,) [rad/cs] (rotation only; default 0).
    integrator : "gear5" or "verlet".
    clip_normal : clip attractive normal forces to zero (off in the paper's model).
    skin : Verlet-list skin [mm].
    step : initial step number; the time is ``step * dt``.
    """

    def __init__(
        self,
        positions,
        velocities=None,
        *,
        contact: ContactModel | ContactParameters,
        container: Container,
        dt: float,
        diameter: float = 2.0,
        gravity: float = 1.0,
        diameters=None,
        angular_velocities=None,
        integrator: str = "gear5",
        clip_normal: bool = False,
        skin: float = 0.2,
        step: int = 0,
    ):
        pos = np.asarray(positions, dtype=np.float64)
        if pos.ndim != 2 or pos.shape[1] != 2 or pos.shape[0] < 1:
            raise ValueError(f"positions must have shape (N, 2) with N >= 1, got {pos.shape}")
        vel = np.zeros_like(pos) if velocities is None else np.asarray(velocities, dtype=np.float64)
        if vel.shape != pos.shape:
            raise ValueError(f"velocities must have shape {pos.shape}, got {vel.shape}")
        if not (np.all(np.isfinite(pos)) and np.all(np.isfinite(vel))):
            raise ValueError("positions and velocities must be finite")
        if integrator not in engine.INTEGRATORS:
            raise ValueError(f"integrator must be one of {INTEGRATORS}, got {integrator!r}")
        if not dt > 0:
            raise ValueError("dt must be > 0")
        n = pos.shape[0]
        self.n = n
        self.diameter = float(diameter)
        self.gravity = float(gravity)
        self.integrator = integrator
        self.skin = float(skin)
        self.dt = float(dt)
        self.step = int(step)
        self.container = container
        self._set_model(contact, clip_normal)
        self.poly = diameters is not None
        self.has_history = self.model.has_history
        self._set_grains(diameters)
        self._kernels = engine.make_kernels(self.model.law_id, self.model.coulomb, self.rotation, self.poly,
                                            self.has_history, self.model.wall_modes)
        self._kernel = getattr(self._kernels, integrator)
        self._params = self._make_params()
        cap_pairs = 8 * n + 16
        ncx = max(1, int(container.width / (self.diameter + self.skin)))
        # 32-bit indices: the pair loops stream them every step, and at 10^5 grains
        # their memory traffic, not arithmetic, sets the speed
        self._lists = engine.new_lists(n, cap_pairs, max(4 * n, 4 * ncx) + 64)
        self._report = np.zeros(1, engine.REPORT)
        nc = 3 if self.rotation else 2
        self._acc = np.zeros((nc, n))
        self.obs = np.zeros(4)
        self.g = np.zeros((6, nc, n))
        self.g[0, :2] = pos.T
        self.g[1, :2] = vel.T
        if self.rotation and angular_velocities is not None:
            w = np.asarray(angular_velocities, dtype=np.float64)
            if w.shape != (n,) or not np.all(np.isfinite(w)):
                raise ValueError(f"angular_velocities must be {n} finite values")
            self.g[1, 2] = w
        self._kernels.accelerations_at(self.g, self.g[1], self.time, self._params, self._lists, self._grains,
                                       self._acc, self._report)
        self._raise_on_error(self.step)
        self.g[2] = self._acc
        self.g[3] = 0.0
        if integrator == "gear5":
            self.g[1] *= self.dt
            self.g[2] *= 0.5 * self.dt**2
        r = self._report[0]
        self.last = ChunkStats(int(r["pair_contacts"]), int(r["wall_contacts"]), 0)

    # -- parameters ---------------------------------------------------------------
    def _set_model(self, contact, clip_normal: bool) -> None:
        """The contact model and its kernel constants; the paper's linear constants stand for the linear law."""
        if isinstance(contact, ContactParameters):
            self.model = ContactModel(wall_factor=contact.wall_dissipation_factor,
                                      wall_tangential_factor=contact.wall_tangential_factor,
                                      clip_normal=bool(clip_normal))
            self._constants = contact.kernel_constants()
        elif isinstance(contact, ContactModel):
            self.model = contact if not clip_normal else ContactModel(**{**contact.__dict__, "clip_normal": True})
            self._constants = contact.constants()
        else:
            raise TypeError("contact must be a ContactModel or ContactParameters")
        self.contact = contact
        self.clip_normal = self.model.clip_normal
        self.rotation = bool(self.model.rotation)

    def _set_grains(self, diameters) -> None:
        d0 = self.diameter
        if diameters is None:
            rad = np.full(1, 0.5 * d0)
            mass = np.ones(1)
        else:
            d = np.asarray(diameters, dtype=np.float64)
            if d.shape != (self.n,) or not np.all(np.isfinite(d) & (d > 0)):
                raise ValueError(f"diameters must be {self.n} finite values > 0")
            rad = 0.5 * d
            mass = (d / d0) ** 2
        inertia = mass * (2.0 * rad) ** 2 / 8.0  # solid disk: I = m d²/8
        self.radii = rad if rad.size == self.n else np.full(self.n, rad[0])
        self.masses = mass if mass.size == self.n else np.full(self.n, mass[0])
        self._grains = engine.Grains(rad=rad, inv_mass=1.0 / mass, inv_inertia=1.0 / inertia)
        self.max_diameter = float(2.0 * rad.max())

    def _make_params(self) -> engine.Params:
        """The kernel parameters: the law's constants (by field name; a law field it does not set is 0), the
        walls' factors, friction, geometry, gravity, drive and step."""
        still = self.container.still
        common = dict(
            side_factor=float(self.model.wall_factor), side_factor_t=float(self.model.side_tangential_factor),
            friction=float(self.model.friction or 0.0), kt_ratio=float(self.model.tangential_stiffness_ratio),
            side_friction=self.model.side_coulomb[1], bottom_friction=self.model.bottom_coulomb[1],
            diam=self.diameter, width=float(self.container.width), skin=self.skin,
            cutoff=self.max_diameter + self.skin, floor=0.0 if self.clip_normal else -math.inf, grav=self.gravity,
            acc_amp=0.0 if still else float(self.container.acceleration_amplitude), omega=float(self.container.omega),
            dt=self.dt,
        )
        law_fields = [f for f in engine.Params._fields if f not in common and f != "ct_side"]
        unknown = set(self._constants) - set(law_fields)
        if unknown:
            raise ValueError(f"contact law {self.model.law!r}: {sorted(unknown)} are not law fields of the kernel parameters")
        law = {f: self._constants.get(f, 0.0) for f in law_fields}
        return engine.Params(**law, **common, ct_side=common["side_factor_t"] * law["ct_wall"])

    def set_container(self, container: Container, step: int = 0) -> None:
        """Change the vibration (same width) and restart the clock at ``step``."""
        if container.width != self.container.width:
            raise ValueError("the container width cannot change during a simulation")
        self.container = container
        self.step = int(step)
        self._params = self._make_params()
        self._invalidate_list()

    def set_dt(self, dt: float) -> None:
        """Change the time step, rescaling the Gear derivatives exactly (g[k] ∝ dt^k)."""
        if self.integrator == "gear5":
            ratio = dt / self.dt
            for k in range(1, 6):
                self.g[k] *= ratio**k
        self.dt = float(dt)
        self._params = self._make_params()
        self._invalidate_list()

    def _invalidate_list(self) -> None:
        """Rebuild the pair list before the next step.

        Otherwise the list carries over from one ``advance`` to the next (it is rebuilt
        only when a grain has moved more than skin/2), so a chunk boundary costs no
        rebuild. A new phase (container or time step changed, state set without a
        list) starts from a fresh list, so a phase's result does not depend on how its
        starting state was obtained (computed or loaded from a cache). The contacts'
        history is carried into the new list by grain pair.
        """
        self._lists.stale[0] = 1

    # -- stepping -----------------------------------------------------------------
    def advance(self, n_steps: int) -> ChunkStats:
        """Advance by ``n_steps`` steps; raise :class:`SimulationError` on a blow-up."""
        if n_steps <= 0:
            return self.last
        self._lists.rebuilds[0] = 0
        self._report[0] = 0
        self._kernel(self.g, int(n_steps), self.step, self._params, self._lists, self._grains, self._acc, self.obs,
                     self._report)
        r = self._report[0]
        if r["status"] != 0:
            self.step += int(r["done"])
            self._raise_on_error(int(r["step"]))
        self.step += int(n_steps)
        self.last = ChunkStats(int(r["pair_contacts"]), int(r["wall_contacts"]), int(r["rebuilds"]))
        return self.last

    def _raise_on_error(self, step: int) -> None:
        r = self._report[0]
        code = int(r["status"])
        if code == 0:
            return
        grain, other = int(r["grain"]), int(r["other"])
        x, z = self.g[0, 0, grain], self.g[0, 1, grain]
        raise SimulationError(code, step, step * self.dt, grain, other, f"its centre is at x = {x:.6g}, z = {z:.6g} mm")

    # -- state --------------------------------------------------------------------
    @property
    def positions(self) -> np.ndarray:
        """(N, 2) positions in the container frame [mm]."""
        return self.g[0, :2].T.copy()

    @property
    def velocities(self) -> np.ndarray:
        """(N, 2) velocities relative to the container [mm/cs]."""
        v = self.g[1, :2].T.copy()
        return v / self.dt if self.integrator == "gear5" else v

    @property
    def angular_velocities(self) -> np.ndarray:
        """(N,) angular velocities [rad/cs], counter-clockwise in the (x, z) plane (zeros without rotation)."""
        if not self.rotation:
            return np.zeros(self.n)
        w = self.g[1, 2].copy()
        return w / self.dt if self.integrator == "gear5" else w

    def kinetic_energy(self) -> float:
        """Translational kinetic energy in the container frame [m0 mm²/cs²] (per unit grain mass for equal grains)."""
        v = self.velocities
        return 0.5 * float(np.sum(self.masses[:, None] * v * v))

    def rotational_energy(self) -> float:
        """Rotational kinetic energy ½ Σ I ω² [m0 mm²/cs²]."""
        w = self.angular_velocities
        inertia = self.masses * (2.0 * self.radii) ** 2 / 8.0
        return 0.5 * float(np.sum(inertia * w * w))

    def mean_height(self) -> float:
        """Centre-of-mass height above the bottom [mm] (the grains' mean height)."""
        return float(np.mean(self.g[0, 1]))

    def reset_averages(self) -> None:
        self.obs[:] = 0.0

    def diagnostics(self) -> dict:
        """The soft engine adds nothing to a run's summary beyond the contacts in its series."""
        return {}

    def kernel_inputs(self) -> tuple:
        """What the compiled step reads besides the Gear state ``g``, for profilers of a step
        (``benchmarks/speed/profile_step.py``): the neighbour lists, the parameter record and
        a copy of the acceleration buffer. Their layout is the kernels' own and may change
        between versions; checkpoints use :meth:`get_state`."""
        return self._lists, self._params, self._acc.copy()

    def get_state(self) -> dict[str, np.ndarray | int | float]:
        """Everything needed to continue bit-identically (for checkpoints): the Gear or
        Verlet state, clock, accumulated averages, the pair list in use (its order fixes
        the order in which contact forces are summed) and the contacts' history."""
        ls = self._lists
        n_pairs = int(ls.n_pairs[0])
        counts = ls.wall_counts.copy()
        return {
            "g": self.g.copy(), "step": self.step, "dt": self.dt, "obs": self.obs.copy(),
            "pairs": np.stack([ls.pi[:n_pairs], ls.pj[:n_pairs]]), "pair_ref": ls.ref.copy(),
            "walls": ls.cand[: int(counts.sum())].copy(), "wall_counts": counts,
            "list_stale": int(ls.stale[0]), "pair_hist": ls.hist[:, :n_pairs].copy(), "wall_hist": ls.whist.copy(),
        }

    def set_state(self, state) -> None:
        """Set a state from :meth:`get_state`; without its pair list (e.g. only g, step,
        dt, obs) the list is rebuilt before the next step (and the history starts empty)."""
        g = np.asarray(state["g"], dtype=np.float64)
        if g.shape != self.g.shape:
            raise ValueError(f"state has shape {g.shape}, expected {self.g.shape}")
        self.g[...] = g
        self.step = int(state["step"])
        self.dt = float(state["dt"])
        self._params = self._make_params()
        self.obs[:] = np.asarray(state["obs"], dtype=np.float64)
        ls = self._lists
        ls.hist[...] = 0.0
        ls.whist[...] = 0.0
        if "pairs" not in state:
            self._invalidate_list()
            return
        pairs = np.asarray(state["pairs"], dtype=np.int64).reshape(2, -1)
        walls = np.asarray(state["walls"], dtype=np.int64)
        counts = np.asarray(state["wall_counts"], dtype=np.int64)
        n = self.n
        ok = (pairs.shape[1] <= ls.pi.size and walls.size == counts.sum() <= ls.cand.size
              and np.all((pairs >= 0) & (pairs < n)) and np.all((walls >= 0) & (walls < n)))
        if not ok:
            raise ValueError("state has an invalid pair list")
        m = pairs.shape[1]
        ls.n_pairs[0] = m
        ls.pi[:m] = pairs[0]
        ls.pj[:m] = pairs[1]
        ls.ref[...] = np.asarray(state["pair_ref"], dtype=np.float64)
        ls.cand[: walls.size] = walls
        ls.wall_counts[...] = counts
        ls.stale[0] = int(state.get("list_stale", 0))
        if "pair_hist" in state:
            h = np.asarray(state["pair_hist"], dtype=np.float64).reshape(2, -1)
            if h.shape[1] != m:
                raise ValueError("state has a contact history that does not match its pair list")
            ls.hist[:, :m] = h
            ls.whist[...] = np.asarray(state["wall_hist"], dtype=np.float64)
