"""The event engine's start: hard-disk positions from a settled bed (docs/event-engine.md, "Preparation").

The rest state of hard disks is the t_c → 0 limit of the soft one, so by default the event run starts from the
soft engine's settled bed; with ``event_preparation = "hard"`` the event engine makes it itself
(:func:`~vibrobed.engines.event.kind.hard_preparation`, with :func:`calm_down`), in seconds where the soft engine
takes minutes for a wide bed. Either bed's overlaps
(≈ weight/K for the soft one, none for the hard one) are pushed apart (:func:`separate`) and a vertical gap of
about the fall in one t_c is opened under every grain (:func:`hard_rest_state`).
"""

from __future__ import annotations

import numpy as np

from vibrobed.engines.event.kernels.layout import OVERLAP_TOLERANCE
from vibrobed.engines.event.kernels.separate import separate_kernel


def separate(positions, diameter: float, width: float, gap: float = 0.0, max_sweeps: int = 100_000) -> np.ndarray:
    """Hard-disk positions from a soft bed: push overlapping pairs (and grains in the walls) apart.

    Every pair ends at least ``diameter + gap`` [mm] apart (within OVERLAP_TOLERANCE/10 of the diameter) and every
    centre at least ``diameter/2 + gap/2`` from the bottom and the side walls of a box ``width`` [mm] wide. The
    overlaps of a settled soft bed are ~ weight/K (≈ 1e-4 d0 at t_c = 0.01 cs), so the positions move by about
    that much. Returns the new (N, 2) positions [mm]; raises ValueError when it does not converge within
    ``max_sweeps`` sweeps.
    """
    pos = np.array(positions, dtype=np.float64)
    ok = separate_kernel(pos, float(diameter), float(width), float(gap), 0.1 * OVERLAP_TOLERANCE * diameter,
                         int(max_sweeps))
    if not ok:
        raise ValueError("could not separate the grains into a hard-disk configuration")
    return pos


def hard_rest_state(positions, diameter: float, width: float, gap: float) -> np.ndarray:
    """Hard-disk start from a settled soft bed: :func:`separate` the overlaps, then open a vertical gap.

    Hard disks exactly at rest on each other (zero gap, zero velocity) are the degenerate point of the
    TC model: under gravity they would collide at zero speed over and over at one instant. So every height
    above d0/2 is stretched and lifted, z → d0/2 + gap + (z − d0/2)(1 + gap/d0): every grain ends ``gap`` [mm]
    (the bottom row) to ≈ gap·(row + 1) above its support and falls onto it. With gap = g t_c²/2 (the fall in
    one t_c, :mod:`vibrobed.runner.protocol`) the first impacts come at ≈ g t_c, the TC model's own speed scale of
    a resting bed, and the positions move by far less than the soft bed's overlaps did.
    """
    pos = separate(positions, diameter, width)
    r = 0.5 * diameter
    pos[:, 1] = r + gap + (pos[:, 1] - r) * (1.0 + gap / diameter)
    return pos


CALM = 1e-3  # the loose stages end when the kinetic energy per grain is below CALM · m0 g d0 (rms speed ≈ 0.045 √(g d0))


def calm_down(sim, max_time: float, progress=None) -> float:
    """Advance ``sim`` in steps of 1 cs until its kinetic energy per grain is below CALM · m0 g d0, at most
    ``max_time`` [cs]; returns the time taken."""
    scale = CALM * sim.gravity * sim.diameter * sim.n
    t0 = sim.time
    while sim.time - t0 < max_time:
        sim.advance(max(1, int(round(1.0 / sim.dt))))
        if progress is not None:
            progress("settle", sim.time - t0, max_time)
        if sim.kinetic_energy() < scale:
            break
    return sim.time - t0
