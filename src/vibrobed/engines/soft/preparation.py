"""The soft engine's preparation of a bed: placement, rest, compaction taps, rest again.

Step 1 of the protocol (docs/model.md, "The protocol of a run"): place N grains without
overlap (seeded), let them come to rest in the still container, tap the bed for
``compaction_taps`` periods at ``compaction_alpha`` and let it come to rest again, so that
the rest state is reasonably dense; h_cm0 is then its centre-of-mass height. With a
``prepared_dir`` the settled bed of an identical preparation is reused (it does not depend
on the vibration or the measurement), and a preparation in progress keeps a checkpoint there.
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Callable
from pathlib import Path

import numpy as np

from vibrobed.config.keys import keyed, settings_hash
from vibrobed.container import Container
from vibrobed.engines.base import Prepared
from vibrobed.engines.common import contact_model, grain_diameters
from vibrobed.engines.soft.simulation import Simulation
from vibrobed.files import atomic_savez

# the settings that determine a settled bed (not the vibration, nor the measurement)
PREPARATION_FIELDS = (
    "n_grains", "diameter", "width", "gravity", "restitution", "contact_time", "tangential_ratio", "wall_factor",
    "wall_tangential_factor", "clip_normal", "settle_time", "settle_tolerance", "seed", "integrator", "dt_fraction", "skin",
    "amplitude", "compaction_taps", "compaction_alpha", "contact_law", "reference_velocity", "friction_coefficient",
    "tangential_stiffness_ratio", "rotation", "diameter_spread", "wall_friction", "bottom_friction",
)
# the pair list and the contacts' history in a Simulation state: stored with a settled bed whose
# contacts keep history, so that shaking starts from the same springs with or without the cache
LIST_STATE = ("pairs", "pair_ref", "walls", "wall_counts", "pair_hist", "wall_hist")

LATTICE_SPACING = 1.3  # placement lattice spacing [d0]
LATTICE_JITTER = 0.15  # uniform jitter of each coordinate, ± [d0]


def lattice_capacity_per_row(width: float, diameter: float) -> int:
    """Grains per row of the placement lattice in a box of ``width`` [mm]."""
    return int((width / diameter - 1.0) / LATTICE_SPACING) + 1




def place_grains(n: int, width: float, diameter: float, seed: int) -> np.ndarray:
    """Seeded, overlap-free placement on a jittered square lattice above the bottom.

    Sites are ``1.3 d0`` apart and each coordinate is jittered uniformly by
    ``±0.15 d0``, so two grains are never closer than d0 (no overlap) and no grain
    touches a wall. Rows fill from the bottom; the sites of the last, partial row are
    drawn at random. Returns (N, 2) positions [mm] in the container frame.
    """
    rng = np.random.default_rng(seed)
    s = LATTICE_SPACING * diameter
    per_row = lattice_capacity_per_row(width, diameter)
    if per_row < 1:
        raise ValueError("the box is narrower than one grain")
    rows = -(-n // per_row)
    span = (per_row - 1) * s
    x0 = 0.5 * (width - span)
    xs, zs = [], []
    for r in range(rows):
        cols = np.arange(per_row)
        left = n - r * per_row
        if left < per_row:
            cols = np.sort(rng.choice(per_row, size=left, replace=False))
        xs.append(x0 + cols * s)
        zs.append(np.full(cols.size, 0.5 * diameter + 0.2 * diameter + r * s))
    pos = np.column_stack([np.concatenate(xs), np.concatenate(zs)])
    pos += rng.uniform(-LATTICE_JITTER * diameter, LATTICE_JITTER * diameter, size=pos.shape)
    pos[:, 0] = np.clip(pos[:, 0], 0.5 * diameter, width - 0.5 * diameter)
    return pos


def compact(sim: Simulation, tapping, periods: int) -> float:
    """Shake the bed with the vibration ``tapping`` (a Container) for ``periods`` periods.

    Densifies a poured bed before its rest height is taken. The clock restarts at 0;
    returns the time spent [cs].
    """
    sim.set_container(tapping, step=0)
    steps = int(round(periods * tapping.period / sim.dt))
    sim.advance(steps)
    return steps * sim.dt


def come_to_rest(
    sim: Simulation,
    *,
    max_time: float,
    check_every: float = 1.0,
    tolerance: float = 1e-8,
    progress: Callable[[float, float], None] | None = None,
    start: float | None = None,
    calm: int = 0,
    on_check: Callable[[int], None] | None = None,
) -> tuple[bool, float]:
    """Let the grains fall and come to rest in the still container.

    Rest means the kinetic energy per grain has dropped below
    ``tolerance · m0 g d0`` at two successive checks ``check_every`` [cs] apart.
    Returns (settled, time taken [cs]). To go on with a rest begun earlier, pass the clock
    ``start`` [cs] at which it began and the ``calm`` checks it had counted; ``on_check(calm)``
    is called after each check that does not end the rest.
    """
    scale = tolerance * max(sim.gravity, 1e-300) * sim.diameter * sim.n
    chunk = max(1, int(round(check_every / sim.dt)))
    t0 = sim.time if start is None else start
    while sim.time - t0 < max_time:
        sim.advance(chunk)
        if progress is not None:
            progress(sim.time - t0, max_time)
        if sim.kinetic_energy() < scale:
            calm += 1
            if calm >= 2:
                return True, sim.time - t0
        else:
            calm = 0
        if on_check is not None:
            on_check(calm)
    return False, sim.time - t0


def settle(*args, **kwargs) -> tuple[bool, float]:
    """Deprecated name of :func:`come_to_rest` (vibrobed 0.2); goes in 0.4."""
    warnings.warn("vibrobed.state.settle is deprecated since vibrobed 0.3: use "
                  "vibrobed.engines.soft.preparation.come_to_rest", DeprecationWarning, stacklevel=2)
    return come_to_rest(*args, **kwargs)


def preparation_key(config) -> str:
    """Hash of the settings that determine the settled bed (not the vibration or the measurement)."""
    return settings_hash(keyed({k: getattr(config, k) for k in PREPARATION_FIELDS}))


def simulation_of(config, positions, container: Container, dt: float) -> Simulation:
    """The soft :class:`~vibrobed.engines.soft.simulation.Simulation` of ``config`` at rest at ``positions``."""
    return Simulation(
        positions, contact=contact_model(config), container=container, dt=dt, diameter=config.diameter,
        gravity=config.gravity, diameters=grain_diameters(config), integrator=config.integrator,
        skin=config.skin * config.diameter,
    )


class _Stages:
    """The preparation's progress through its stages (0: first rest, 1: taps, 2: rest again), kept in
    ``partial`` (``<key>.partial.npz`` beside the settled beds) about once a minute of wall time, at a check
    of a rest or between two stages, so that a preparation stopped part of the way goes on from there
    bit-identically; removed when the bed is stored. The taps are not cut: the kernels' steps at the ends of
    a chunk round apart from those inside one, so a chunk cut anew would change the bed."""

    def __init__(self, sim: Simulation, partial: Path | None):
        self.sim, self.partial = sim, partial
        self.stage, self.calm, self.settled, self.settle_time, self.tap_time = 0, 0, True, 0.0, 0.0
        self.seconds = 0.0
        self.t0 = self.last = time.perf_counter()

    def restore(self, still: Container) -> None:
        """Go on from ``partial``, if one was kept: the bed's state in the stage it had reached (kept in the still
        box: during a rest, or between the first rest and the taps, which set their own box and clock)."""
        if self.partial is None or not self.partial.exists():
            return
        with np.load(self.partial, allow_pickle=False) as z:
            state = {k: z[k] for k in z.files if k not in _STAGE_KEYS}
            self.stage, self.calm = int(z["stage"]), int(z["calm"])
            self.settled, self.settle_time, self.seconds = bool(z["settled"]), float(z["settle_time"]), float(z["seconds"])
            self.tap_time = float(z["tap_time"])
        self.sim.set_container(still, step=0)
        self.sim.set_state(state)

    def keep(self, calm: int = 0) -> None:
        """Write the bed's state and this stage's progress, if a minute has passed since the last write."""
        now = time.perf_counter()
        if self.partial is None or now - self.last < PARTIAL_SECONDS:
            return
        self.last = now
        arrays = {k: np.asarray(v) for k, v in self.sim.get_state().items()}
        arrays.update(stage=np.int64(self.stage), calm=np.int64(calm), settled=np.bool_(self.settled),
                      settle_time=np.float64(self.settle_time), tap_time=np.float64(self.tap_time),
                      seconds=np.float64(self.elapsed()))
        atomic_savez(self.partial, arrays)

    def elapsed(self) -> float:
        """Wall time spent on this preparation [s], over every process that worked on it."""
        return self.seconds + time.perf_counter() - self.t0

    def done(self) -> None:
        if self.partial is not None:
            self.partial.unlink(missing_ok=True)


PARTIAL_SECONDS = 60.0  # wall time between two checkpoints of a preparation in progress [s]
_STAGE_KEYS = ("stage", "calm", "settled", "settle_time", "tap_time", "seconds")


def _settle_and_tap(sim: Simulation, c, width: float, stages: _Stages, cb) -> tuple[bool, float]:
    """Rest, compaction taps and rest again (each stage entered where ``stages`` left it); (settled, time [cs])."""
    still = Container(width)
    stages.restore(still)
    if stages.stage == 0:
        stages.settled, stages.settle_time = come_to_rest(
            sim, max_time=c.settle_time, tolerance=c.settle_tolerance, progress=cb, start=0.0, calm=stages.calm,
            on_check=stages.keep)
        if not c.compaction_taps:
            return stages.settled, stages.settle_time
        stages.stage = 1
        stages.keep()  # the first rest done, the taps next
    if stages.stage == 1:  # the taps go in one piece: chunks of other lengths would round otherwise
        tap = Container.from_alpha(width, c.amplitude, c.compaction_alpha, c.gravity)
        stages.tap_time = compact(sim, tap, c.compaction_taps)
        sim.set_container(still, step=0)
        stages.stage, stages.calm = 2, 0
        stages.keep()  # the taps done
    again, t_again = come_to_rest(sim, max_time=c.settle_time, tolerance=c.settle_tolerance, progress=cb, start=0.0,
                                  calm=stages.calm, on_check=stages.keep)
    return stages.settled and again, stages.settle_time + (stages.tap_time + t_again)


def prepare_bed(config, shaken: Container, dt: float, prepared_dir: Path | None = None,
                progress: Callable[[str, float, float], None] | None = None) -> Prepared:
    """The settled bed of ``config`` in the soft engine, ready to shake in ``shaken`` at step ``dt`` [cs].

    Placement and rest at dt = t_c/dt_fraction; with ``prepared_dir``, the settled state of an
    identical preparation is read from (or stored in) ``prepared_dir/<preparation_key>.npz``, and a
    preparation in progress keeps a checkpoint there (``<preparation_key>.partial.npz``) from which
    a stopped one goes on bit-identically. ``progress("settle", t, t_max)`` is called while the
    grains come to rest."""
    c = config
    width = c.box_width
    pos = place_grains(c.n_grains, width, c.diameter * (1.0 + c.diameter_spread), c.seed)
    sim = simulation_of(c, pos, Container(width), c.contact_time / c.dt_fraction)
    key = preparation_key(c)
    cache = Path(prepared_dir) / f"{key}.npz" if prepared_dir is not None else None
    stages = _Stages(sim, Path(prepared_dir) / f"{key}.partial.npz" if prepared_dir is not None else None)
    if cache is not None and cache.exists():
        with np.load(cache, allow_pickle=False) as z:
            state = {"g": z["g"], "step": int(z["step"]), "dt": float(z["dt"]), "obs": np.zeros(4)}
            if "pair_hist" in z.files:  # the contacts' history (friction springs) of the settled bed
                state.update({k: z[k] for k in LIST_STATE})
            sim.set_state(state)
            settled, settle_time = bool(z["settled"]), float(z["settle_time"])
        stages.done()  # a checkpoint left by a preparation stopped after it had stored the bed
    else:
        cb = None if progress is None else (lambda t, tmax: progress("settle", t, tmax))
        settled, settle_time = _settle_and_tap(sim, c, width, stages, cb)
        if cache is not None:
            st = sim.get_state()
            arrays = {"g": st["g"], "step": np.int64(st["step"]), "dt": np.float64(st["dt"]),
                      "settled": np.bool_(settled), "settle_time": np.float64(settle_time)}
            if sim.has_history:  # carried into the shaking phase by grain pair, as without the cache
                arrays.update({k: st[k] for k in LIST_STATE})
            atomic_savez(cache, arrays)
            stages.done()
    settle_seconds = stages.elapsed()
    h_cm0 = sim.mean_height()
    rest = sim.positions
    sim.set_dt(dt)
    sim.set_container(shaken, step=0)
    sim.reset_averages()
    return Prepared(sim, h_cm0, rest, settled, settle_time, settle_seconds)
