"""Claim 4, where the bed convects: the regions of Fig. 2, counted per seed (docs/report.md, "The rules, on
the unbiased J").

Near the thresholds a bed can be bistable: at t_c = 0.1 cs some seeds' lower halves flow and others'
stay still, so a mean over seeds describes no bed. The rule counts the seeds in each state instead, and
judges the share of seeds in the claimed state by its Clopper–Pearson interval
(:func:`scipy.stats.binomtest`).
"""

from __future__ import annotations

import math

import numpy as np

from vibrobed.analysis.mobility import MOVE_THRESHOLD_D0
from vibrobed.reproduction.rules import AMBIGUOUS, FIXED, INTERMEDIATE, NOT_REPRODUCED, REPRODUCED, Judge, combine
from vibrobed.reproduction.verdict import Verdict, no_data

MOVING = 1 / 3  # a seed's region convects if more than this fraction of its grains moved > 1 d0
STILL = 0.2  # ... and is still if less than this fraction did
LEVEL = 0.9  # the Clopper–Pearson interval of the share of seeds in the claimed state
MAJORITY = 0.5  # the claimed state holds when that share is above this
BISTABLE = (0.05, 0.95)  # ... and the bed is in two states when the interval lies within this band

RULE4 = (f"From the Fig. 2 runs (α = 2), per run: the fraction of grains displaced by more than "
         f"{MOVE_THRESHOLD_D0:g} d0 over the map window (10 periods), in the lower and upper half of the bed (split at "
         f"the median starting height), in the top layer (the round(L/d0) highest grains) and below it. A seed's "
         f"region 'convects' if its fraction is above {MOVING:.2g} (one grain in three), is 'still' if below "
         f"{STILL:g} (one in five), and is partly mobile in between; the thresholds are our choice (the paper gives "
         f"no numbers). Per t_c and region the seeds in each state are counted. A part holds when the share of seeds "
         f"in the claimed state has a {100 * LEVEL:.0f} % Clopper–Pearson interval wholly above {MAJORITY:g} "
         f"(reproduced), fails when it is wholly below (not reproduced), and is intermediate when the interval "
         f"straddles {MAJORITY:g} but lies within [{BISTABLE[0]:g}, {BISTABLE[1]:g}]: each state is then established "
         f"in more than one seed in twenty, the bed at that t_c has two states and the paper's one picture shows one "
         f"of them. Otherwise the part is ambiguous. No part needs a margin, so each waits for the design's last "
         f"look. The parts: the "
         f"largest t_c of Fig. 2 (0.222 cs) convects in both halves; the middle one (0.1 cs) in the upper half with a "
         f"still lower half; the smallest (0.01 cs) is still below the top layer.")


def state_counts(values) -> dict[str, int]:
    """The seeds of one region in each state: convects (> MOVING), partly mobile, still (< STILL)."""
    v = np.asarray(values, dtype=float).ravel()
    v = v[np.isfinite(v)]
    return {"convects": int((v > MOVING).sum()), "partly": int(((v >= STILL) & (v <= MOVING)).sum()),
            "still": int((v < STILL).sum())}


def share_verdict(k: int, n: int) -> tuple[str, tuple[float, float]]:
    """The verdict of "the claimed state is the majority" from k of n seeds in it, with its interval:
    intermediate when both states are established but neither is the majority."""
    from scipy.stats import binomtest

    if n == 0:
        return AMBIGUOUS, (math.nan, math.nan)
    ci = binomtest(k, n).proportion_ci(confidence_level=LEVEL, method="exact")
    lo, hi = float(ci.low), float(ci.high)
    if lo > MAJORITY:
        return REPRODUCED, (lo, hi)
    if hi < MAJORITY:
        return NOT_REPRODUCED, (lo, hi)
    return (INTERMEDIATE if BISTABLE[0] <= lo and hi <= BISTABLE[1] else AMBIGUOUS), (lo, hi)


def _cell(c: dict[str, int]) -> str:
    return f"{c['convects']} / {c['partly']} / {c['still']}"


def claim4(fr, judge: Judge = FIXED) -> Verdict:
    """Whole volume (largest t_c), upper half (middle), top layer only (smallest), counted per seed. The rule
    needs no margin, so ``judge`` does not change it."""
    if fr is None or "contact_time" not in fr.dims:
        return no_data(4, RULE4, "the fig2 sweep (dim contact_time) or its displacement maps are missing")
    tcs = sorted(fr["contact_time"].values.tolist(), reverse=True)
    counts = {tc: {k: state_counts(fr[k].sel(contact_time=tc).values) for k in ("lower", "upper", "top", "below_top")}
              for tc in tcs}
    rows = [[f"{tc:g}", *(_cell(counts[tc][k]) for k in ("lower", "upper", "top", "below_top")),
             str(sum(counts[tc]["lower"].values()))] for tc in tcs]
    checks = []
    if len(tcs) >= 1:
        checks += [(f"t_c = {tcs[0]:g}: lower half convects", tcs[0], "lower", "convects"),
                   (f"t_c = {tcs[0]:g}: upper half convects", tcs[0], "upper", "convects")]
    if len(tcs) >= 3:
        checks += [(f"t_c = {tcs[1]:g}: upper half convects", tcs[1], "upper", "convects"),
                   (f"t_c = {tcs[1]:g}: lower half still", tcs[1], "lower", "still")]
    if len(tcs) >= 2:
        checks.append((f"t_c = {tcs[-1]:g}: still below the top layer", tcs[-1], "below_top", "still"))
    parts, notes = {}, []
    for name, tc, region, state in checks:
        c = counts[tc][region]
        n = sum(c.values())
        v, (lo, hi) = share_verdict(c[state], n)
        parts[name] = v
        notes.append(f"{name}: {c[state]} of {n} seeds ({100 * LEVEL:.0f} % interval of the share: "
                     f"{lo:.2f}–{hi:.2f}) → {v}")
    if len(tcs) < 3:
        parts["three t_c"] = AMBIGUOUS
        notes.append(f"only {len(tcs)} t_c in the sweep; the claim needs three (whole volume, upper half, top layer)")
    notes.append(f"map window: {fr.attrs.get('displacement_periods', 10)} periods; cells: seeds convecting / partly "
                 f"mobile / still")
    return Verdict(4, combine(parts.values()), RULE4,
                   ["t_c [cs]", "lower half", "upper half", "top layer", "below the top layer", "seeds"], rows, notes,
                   parts, data={"counts": counts})
