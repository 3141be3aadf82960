"""The paper's bed in the soft engine, as the speed benchmarks and the LAMMPS checks set it up.

N = 100 disks of d0 = 2 mm and mass m0 = 1 in a box L = 13 d0 wide, shaken as z0(t) = A0 sin ωt
with A0 = 1.1 mm and α = A0 ω²/g = 2 (g = 1 mm/cs²), restitution ε = 0.9 (the system of
``docs/model.md``, "The protocol of a run"). Units: mm, cs, m0.

The vibrobed imports sit inside :func:`settled_bed`: ``benchmarks.speed.bench_laws`` imports this
module in a worker that runs under an older vibrobed (``--old-src``), whose modules lie elsewhere.
"""

from __future__ import annotations

import math

import numpy as np

D0 = 2.0  # grain diameter d0 [mm]
A0 = 1.1  # shaking amplitude A0 [mm]
ALPHA = 2.0  # dimensionless acceleration α = A0 ω²/g
EPS = 0.9  # restitution coefficient ε of a pair (and of the bottom)
G = 1.0  # gravity g [mm/cs²]
N_GRAINS = 100  # grains in the paper's bed
WIDTH = 13 * D0  # box width L [mm]


def shaking_dt(t_c: float, fraction: float = 50.0) -> tuple[float, int]:
    """dt ≈ t_c/``fraction`` [cs], rounded down so that a period 2π/ω, ω = sqrt(α g/A0), is a whole
    number of steps, a multiple of 20 (a run samples its time series 20 times a period).

    Returns (dt [cs], steps per period).
    """
    omega = math.sqrt(ALPHA * G / A0)
    period = 2 * math.pi / omega
    n = 20 * math.ceil(period / (t_c / fraction) / 20)
    return period / n, n


def hex_bed(n: int, width: float) -> np.ndarray:
    """A hexagonal bed at rest: ``n`` grains 1.001 d0 apart in rows √3/2 of that apart, filling
    rows of a box ``width`` [mm] wide from the bottom-left corner. Returns (n, 2) positions [mm]."""
    s = 1.001 * D0
    per_row = int((width - D0 - 0.5 * s) / s) + 1
    pos = []
    r = 0
    while len(pos) < n:
        off = 0.5 * s if r % 2 else 0.0
        for k in range(per_row):
            if len(pos) == n:
                break
            pos.append((0.5 * D0 + off + k * s, 0.5 * D0 + r * s * math.sqrt(3) / 2))
        r += 1
    return np.array(pos)


def settled_bed(contact, t_c: float, seed: int = 1) -> np.ndarray:
    """The paper's bed placed with ``seed`` (``place_grains``) and settled in the still box
    (``settle``, at most 500 cs, dt = t_c/50) with ``contact`` (a ``ContactModel`` or the paper's
    ``ContactParameters``) of contact time ``t_c`` [cs]. Returns (N, 2) positions [mm]."""
    from vibrobed import Container, Simulation  # noqa: PLC0415  (see the module's docstring)
    from vibrobed.engines.soft.preparation import come_to_rest, place_grains  # noqa: PLC0415

    sim = Simulation(place_grains(N_GRAINS, WIDTH, D0, seed), contact=contact, container=Container(WIDTH), dt=t_c / 50)
    come_to_rest(sim, max_time=500)
    return sim.positions
