"""The soft engine's preparation of a bed: placement, rest, compaction taps, rest again.

Step 1 of the protocol (docs/model.md, "The protocol of a run"): place N grains without
overlap (seeded), let them come to rest in the still container, tap the bed for
``compaction_taps`` periods at ``compaction_alpha`` and let it come to rest again, so that
the rest state is reasonably dense; h_cm0 is then its centre-of-mass height. With a
``prepared_dir`` the settled bed of an identical preparation is reused (it does not depend
on the vibration or the measurement).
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
) -> tuple[bool, float]:
    """Let the grains fall and come to rest in the still container.

    Rest means the kinetic energy per grain has dropped below
    ``tolerance · m0 g d0`` at two successive checks ``check_every`` [cs] apart.
    Returns (settled, time taken [cs]).
    """
    scale = tolerance * max(sim.gravity, 1e-300) * sim.diameter * sim.n
    chunk = max(1, int(round(check_every / sim.dt)))
    t0 = sim.time
    calm = 0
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


def prepare_bed(config, shaken: Container, dt: float, prepared_dir: Path | None = None,
                progress: Callable[[str, float, float], None] | None = None) -> Prepared:
    """The settled bed of ``config`` in the soft engine, ready to shake in ``shaken`` at step ``dt`` [cs].

    Placement and rest at dt = t_c/dt_fraction; with ``prepared_dir``, the settled state of an
    identical preparation is read from (or stored in) ``prepared_dir/<preparation_key>.npz``.
    ``progress("settle", t, t_max)`` is called while the grains come to rest."""
    c = config
    width = c.box_width
    pos = place_grains(c.n_grains, width, c.diameter * (1.0 + c.diameter_spread), c.seed)
    sim = simulation_of(c, pos, Container(width), c.contact_time / c.dt_fraction)
    t0 = time.perf_counter()
    cache = Path(prepared_dir) / f"{preparation_key(c)}.npz" if prepared_dir is not None else None
    if cache is not None and cache.exists():
        with np.load(cache, allow_pickle=False) as z:
            state = {"g": z["g"], "step": int(z["step"]), "dt": float(z["dt"]), "obs": np.zeros(4)}
            if "pair_hist" in z.files:  # the contacts' history (friction springs) of the settled bed
                state.update({k: z[k] for k in LIST_STATE})
            sim.set_state(state)
            settled, settle_time = bool(z["settled"]), float(z["settle_time"])
    else:
        cb = None if progress is None else (lambda t, tmax: progress("settle", t, tmax))
        settled, settle_time = come_to_rest(sim, max_time=c.settle_time, tolerance=c.settle_tolerance, progress=cb)
        if c.compaction_taps:
            tap = Container.from_alpha(width, c.amplitude, c.compaction_alpha, c.gravity)
            t_tap = compact(sim, tap, c.compaction_taps)
            sim.set_container(Container(width), step=0)
            again, t_again = come_to_rest(sim, max_time=c.settle_time, tolerance=c.settle_tolerance, progress=cb)
            settled = settled and again
            settle_time += t_tap + t_again
        if cache is not None:
            st = sim.get_state()
            arrays = {"g": st["g"], "step": np.int64(st["step"]), "dt": np.float64(st["dt"]),
                      "settled": np.bool_(settled), "settle_time": np.float64(settle_time)}
            if sim.has_history:  # carried into the shaking phase by grain pair, as without the cache
                arrays.update({k: st[k] for k in LIST_STATE})
            atomic_savez(cache, arrays)
    settle_seconds = time.perf_counter() - t0
    h_cm0 = sim.mean_height()
    rest = sim.positions
    sim.set_dt(dt)
    sim.set_container(shaken, step=0)
    sim.reset_averages()
    return Prepared(sim, h_cm0, rest, settled, settle_time, settle_seconds)
