"""The simulation loop: grains in a (possibly shaken) box, advanced by a compiled kernel.

One step, in this order (see :mod:`vibrobed.engine.integrators`):

    predict → neighbour list (rebuilt at chunk start and when a grain moved more
    than skin/2) → forces at the predicted state → correct → accumulate ⟨z⟩, ⟨v²⟩.

Python calls the kernel once per chunk of steps (``advance``) and observers run
between chunks, never inside the hot loop. Everything is in the container frame:
positions are measured from the bottom-left corner of the box, velocities relative
to the box.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import engine
from .container import Container
from .params import ContactParameters

INTEGRATORS = tuple(engine.INTEGRATORS)

_ERROR_TEXT = {
    1: "position became NaN or infinite",
    2: "went through a lateral wall",
    3: "went through the bottom",
    4: "overlaps another grain by more than d0/2",
    5: "has too many neighbours (neighbour-list capacity exceeded; grains collapsed onto each other)",
}


class SimulationError(RuntimeError):
    """The integration blew up; says when (time, step) and which grain."""

    def __init__(self, code: int, step: int, time: float, grain: int, other: int, detail: str = ""):
        self.code = code
        self.step = step
        self.time = time
        self.grain = grain
        self.other = other
        what = _ERROR_TEXT.get(code, f"error {code}")
        who = f"grain {grain}" + (f" (with grain {other})" if code == 4 else "")
        msg = f"simulation blew up at t = {time:.6g} cs (step {step}): {who} {what}"
        if detail:
            msg += f"; {detail}"
        super().__init__(msg)


@dataclass(frozen=True)
class ChunkStats:
    """What the kernel reports after a chunk."""

    pair_contacts: int
    wall_contacts: int
    rebuilds: int

    @property
    def contacts(self) -> int:
        return self.pair_contacts + self.wall_contacts


class Simulation:
    """Disks of one diameter in a box, integrated by Gear-5 (default) or velocity Verlet.

    Parameters
    ----------
    positions, velocities : (N, 2) arrays [mm], [mm/cs], container frame
        (x from the left wall, z from the bottom).
    contact : the spring–dashpot constants.
    container : box width and vibration.
    dt : time step [cs].
    diameter : d0 [mm]; gravity : g [mm/cs²] (0 switches it off).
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
        contact: ContactParameters,
        container: Container,
        dt: float,
        diameter: float = 2.0,
        gravity: float = 1.0,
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
        self.contact = contact
        self.integrator = integrator
        self.clip_normal = bool(clip_normal)
        self.skin = float(skin)
        self.dt = float(dt)
        self.step = int(step)
        self._kernel = engine.INTEGRATORS[integrator]
        self.prm = np.zeros(engine.N_PRM)
        self.container = container
        self._set_parameters()
        cap_pairs = 8 * n + 16
        # 32-bit indices: the pair loops stream them every step, and at 10^5 grains
        # their memory traffic, not arithmetic, sets the speed
        self._nl_i = np.zeros(cap_pairs, dtype=np.int32)
        self._nl_j = np.zeros(cap_pairs, dtype=np.int32)
        # pairs, rebuilds, wall candidates (left, right, bottom), rebuild-before-the-first-step flag
        self._nl_n = np.zeros(6, dtype=np.int64)
        self._ref = np.zeros((2, n))
        ncx = max(1, int(container.width / (self.diameter + self.skin)))
        self._head = np.zeros(max(4 * n, 4 * ncx) + 64, dtype=np.int64)
        self._nxt = np.zeros(n, dtype=np.int64)
        self._buf = np.zeros((4, cap_pairs))
        self._cidx = np.zeros((3, cap_pairs), dtype=np.int32)  # contact indices; contact flags (bytes); wall candidates
        self._acc = np.zeros((2, n))
        self._info = np.zeros(engine.N_INFO, dtype=np.int64)
        self.obs = np.zeros(4)
        self.g = np.zeros((6, 2, n))
        self.g[0] = pos.T
        self.g[1] = vel.T
        engine.accelerations_at(
            self.g[0, 0], self.g[0, 1], self.g[1, 0], self.g[1, 1], self.time, self.prm,
            self._nl_i, self._nl_j, self._nl_n, self._ref, self._head, self._nxt, self._buf, self._cidx, self._acc, self._info,
        )
        self._raise_on_error(self.step)
        self.g[2] = self._acc
        self.g[3] = 0.0
        if integrator == "gear5":
            self.g[1] *= self.dt
            self.g[2] *= 0.5 * self.dt**2
        self.last = ChunkStats(int(self._info[4]), int(self._info[5]), 0)

    # -- parameters ---------------------------------------------------------------
    def _set_parameters(self) -> None:
        c = self.contact
        p = self.prm
        p[engine.P_K] = c.spring_per_mass
        p[engine.P_DN] = c.normal_dissipation
        p[engine.P_DT] = c.tangential_dissipation
        p[engine.P_WALL] = c.wall_dissipation_factor
        p[engine.P_DIAM] = self.diameter
        p[engine.P_WIDTH] = self.container.width
        p[engine.P_G] = self.gravity
        p[engine.P_ACC_AMP] = 0.0 if self.container.still else self.container.acceleration_amplitude
        p[engine.P_OMEGA] = self.container.omega
        p[engine.P_CLIP] = 1.0 if self.clip_normal else 0.0
        p[engine.P_SKIN] = self.skin

    def set_container(self, container: Container, step: int = 0) -> None:
        """Change the vibration (same width) and restart the clock at ``step``."""
        if container.width != self.container.width:
            raise ValueError("the container width cannot change during a simulation")
        self.container = container
        self.step = int(step)
        self._set_parameters()
        self._invalidate_list()

    def set_dt(self, dt: float) -> None:
        """Change the time step, rescaling the Gear derivatives exactly (g[k] ∝ dt^k)."""
        if self.integrator == "gear5":
            ratio = dt / self.dt
            for k in range(1, 6):
                self.g[k] *= ratio**k
        self.dt = float(dt)
        self._invalidate_list()

    def _invalidate_list(self) -> None:
        """Rebuild the pair list before the next step.

        Otherwise the list carries over from one ``advance`` to the next (it is rebuilt
        only when a grain has moved more than skin/2), so a chunk boundary costs no
        rebuild. A new phase (container or time step changed, state set without a
        list) starts from a fresh list, so a phase's result does not depend on how its
        starting state was obtained (computed or loaded from a cache).
        """
        self._nl_n[5] = 1

    # -- stepping -----------------------------------------------------------------
    def advance(self, n_steps: int) -> ChunkStats:
        """Advance by ``n_steps`` steps; raise :class:`SimulationError` on a blow-up."""
        if n_steps <= 0:
            return self.last
        self._nl_n[1] = 0
        self._kernel(
            self.g, int(n_steps), self.step, self.dt, self.prm, self._nl_i, self._nl_j, self._nl_n,
            self._ref, self._head, self._nxt, self._buf, self._cidx, self._acc, self.obs, self._info,
        )
        info = self._info
        if info[0] != 0:
            self.step += int(info[6])
            self._raise_on_error(int(info[1]))
        self.step += int(n_steps)
        self.last = ChunkStats(int(info[4]), int(info[5]), int(info[7]))
        return self.last

    def _raise_on_error(self, step: int) -> None:
        code = int(self._info[0])
        if code == 0:
            return
        grain, other = int(self._info[2]), int(self._info[3])
        x, z = self.g[0, 0, grain], self.g[0, 1, grain]
        raise SimulationError(code, step, step * self.dt, grain, other, f"its centre is at x = {x:.6g}, z = {z:.6g} mm")

    # -- state --------------------------------------------------------------------
    @property
    def time(self) -> float:
        """Time since the vibration started [cs]."""
        return self.step * self.dt

    @property
    def positions(self) -> np.ndarray:
        """(N, 2) positions in the container frame [mm]."""
        return self.g[0].T.copy()

    @property
    def velocities(self) -> np.ndarray:
        """(N, 2) velocities relative to the container [mm/cs]."""
        v = self.g[1].T.copy()
        return v / self.dt if self.integrator == "gear5" else v

    def lab_positions(self) -> np.ndarray:
        """(N, 2) positions in the lab frame [mm] (z + z0(t))."""
        p = self.positions
        p[:, 1] += self.container.z0(self.time)
        return p

    def kinetic_energy(self) -> float:
        """Kinetic energy in the container frame, per unit grain mass [mm²/cs²]."""
        v = self.velocities
        return 0.5 * float(np.sum(v * v))

    def mean_height(self) -> float:
        """Centre-of-mass height above the bottom [mm]."""
        return float(np.mean(self.g[0, 1]))

    def reset_averages(self) -> None:
        self.obs[:] = 0.0

    def averages(self) -> dict[str, float]:
        """Time averages since the last reset: ⟨h_cm⟩, ⟨v²⟩ (container frame), ``⟨|v_cm|²⟩``."""
        n = self.obs[0]
        if n == 0:
            return {"h_cm": math.nan, "v2": math.nan, "vcm2": math.nan, "steps": 0}
        return {"h_cm": self.obs[1] / n, "v2": self.obs[2] / n, "vcm2": self.obs[3] / n, "steps": int(n)}

    def get_state(self) -> dict[str, np.ndarray | int | float]:
        """Everything needed to continue bit-identically (for checkpoints): the Gear or
        Verlet state, clock, accumulated averages, and the pair list in use (its order
        fixes the order in which contact forces are summed)."""
        n_pairs = int(self._nl_n[0])
        counts = self._nl_n[2:5].copy()
        return {
            "g": self.g.copy(), "step": self.step, "dt": self.dt, "obs": self.obs.copy(),
            "pairs": np.stack([self._nl_i[:n_pairs], self._nl_j[:n_pairs]]), "pair_ref": self._ref.copy(),
            "walls": self._cidx[2, : int(counts.sum())].copy(), "wall_counts": counts,
            "list_stale": int(self._nl_n[5]),
        }

    def set_state(self, state) -> None:
        """Set a state from :meth:`get_state`; without its pair list (e.g. only g, step,
        dt, obs) the list is rebuilt before the next step."""
        g = np.asarray(state["g"], dtype=np.float64)
        if g.shape != self.g.shape:
            raise ValueError(f"state has shape {g.shape}, expected {self.g.shape}")
        self.g[...] = g
        self.step = int(state["step"])
        self.dt = float(state["dt"])
        self.obs[:] = np.asarray(state["obs"], dtype=np.float64)
        if "pairs" not in state:
            self._invalidate_list()
            return
        pairs = np.asarray(state["pairs"], dtype=np.int64).reshape(2, -1)
        walls = np.asarray(state["walls"], dtype=np.int64)
        counts = np.asarray(state["wall_counts"], dtype=np.int64)
        n = self.n
        ok = (pairs.shape[1] <= self._nl_i.size and walls.size == counts.sum() <= self._cidx.shape[1]
              and np.all((pairs >= 0) & (pairs < n)) and np.all((walls >= 0) & (walls < n)))
        if not ok:
            raise ValueError("state has an invalid pair list")
        self._nl_n[0] = pairs.shape[1]
        self._nl_i[: pairs.shape[1]] = pairs[0]
        self._nl_j[: pairs.shape[1]] = pairs[1]
        self._ref[...] = np.asarray(state["pair_ref"], dtype=np.float64)
        self._cidx[2, : walls.size] = walls
        self._nl_n[2:5] = counts
        self._nl_n[5] = int(state.get("list_stale", 0))
