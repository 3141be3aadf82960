"""Soft against event-driven (issue 10): agreement of J, h_cm, v0, σ as t_c falls, and the cost per period.

    python benchmarks/bench_event.py agree [--periods 20 --transient 5 --seeds 3 --jobs 2]
    python benchmarks/bench_event.py speed [--periods 4 --transient 1]

``agree``: the paper's bed (N = 100, ε = 0.9, wall factor 20) at t_c = 0.0316, 0.01, 0.00316, 0.001 cs and
α = 2, 3, soft and event engines, seeds 0..k-1; prints mean ± s.e. over seeds per engine and
z = (event − soft)/sqrt(se_e² + se_s²). The soft engine prepares its bed at t_c, the event engine takes the soft
bed at max(t_c, 0.01 cs) (``event_prepare_contact_time``). Shorter than the paper's 180 periods.

``speed``: wall time per period of the shaking (preparation excluded) and events/s, soft against event at
t_c = 0.01, 0.00316, 0.001 cs, and the event engine alone at 0.0001 and 0.00001 cs (α = 2, seed 0), one after
the other in one process, so the figures share the machine's state.
"""

from __future__ import annotations

import argparse
import math
import tempfile
from concurrent.futures import ProcessPoolExecutor

import numpy as np

OBS = ("J", "h_cm", "v0", "sigma")


def one(args):
    from vibrobed.config import RunConfig
    from vibrobed.protocol import run

    engine, tc, alpha, seed, periods, transient, prep = args
    c = RunConfig(engine=engine, contact_time=tc, alpha=alpha, seed=seed, periods=periods, transient=transient)
    r = run(c, prepared_dir=prep)
    s = r.summary
    shake = s["steps"] / s["steps_per_s"]
    return (engine, tc, alpha, seed, {k: s[k] for k in OBS}, shake / (periods + transient), s["events"],
            s["tc_elastic_fraction"])


def agree(a) -> None:
    tcs = (0.0316, 0.01, 0.00316, 0.001)
    alphas = (2.0, 3.0)
    with tempfile.TemporaryDirectory() as prep:
        jobs = [(e, tc, al, sd, a.periods, a.transient, prep) for tc in tcs for al in alphas for sd in range(a.seeds)
                for e in ("soft", "event")]
        jobs.sort(key=lambda j: (j[1], j[0]))  # the costly soft runs at small t_c last, preparations shared
        with ProcessPoolExecutor(a.jobs) as pool:
            res = list(pool.map(one, jobs))
    print(f"soft vs event, N = 100, eps = 0.9, wall factor 20, {a.transient} + {a.periods} periods, "
          f"{a.seeds} seeds; mean ± s.e. over seeds; z = (event - soft)/sqrt(se_e^2 + se_s^2)")
    print(f"{'t_c':>8} {'alpha':>5} {'obs':>6} {'soft':>17} {'event':>17} {'z':>6}   TC elastic share, events/period")
    for tc in tcs:
        for al in alphas:
            rows = {e: [r for r in res if r[0] == e and r[1] == tc and r[2] == al] for e in ("soft", "event")}
            for k in OBS:
                m, se = {}, {}
                for e in ("soft", "event"):
                    v = np.array([r[4][k] for r in rows[e]])
                    m[e], se[e] = v.mean(), v.std(ddof=1) / math.sqrt(v.size) if v.size > 1 else math.nan
                z = (m["event"] - m["soft"]) / math.sqrt(se["event"] ** 2 + se["soft"] ** 2)
                extra = ""
                if k == "J":
                    fr = np.mean([r[7] for r in rows["event"]])
                    evp = np.mean([r[6] for r in rows["event"]]) / (a.periods + a.transient)
                    extra = f"   {fr:.3f}, {evp:.3g}"
                print(f"{tc:>8g} {al:>5g} {k:>6} {m['soft']:>9.4g} ± {se['soft']:<6.2g} {m['event']:>9.4g} ± "
                      f"{se['event']:<6.2g} {z:>6.2f}{extra}")


def speed(a) -> None:
    print(f"wall time per period of the shaking (alpha = 2, seed 0, {a.transient} + {a.periods} periods, N = 100)")
    print(f"{'t_c':>8} {'soft s/period':>14} {'event s/period':>15} {'soft/event':>11} {'events/period':>14} "
          f"{'events/s':>10} {'TC share':>9}")
    with tempfile.TemporaryDirectory() as prep:
        for tc in (0.01, 0.00316, 0.001, 0.0001, 0.00001):
            soft = one(("soft", tc, 2.0, 0, a.periods, a.transient, prep)) if tc >= 0.001 else None
            ev = one(("event", tc, 2.0, 0, a.periods, a.transient, prep))
            per = ev[6] / (a.periods + a.transient)
            ratio = f"{soft[5] / ev[5]:>11.3g}" if soft else f"{'-':>11}"
            s_soft = f"{soft[5]:>14.4g}" if soft else f"{'-':>14}"
            print(f"{tc:>8g} {s_soft} {ev[5]:>15.4g} {ratio} {per:>14.4g} {per / ev[5]:>10.3g} {ev[7]:>9.3f}")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("what", choices=("agree", "speed"))
    p.add_argument("--periods", type=int, default=None)
    p.add_argument("--transient", type=int, default=None)
    p.add_argument("--seeds", type=int, default=3)
    p.add_argument("--jobs", type=int, default=2)
    a = p.parse_args()
    if a.what == "agree":
        a.periods = a.periods or 20
        a.transient = 5 if a.transient is None else a.transient
        agree(a)
    else:
        a.periods = a.periods or 4
        a.transient = 1 if a.transient is None else a.transient
        speed(a)


if __name__ == "__main__":
    main()
