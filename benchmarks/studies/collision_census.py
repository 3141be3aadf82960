"""Where the event engine's collisions are: by phase of the period, by grain, by height in the bed and by distance
from the side walls, at two contact times (the diagnosis of the cost growth at large N; docs/event-engine.md,
"Large beds").

    python -m benchmarks.studies.collision_census [--grains 1000 --alpha 2 --seed 0 --tcs 0.001,0.00001
        --periods 2 --transient 1 --prep DIR]

The bed is the event engine's own (hard) preparation, N/100 · 13 d0 wide (the paper's depth). After the transient
periods the run goes on chunk by chunk exactly as the protocol runs it (``Runner.chunk``, the same trajectory), and
after each chunk the census reads the engine's per-grain collision counters (``EventSimulation.count``: every
collision, and once a lift-off for a grain that rested) and the positions at the chunk's end. No kernel is changed.

It prints, per t_c: the pair and wall collisions per period in each phase bin (one chunk: T/series_per_period) and
whether a(t) < 0 there (the frame presses the grains down: they may rest); the share of the collisions that the 1 % and 10 %
most-colliding grains make; the counts by height above the lowest grain and by distance from the nearer side wall
(where each grain was at the end of the chunk it collided most in); and the grains that collided most.
"""

from __future__ import annotations

import argparse
import math

import numpy as np

from benchmarks.protocol_runs import prepared_dir
from vibrobed.config import RunConfig
from vibrobed.runner.protocol import Runner

HEIGHT_EDGES = (0.0, 0.5, 1.5, 3.0, 5.0, math.inf)  # [d0] centre above the lowest grain's centre
WALL_EDGES = (0.0, 0.5, 1.5, 3.0, math.inf)  # [d0] gap between the grain and the nearer side wall


def census(c: RunConfig, prep) -> dict:
    r = Runner(c)
    r.prepare(prep)
    for _ in range(c.transient):
        r.advance_period()
    sim = r.sim
    nb = c.series_per_period
    n = c.n_grains
    pair = np.zeros(nb)
    wall = np.zeros(nb)
    by_bin = np.zeros((nb, n), np.int64)
    where = np.zeros((nb, n, 2))  # (x, z) at the end of each bin's chunk, last period
    pressed = np.zeros(nb, bool)
    for _ in range(c.periods):
        for k in range(nb):
            c0 = sim.count.copy()
            stats = sim.advance(r.chunk)
            by_bin[k] += sim.count - c0
            pair[k] += stats.pair_contacts  # the event engine reports a chunk's collisions in these fields
            wall[k] += stats.wall_contacts
            where[k] = sim.positions
            t_mid = sim.time - 0.5 * r.chunk * r.dt
            box = r.shaken  # in its frame every grain feels a(t) = -g + A0 w^2 sin(w t)
            pressed[k] = -c.gravity + box.acceleration_amplitude * math.sin(box.omega * t_mid) < 0.0
    return {"pair": pair / c.periods, "wall": wall / c.periods, "by_bin": by_bin / c.periods, "where": where,
            "pressed": pressed, "width": r.width, "d0": c.diameter}


def report(tc: float, s: dict) -> None:
    nb = s["pair"].size
    tot = s["by_bin"].sum(axis=0)  # per grain, a period
    print(f"\nt_c = {tc:g} cs: {s['pair'].sum():.4g} pair and {s['wall'].sum():.4g} wall collisions a period")
    print(f"  {'phase':>11} {'pair':>10} {'wall':>9} {'a(t) < 0':>8}")
    for k in range(nb):
        print(f"  {k / nb:.3f}-{(k + 1) / nb:.3f} {s['pair'][k]:>10.4g} {s['wall'][k]:>9.4g} "
              f"{'yes' if s['pressed'][k] else '':>8}")
    order = np.argsort(tot)[::-1]
    all_ = tot.sum()
    for share in (0.01, 0.1):
        m = max(1, int(round(share * tot.size)))
        print(f"  the {100 * share:g} % most-colliding grains ({m}): {tot[order[:m]].sum() / all_:.3f} of the counts")
    # where each grain was when it collided most
    kmax = np.argmax(s["by_bin"], axis=0)
    xz = s["where"][kmax, np.arange(tot.size)]
    d0 = s["d0"]
    zmin = np.array([s["where"][k][:, 1].min() for k in range(nb)])[kmax]
    height = (xz[:, 1] - zmin) / d0
    gap = (np.minimum(xz[:, 0], s["width"] - xz[:, 0]) - 0.5 * d0) / d0
    for name, val, edges in (("height above the lowest grain [d0]", height, HEIGHT_EDGES),
                             ("gap to the nearer side wall [d0]", gap, WALL_EDGES)):
        print(f"  by {name}:")
        for lo, hi in zip(edges[:-1], edges[1:]):
            sel = (val >= lo) & (val < hi)
            print(f"    [{lo:g}, {hi:g}): {sel.sum():>6} grains, {tot[sel].sum() / all_:.3f} of the counts, "
                  f"{tot[sel].mean() if sel.any() else 0.0:.4g} a grain")
    print("  the 10 grains that collided most: count a period, phase of their busiest bin, height, wall gap [d0]")
    for g in order[:10]:
        print(f"    grain {g:>5}: {tot[g]:>10.4g}  {kmax[g] / nb:.3f}-{(kmax[g] + 1) / nb:.3f}  {height[g]:>6.2f}  "
              f"{gap[g]:>7.2f}  x = {xz[g, 0] / d0:.2f} d0")


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--grains", type=int, default=1000)
    p.add_argument("--alpha", type=float, default=2.0)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--tcs", default="0.001,0.00001")
    p.add_argument("--periods", type=int, default=2)
    p.add_argument("--transient", type=int, default=1)
    p.add_argument("--prep", default=None, help="directory for the prepared beds (kept; default: a temporary one)")
    a = p.parse_args(argv)
    print(f"collision census: event engine, N = {a.grains}, width {13.0 * a.grains / 100:g} d0, alpha = {a.alpha:g}, "
          f"seed {a.seed}, hard preparation, {a.transient} + {a.periods} periods")
    with prepared_dir(a.prep) as prep:
        for tc in (float(x) for x in a.tcs.split(",")):
            c = RunConfig(engine="event", contact_time=tc, n_grains=a.grains, width=13.0 * a.grains / 100,
                          alpha=a.alpha, seed=a.seed, periods=a.periods, transient=a.transient,
                          event_preparation="hard")
            report(tc, census(c, prep))


if __name__ == "__main__":
    main()
