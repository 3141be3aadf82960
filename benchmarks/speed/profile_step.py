"""Where one Gear-5 step of the paper's bed spends its time (N = 100, t_c = 0.01 cs, α = 2).

    python -m benchmarks.speed.profile_step [T_C]

Each phase of a step is timed on its own, repeated in a compiled loop over the
state of a shaken bed, and compared with the whole step (``Simulation.advance``).

It profiles the engine's own kernels through their public names: the Gear passes
(``GEAR_CORRECT_PREDICT``, ``GEAR_CORRECT_OBS_PREDICT`` of
``vibrobed.engines.soft.kernels.integrators``), the vectorised force law
(``pair_contact_forces`` of ``...kernels.forces``) and what a step reads
(``Simulation.kernel_inputs()``).
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np
from numba import njit

from vibrobed import ContactParameters, Container, Simulation
from vibrobed.engines.soft.kernels import REPORT
from vibrobed.engines.soft.kernels.forces import (
    collect_contacts,
    gather_contacts,
    pair_contact_forces,
    scatter_contacts,
    wall_forces,
)
from vibrobed.engines.soft.kernels.fpenv import ftz_enter, ftz_exit
from vibrobed.engines.soft.kernels.integrators import GEAR_CORRECT_OBS_PREDICT, GEAR_CORRECT_PREDICT, OBS_EVERY
from vibrobed.engines.soft.preparation import come_to_rest, place_grains

REPS = 100_000


@njit(error_model="numpy")
def _gear_sweeps(g, acc, ref, prm, obs, h2, inv_dt, reps):
    old = ftz_enter()  # as in the engine's kernels
    for r in range(reps):
        if r % OBS_EVERY == 0:  # the observables are sampled on every OBS_EVERY-th step
            GEAR_CORRECT_OBS_PREDICT(g, acc, ref, h2, inv_dt, -1.0, prm, obs)
        else:
            GEAR_CORRECT_PREDICT(g, acc, ref, h2, inv_dt, -1.0, prm, obs)
    ftz_exit(old)


@njit(error_model="numpy")
def _walls(x, z, vx, vz, ax, az, cand, counts, prm, reps):
    nw = 0
    for _ in range(reps):
        nw = wall_forces(x, z, vx, vz, 1.0, ax, az, cand, counts, prm)
    return nw


@njit(error_model="numpy")
def _collect(x, z, pi, pj, npairs, touching, mask, reps):
    m = 0
    for _ in range(reps):
        m = collect_contacts(x, z, pi, pj, npairs, 4.0, touching, mask)
    return m


@njit(error_model="numpy")
def _gather(x, z, vx, vz, pi, pj, m, touching, buf, report, reps):
    for _ in range(reps):
        gather_contacts(x, z, vx, vz, 1.0, pi, pj, touching, m, buf, 1.0, report)


@njit(error_model="numpy")
def _law(buf, work, m, k, dn, reps):
    for _ in range(reps):
        work[:, :m] = buf[:, :m]
        pair_contact_forces(work, m, k, dn, dn, 2.0, -math.inf)


@njit(error_model="numpy")
def _scatter(ax, az, pi, pj, m, touching, buf, reps):
    for _ in range(reps):
        scatter_contacts(ax, az, pi, pj, touching, m, buf)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("t_c", type=float, nargs="?", default=0.01, help="contact time [cs] (default 0.01)")
    t_c, width = ap.parse_args(argv).t_c, 26.0
    p = ContactParameters.from_restitution(0.9, t_c)
    sim = Simulation(place_grains(100, width, 2.0, 1), contact=p, container=Container(width), dt=t_c / 50)
    come_to_rest(sim, max_time=300)
    shaken = Container.from_alpha(width, 1.1, 2.0, 1.0)
    n = math.ceil(shaken.period / (t_c / 50))
    sim.set_dt(shaken.period / n)
    sim.set_container(shaken)
    sim.advance(3 * n)
    whole = []
    for _ in range(3):
        t0 = time.perf_counter()
        sim.advance(n)
        whole.append((time.perf_counter() - t0) / n * 1e6)
    g = sim.g.copy()
    x, z, vx, vz = g[0, 0], g[0, 1], g[1, 0] / sim.dt, g[1, 1] / sim.dt
    ls, params, acc = sim.kernel_inputs()
    pi, pj, npairs = ls.pi, ls.pj, int(ls.n_pairs[0])
    touching = np.zeros(pi.size, dtype=np.int64)
    mask = np.zeros(pi.size, dtype=np.uint8)
    buf = np.zeros((4, pi.size))
    work = np.zeros_like(buf)
    m = _collect(x, z, pi, pj, npairs, touching, mask, 1)
    phases = {
        "Gear correct+predict sweep (field)": lambda r: _gear_sweeps(g.copy(), acc.copy(), ls.ref, params, np.zeros(4), 0.5 * sim.dt**2, 1 / sim.dt, r),
        "wall forces (candidates)": lambda r: _walls(x, z, vx, vz, acc[0], acc[1], ls.cand, ls.wall_counts, params, r),
        "pair test + collect contacts": lambda r: _collect(x, z, pi, pj, npairs, touching, mask, r),
        "gather contacts": lambda r: _gather(x, z, vx, vz, pi, pj, m, touching, buf, np.zeros(1, REPORT), r),
        "force law (vectorised)": lambda r: _law(buf, work, m, p.spring_per_mass, p.normal_dissipation, r),
        "scatter forces": lambda r: _scatter(acc[0], acc[1], pi, pj, m, touching, buf, r),
    }
    print(f"N = 100, t_c = {t_c} cs, alpha = 2: {npairs} listed pairs, {m} in contact, "
          f"{int(ls.wall_counts.sum())} wall candidates")
    print(f"whole step (Simulation.advance, median of 3 periods): {sorted(whole)[1]:.3f} us")
    total = 0.0
    for name, f in phases.items():
        f(10)
        t0 = time.perf_counter()
        f(REPS)
        us = (time.perf_counter() - t0) / REPS * 1e6
        total += us
        print(f"  {name:36s} {us:7.3f} us")
    print(f"  {'sum of phases':36s} {total:7.3f} us (the rest: list rebuilds, time-dependent gravity, Python per chunk)")


if __name__ == "__main__":
    main()
