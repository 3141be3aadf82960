"""The event engine's own preparation against the soft one: rest height h_cm0, order ψ6 and wall time.

For each seed the event engine's bed is prepared twice, by the soft engine (``event_preparation = "soft"``, the
default: settle, 20 taps at α = 2.5 and settle again at t_c = 0.01 cs) and by the event engine itself
(``"hard"``: the same protocol with the TC model alone, then the resting rule), and the two rest states are
compared: h_cm0 (the centre-of-mass height after the hard-disk gap is opened) and the mean hexatic order |ψ6| of
the grains (freud, neighbours within 1.2 d0; ``vibrobed.runner.fields.hexatic``). A third column, "frozen", is the
event engine's protocol with the resting rule on from the pour (no TC-alone stage). A box of N/100 · 13 d0 keeps
the paper's depth. Prints one line per seed, then mean ± s.e. over seeds of each and z = (hard − soft)/combined
s.e.; with --out also writes them there.

    python -m benchmarks.studies.hard_preparation [--grains 100] [--seeds 0-9] [--rough] [--out FILE]
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from vibrobed.analysis.stats import stat_of
from vibrobed.config import RunConfig
from vibrobed.container import Container
from vibrobed.engines.event import kind as event
from vibrobed.engines.event.kind import hard_preparation
from vibrobed.engines.event.preparation import hard_rest_state
from vibrobed.runner.fields import hexatic

ROUGH = {"friction_coefficient": 0.5, "rotation": True, "event_resting": False, "dt_fraction": 200.0}


def rest_state(n: int, seed: int, how: str, rough: bool = False) -> tuple[float, float, float, bool]:
    """(h_cm0 [mm], mean |ψ6|, wall time [s], settled) of the event engine's bed prepared ``how`` (soft, hard or
    frozen); ``rough``: grains and walls of Coulomb μ = 0.5 with rotation (the study's rough pairs, ROUGH)."""
    c = RunConfig(engine="event", n_grains=n, width=13.0 * n / 100, contact_time=0.001, alpha=2.0, seed=seed,
                  event_preparation="soft" if how == "soft" else "hard", **(ROUGH if rough else {}))
    shaken = Container.from_alpha(c.box_width, c.amplitude, c.alpha, c.gravity)
    t = time.perf_counter()
    if how == "frozen":
        bed = hard_preparation(c, tc_alone=False)
        pos = hard_rest_state(bed.rest_positions, c.diameter * (1.0 - c.event_core_slack), c.box_width,
                              0.5 * c.gravity * c.contact_time**2)
        h = float(np.mean(pos[:, 1]))
    else:
        bed = event.prepare(c, shaken, shaken.period / 100)
        pos, h = bed.rest_positions, bed.h_cm0
    seconds = time.perf_counter() - t
    return h, float(np.mean(hexatic(pos, c.diameter))), seconds, bed.settled


def _seeds(text: str) -> list[int]:
    if "-" in text:
        a, b = text.split("-")
        return list(range(int(a), int(b) + 1))
    return [int(s) for s in text.split(",")]


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grains", type=int, default=100)
    ap.add_argument("--seeds", default="0-9", help="a range A-B or a list A,B,C")
    ap.add_argument("--out", help="also write the table to this file")
    ap.add_argument("--rough", action="store_true",
                    help="grains and walls of Coulomb mu = 0.5 with rotation (the soft preparation at dt = t_c/200)")
    args = ap.parse_args(argv)
    seeds = _seeds(args.seeds)
    lines = [f"N = {args.grains}, box {13.0 * args.grains / 100:g} d0, t_c = 0.001 cs (prepared at 0.01 cs), "
             f"seeds {seeds[0]}..{seeds[-1]}" + (", rough: mu = mu_w = 0.5 with rotation" if args.rough else ""),
             f"{'seed':>4} {'h_cm0 soft':>11} {'h_cm0 hard':>11} {'h frozen':>9} {'psi6 soft':>10} {'psi6 hard':>10} "
             f"{'psi6 frozen':>11} {'s soft':>8} {'s hard':>8}"]
    print("\n".join(lines), flush=True)
    rows = {"soft": [], "hard": [], "frozen": []}
    rest_state(args.grains, seeds[0], "hard", args.rough)  # compile the event kernels before timing
    for seed in seeds:
        soft, hard, frozen = (rest_state(args.grains, seed, how, args.rough) for how in ("soft", "hard", "frozen"))
        rows["soft"].append(soft)
        rows["hard"].append(hard)
        rows["frozen"].append(frozen)
        line = (f"{seed:>4} {soft[0]:>11.4f} {hard[0]:>11.4f} {frozen[0]:>9.4f} {soft[1]:>10.3f} {hard[1]:>10.3f} "
                f"{frozen[1]:>11.3f} {soft[2]:>8.2f} {hard[2]:>8.2f}"
                + ("" if soft[3] and hard[3] else "  (not settled: " + ("soft" if not soft[3] else "hard") + ")"))
        lines.append(line)
        print(line, flush=True)
    for k, name in ((0, "h_cm0 [mm]"), (1, "mean |psi6|"), (2, "wall time [s]")):
        s, h = stat_of([r[k] for r in rows["soft"]]), stat_of([r[k] for r in rows["hard"]])
        se = math.hypot(s.se, h.se)
        z = (h.mean - s.mean) / se if se > 0 else math.nan
        f = stat_of([r[k] for r in rows["frozen"]])
        lines.append(f"{name:>14}: soft {s.text('.4g')}, hard {h.text('.4g')}, z = {z:+.2f} (frozen {f.text('.4g')})")
        print(lines[-1], flush=True)
    if args.out:
        with open(args.out, "w") as f:
            f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
