"""The event-driven engine's cost: per period against the soft engine, and against N.

    python -m benchmarks.speed.bench_event speed [--periods 4 --transient 1 --seeds 3 --prep DIR
        --rough --soft-dt-fraction 200]
    python -m benchmarks.speed.bench_event scale [--grains 100,1000,10000 --periods 3 --transient 1 --prep DIR
        --tcs 0.001 --alphas 2 --seeds K --hard-preparation]

``speed``: wall time per period of the shaking (preparation excluded) and events/s, soft against event at
t_c = 0.01, 0.00316, 0.001 cs, and the event engine alone at 0.0001 and 0.00001 cs (α = 2, seeds 0..k-1; the
median over the seeds, since the collisions per period vary from period to period), one after the other in one
process, so the figures share the machine's state. ``--prep DIR`` keeps the prepared beds (shared by both).
``--rough``: both engines with pair friction μ = 0.5 and rotation (the walls follow the pairs: μ_w = 0.5), the soft
one at dt = t_c/``--soft-dt-fraction`` (200: the step that resolves the side walls' tangential slip, as in the
experiment ``models``).

``scale``: the event engine at N = 100, 1000, 10⁴ with the paper's bed depth (N/100 · 13 d0 wide, about 7.7
layers), α = 2, t_c = 0.001 cs (or ``--alphas``, ``--tcs``), seed 0 (or seeds 0..K-1): the wall time of the preparation (the soft
bed's settling at 0.01 cs and its separation into hard disks, timed on its own), and of the shaking per period,
collisions per period, events/s and µs per collision (O(log N) per event: the heap; the cells keep every search
local); with two t_c or more, the growth of the wall time per period from the largest to the smallest, per
seed and its median. ``--hard-preparation``: the event engine's own preparation instead (its time in the settling
column).

Whether the two engines agree: ``benchmarks.studies.soft_vs_event``; the engine: ``docs/event-engine.md``.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from benchmarks.protocol_runs import prepared_dir, run_mode, run_summary
from vibrobed.config import RunConfig
from vibrobed.engines.event.simulation import hard_rest_state
from vibrobed.runner.protocol import Runner


def speed(a) -> None:
    seeds = a.seeds or 3
    rough = {"friction_coefficient": 0.5, "rotation": True} if a.rough else {}
    soft_extra = {**rough, "dt_fraction": a.soft_dt_fraction} if a.rough else {}
    what = f"rough disks mu = mu_w = 0.5 with rotation, soft at dt = t_c/{a.soft_dt_fraction:g}" if a.rough else "the paper's model"
    print(f"wall time per period of the shaking ({what}; alpha = 2, {a.transient} + {a.periods} periods, N = 100; "
          f"median over seeds 0..{seeds - 1})")
    print(f"{'t_c':>8} {'soft s/period':>14} {'event s/period':>15} {'soft/event':>11} {'events/period':>14} "
          f"{'events/s':>10} {'TC share':>9} {'rest share':>10}")
    per = a.periods + a.transient
    with prepared_dir(a.prep) as prep:
        for tc in (0.01, 0.00316, 0.001, 0.0001, 0.00001):
            soft = ([run_summary("soft", tc, 2.0, sd, a.periods, a.transient, prep, soft_extra) for sd in range(seeds)]
                    if tc >= 0.001 else [])
            ev = [run_summary("event", tc, 2.0, sd, a.periods, a.transient, prep, rough) for sd in range(seeds)]
            t_ev = float(np.median([r.seconds_per_period for r in ev]))
            n_ev = float(np.median([r.events / per for r in ev]))
            rate = float(np.median([r.events / per / r.seconds_per_period for r in ev]))
            tcf = float(np.median([r.tc_elastic_fraction for r in ev]))
            rest = float(np.median([r.rest_fraction for r in ev]))
            t_soft = float(np.median([r.seconds_per_period for r in soft])) if soft else math.nan
            ratio = f"{t_soft / t_ev:>11.3g}" if soft else f"{'-':>11}"
            s_soft = f"{t_soft:>14.4g}" if soft else f"{'-':>14}"
            print(f"{tc:>8g} {s_soft} {t_ev:>15.4g} {ratio} {n_ev:>14.4g} {rate:>10.3g} {tcf:>9.3f} {rest:>10.3f}",
                  flush=True)


def scale(a) -> None:
    ns = tuple(int(x) for x in a.grains.split(","))
    tcs = tuple(float(x) for x in a.tcs.split(","))
    alphas = tuple(float(x) for x in a.alphas.split(","))
    seeds = tuple(range(a.seeds or 1))
    seed_text = "seed 0" if seeds == (0,) else f"seeds 0-{seeds[-1]}"
    print(f"event engine against N ({seed_text}, width N/100 * 13 d0, {a.transient} + {a.periods} periods)")
    print(f"{'N':>7} {'width':>6} {'alpha':>5} {'t_c':>7} {'seed':>4} {'settle s':>9} {'separate s':>10} {'s/period':>9} {'collisions/period':>18} "
          f"{'events/s':>9} {'us/collision':>12} {'rest share':>10}", flush=True)
    warm = Runner(RunConfig(engine="event", contact_time=0.001, n_grains=30, width=6.0, periods=1, transient=0,
                            settle_time=50.0, compaction_taps=2))
    warm.prepare()
    warm.advance_period()  # the kernels compiled (or loaded from numba's cache) before any timing
    with prepared_dir(a.prep) as prep:
        per_period = {}
        for n, al, seed, tc in ((n, al, seed, tc) for n in ns for al in alphas for seed in seeds for tc in tcs):
            c = RunConfig(engine="event", contact_time=tc, n_grains=n, width=13.0 * n / 100, alpha=al, seed=seed,
                          periods=a.periods, transient=a.transient,
                          event_preparation="hard" if a.hard_preparation else "soft")
            r = Runner(c)
            t0 = time.perf_counter()
            r.prepare(prep)
            t_prep = time.perf_counter() - t0
            if a.hard_preparation:  # the event engine's own preparation: no soft bed, nothing to separate
                t_sep = 0.0
            else:
                soft = Runner(c.replace(engine="soft", contact_time=0.01))
                soft.prepare(prep)  # the same settled bed, from the cache
                t0 = time.perf_counter()
                hard_rest_state(soft.sim.positions, c.diameter * (1.0 - c.event_core_slack), r.width,
                                0.5 * c.gravity * c.contact_time**2)
                t_sep = time.perf_counter() - t0
            settle = r.settle_seconds if r.settle_seconds else t_prep - t_sep
            ev0 = r.sim.collisions
            t0 = time.perf_counter()
            while not r.done():
                r.advance_period()
            wall = time.perf_counter() - t0
            per = a.periods + a.transient
            nev = r.sim.collisions - ev0
            per_period[n, al, seed, tc] = wall / per
            print(f"{n:>7} {c.width:>6g} {al:>5g} {tc:>7g} {seed:>4} {settle:>9.3g} {t_sep:>10.3g} {wall / per:>9.4g} {nev / per:>18.4g} "
                  f"{nev / wall:>9.3g} {1e6 * wall / nev:>12.3g} {r.sim.rests / max(1, r.sim.collisions):>10.3f}",
                  flush=True)
    if len(tcs) > 1:
        lo, hi = max(tcs), min(tcs)
        print(f"growth of the shaking's wall time per period from t_c = {lo:g} to {hi:g} cs (per seed; median)")
        for n, al in ((n, al) for n in ns for al in alphas):
            g = [per_period[n, al, s, hi] / per_period[n, al, s, lo] for s in seeds]
            print(f"  N = {n}, alpha = {al:g}: " + ", ".join(f"x{x:.2f}" for x in g) + f"; median x{np.median(g):.2f}")


# per mode: the function, and its defaults of periods, transient periods, contact times and accelerations
MODES = {
    "speed": (speed, 4, 1, None, None),
    "scale": (scale, 3, 1, "0.001", "2"),
}


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("what", choices=tuple(MODES))
    p.add_argument("--grains", default="100,1000,10000", help="scale: numbers of grains")
    p.add_argument("--periods", type=int, default=None)
    p.add_argument("--transient", type=int, default=None)
    p.add_argument("--seeds", type=int, default=None, help="seeds 0..k-1 (speed: default 3; scale: default seed 0 alone)")
    p.add_argument("--tcs", default=None, help="scale: contact times [cs] (default 0.001)")
    p.add_argument("--alphas", default=None, help="scale: accelerations (default 2)")
    p.add_argument("--rough", action="store_true", help="speed: pair and wall friction mu = 0.5 with rotation")
    p.add_argument("--soft-dt-fraction", type=float, default=200.0, help="speed --rough: the soft runs' dt = t_c/this")
    p.add_argument("--hard-preparation", action="store_true",
                   help="scale: the event engine prepares its own bed (event_preparation = hard)")
    p.add_argument("--prep", default=None, help="directory for the prepared beds (kept; default: a temporary one)")
    run_mode(MODES, p.parse_args(argv))


if __name__ == "__main__":
    main()
