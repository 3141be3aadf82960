"""Initial placement of the grains and settling to rest (SPEC §6, step 1)."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from vibrobed.engines.soft.simulation import Simulation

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


def settle(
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
