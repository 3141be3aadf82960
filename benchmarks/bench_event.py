"""Soft against event-driven (issue 10): agreement of J, h_cm, v0, σ as t_c falls, and the cost per period.

    python benchmarks/bench_event.py agree [--periods 20 --transient 5 --seeds 3 --jobs 2 --prep DIR]
        [--tcs 0.0316,0.01,0.00316,0.001 --alphas 2,3 --wall-factor 20 --tangential-ratio 1]
    python benchmarks/bench_event.py speed [--periods 4 --transient 1 --seeds 3 --prep DIR]

``agree``: the paper's bed (N = 100, ε = 0.9, wall factor 20) at t_c = 0.0316, 0.01, 0.00316, 0.001 cs and
α = 2, 3, soft and event engines, seeds 0..k-1; prints mean ± s.e. over seeds per engine and
z = (event − soft)/sqrt(se_e² + se_s²). The soft engine prepares its bed at t_c, the event engine takes the soft
bed at max(t_c, 0.01 cs) (``event_prepare_contact_time``). Shorter than the paper's 180 periods.

``speed``: wall time per period of the shaking (preparation excluded) and events/s, soft against event at
t_c = 0.01, 0.00316, 0.001 cs, and the event engine alone at 0.0001 and 0.00001 cs (α = 2, seeds 0..k-1; the
median over the seeds, since the collisions per period vary from period to period), one after the other in one
process, so the figures share the machine's state. ``--prep DIR`` keeps the prepared beds (shared by both).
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

    engine, tc, alpha, seed, periods, transient, prep, *extra = args
    c = RunConfig(engine=engine, contact_time=tc, alpha=alpha, seed=seed, periods=periods, transient=transient,
                  **(extra[0] if extra else {}))
    r = run(c, prepared_dir=prep)
    s = r.summary
    shake = s["steps"] / s["steps_per_s"]
    return (engine, tc, alpha, seed, {k: s[k] for k in OBS}, shake / (periods + transient), s["events"],
            s["tc_elastic_fraction"], s["rest_fraction"])


def agree(a) -> None:
    tcs = tuple(float(x) for x in a.tcs.split(","))
    alphas = tuple(float(x) for x in a.alphas.split(","))
    extra = {"wall_factor": a.wall_factor, "tangential_ratio": a.tangential_ratio}
    with _prep_dir(a) as prep:
        jobs = [(e, tc, al, sd, a.periods, a.transient, prep, extra) for tc in tcs for al in alphas
                for sd in range(a.seeds) for e in ("soft", "event")]
        jobs.sort(key=lambda j: (j[1], j[0]))  # the costly soft runs at small t_c last, preparations shared
        with ProcessPoolExecutor(a.jobs) as pool:
            res = list(pool.map(one, jobs))
    print(f"soft vs event, N = 100, eps = 0.9, wall factor {a.wall_factor:g}, D_t/D_n {a.tangential_ratio:g}, "
          f"{a.transient} + {a.periods} periods, "
          f"{a.seeds} seeds; mean ± s.e. over seeds; z = (event - soft)/sqrt(se_e^2 + se_s^2)")
    print(f"{'t_c':>8} {'alpha':>5} {'obs':>6} {'soft':>17} {'event':>17} {'z':>6}   TC elastic share, rest share, collisions/period")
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
                    rs = np.mean([r[8] for r in rows["event"]])
                    extra = f"   {fr:.3f}, {rs:.3f}, {evp:.3g}"
                print(f"{tc:>8g} {al:>5g} {k:>6} {m['soft']:>9.4g} ± {se['soft']:<6.2g} {m['event']:>9.4g} ± "
                      f"{se['event']:<6.2g} {z:>6.2f}{extra}")


def speed(a) -> None:
    print(f"wall time per period of the shaking (alpha = 2, {a.transient} + {a.periods} periods, N = 100; median over "
          f"seeds 0..{a.seeds - 1})")
    print(f"{'t_c':>8} {'soft s/period':>14} {'event s/period':>15} {'soft/event':>11} {'events/period':>14} "
          f"{'events/s':>10} {'TC share':>9} {'rest share':>10}")
    per = a.periods + a.transient
    with _prep_dir(a) as prep:
        for tc in (0.01, 0.00316, 0.001, 0.0001, 0.00001):
            soft = [one(("soft", tc, 2.0, sd, a.periods, a.transient, prep)) for sd in range(a.seeds)] if tc >= 0.001 else []
            ev = [one(("event", tc, 2.0, sd, a.periods, a.transient, prep)) for sd in range(a.seeds)]
            t_ev = float(np.median([r[5] for r in ev]))
            n_ev = float(np.median([r[6] / per for r in ev]))
            rate = float(np.median([r[6] / per / r[5] for r in ev]))
            tcf = float(np.median([r[7] for r in ev]))
            rest = float(np.median([r[8] for r in ev]))
            t_soft = float(np.median([r[5] for r in soft])) if soft else math.nan
            ratio = f"{t_soft / t_ev:>11.3g}" if soft else f"{'-':>11}"
            s_soft = f"{t_soft:>14.4g}" if soft else f"{'-':>14}"
            print(f"{tc:>8g} {s_soft} {t_ev:>15.4g} {ratio} {n_ev:>14.4g} {rate:>10.3g} {tcf:>9.3f} {rest:>10.3f}",
                  flush=True)


def _prep_dir(a):
    import contextlib
    from pathlib import Path

    if a.prep:
        Path(a.prep).mkdir(parents=True, exist_ok=True)
        return contextlib.nullcontext(a.prep)
    return tempfile.TemporaryDirectory()


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("what", choices=("agree", "speed"))
    p.add_argument("--periods", type=int, default=None)
    p.add_argument("--transient", type=int, default=None)
    p.add_argument("--seeds", type=int, default=3)
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument("--tcs", default="0.0316,0.01,0.00316,0.001", help="agree: contact times [cs]")
    p.add_argument("--alphas", default="2,3", help="agree: accelerations")
    p.add_argument("--wall-factor", type=float, default=20.0, help="agree: the side walls' dissipation factor")
    p.add_argument("--tangential-ratio", type=float, default=1.0, help="agree: D_t/D_n (0: no tangential friction)")
    p.add_argument("--prep", default=None, help="directory for the prepared beds (kept; default: a temporary one)")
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
