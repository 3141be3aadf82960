"""Claim 5, convection and detachment: does the sharp rise of J with t_c coincide with σ dropping below 1,
and is σ ≫ 1 at small t_c? (docs/report.md, "The rules, on the unbiased J").

"The sharp rise" can be read two ways, and the rule says which it tests: the largest absolute slope of
J_u against log t_c (judged), and the rise out of the floor, where Ĵ² first becomes significantly
positive (reported beside it, not judged).
"""

from __future__ import annotations

import math

import numpy as np

from vibrobed.analysis.curves import log_crossing
from vibrobed.analysis.stats import stats_along
from vibrobed.reproduction.render import fmt
from vibrobed.reproduction.rules import AMBIGUOUS, FIXED, K_SCAN, NOT_REPRODUCED, REPRODUCED, Judge, K, combine, constant
from vibrobed.reproduction.verdict import J2, PAPER_J, Verdict, ju_text, measure, measure_note, no_data, signed_sqrt

SIGMA_BIG = 3.0  # "σ ≫ 1" means σ > this at the smallest t_c

RULE5 = (f"Over the t_c of Fig. 4: t_σ = where mean σ first drops below 1 as t_c grows (log σ interpolated "
         f"linearly in log t_c; the crossings of mean ± s.e. give its range). The sharp rise tested is the largest "
         f"absolute slope: t_J = the geometric midpoint of the adjacent t_c pair with the largest ΔJ_u / Δlog t_c "
         f"(J_u of the seed mean of Ĵ²), which must itself be a rise of > {K:g} combined s.e. on Ĵ². Coincidence: "
         f"|log t_σ − log t_J| ≤ one grid step of that pair → reproduced, ≤ two steps → ambiguous, more (or σ never "
         f"crossing 1 while J_u rises sharply) → not reproduced. Reported beside it, not judged: the rise out of the "
         f"floor, t_E = the geometric midpoint below the smallest t_c from which on Ĵ² exceeds 0 by > {K_SCAN:g} s.e. "
         f"at every larger t_c. Second part: σ at the smallest t_c > {SIGMA_BIG:g} ({K:g}-s.e. rule).")


def emergence(tcs: list[float], st, judge: Judge = FIXED) -> tuple[float, int | None]:
    """(t_E, the index of the smallest t_c from which on Ĵ² > 0 by K_SCAN s.e. at every larger t_c): t_E is the
    geometric midpoint between it and the t_c below; nan (None) when the largest t_c is not significant; the
    smallest t_c itself (index 0) when every t_c is."""
    sig = [judge.greater(s, constant(0.0), K_SCAN).verdict == REPRODUCED for s in st]
    if not sig or not sig[-1]:
        return math.nan, None
    i = len(sig) - 1
    while i > 0 and sig[i - 1]:
        i -= 1
    if i == 0:
        return float(tcs[0]), 0
    return float(math.sqrt(tcs[i - 1] * tcs[i])), i


def claim5(ds, judge: Judge = FIXED) -> Verdict:
    """σ crossing 1 coincides with the sharpest rise of J_u in t_c; σ ≫ 1 at the smallest t_c."""
    if ds is None or "contact_time" not in ds.dims or ds.sizes["contact_time"] < 3:
        return no_data(5, RULE5, "the fig4 sweep (dim contact_time, ≥ 3 values) is missing")
    var = measure(ds)
    tcs, sj = stats_along(ds[var], "contact_time")
    _, pj = stats_along(ds[PAPER_J], "contact_time")
    _, ss = stats_along(ds["sigma"], "contact_time")
    lt = np.log10(tcs)
    mj = np.array([signed_sqrt(s.mean) if var == J2 else s.mean for s in sj])
    slopes = np.diff(mj) / np.diff(lt)
    parts, notes = {}, []
    step = float(np.median(np.diff(lt))) if len(lt) > 1 else math.nan
    if np.isfinite(slopes).any():
        i = int(np.nanargmax(slopes))
        rise = judge.greater(sj[i + 1], sj[i], K)
        t_j = float(10 ** ((lt[i] + lt[i + 1]) / 2))
        step = float(lt[i + 1] - lt[i])
        notes.append(f"largest absolute slope of J_u: between t_c = {tcs[i]:g} and {tcs[i + 1]:g} (t_J = {t_j:.3g} cs; "
                     f"J_u {fmt(mj[i])} → {fmt(mj[i + 1])}): {rise.text()} → {rise.verdict}")
    else:
        rise, t_j = None, math.nan
    ms = [s.mean for s in ss]
    cross = log_crossing(tcs, ms, 1.0, "down", ylog=True)
    lo = log_crossing(tcs, [s.mean - (s.se if math.isfinite(s.se) else 0) for s in ss], 1.0, "down", ylog=True)
    hi = log_crossing(tcs, [s.mean + (s.se if math.isfinite(s.se) else 0) for s in ss], 1.0, "down", ylog=True)
    t_s = cross[0] if cross else math.nan
    if cross:
        rng = f" (mean ± s.e. cross at {fmt(lo[0] if lo else math.nan)} … {fmt(hi[0] if hi else math.nan)})"
        notes.append(f"σ drops below 1 at t_σ = {t_s:.3g} cs{rng}" + (f"; further crossings at {cross[1:]}" if len(cross) > 1 else ""))
    else:
        side = "above" if np.nanmin(ms) > 1 else "below" if np.nanmax(ms) < 1 else "around"
        notes.append(f"σ does not drop below 1 within the grid (σ stays {side} 1)")
    gap = math.nan
    if rise is None:
        coincide = AMBIGUOUS
    elif not cross:
        coincide = NOT_REPRODUCED if rise.verdict == REPRODUCED else AMBIGUOUS
    else:
        gap = abs(math.log10(t_s) - math.log10(t_j)) / step
        notes.append(f"|log t_σ − log t_J| = {gap:.2f} grid steps")
        if gap <= 1:
            coincide = REPRODUCED if rise.verdict == REPRODUCED else AMBIGUOUS
        elif gap <= 2:
            coincide = AMBIGUOUS
        else:
            coincide = NOT_REPRODUCED
    t_e, gap_e = math.nan, math.nan
    if var == J2:
        t_e, ie = emergence(tcs, sj, judge)
        if ie is None:
            notes.append("rise out of the floor (not judged): Ĵ² is not significantly positive at the largest t_c")
        elif ie == 0:
            notes.append(f"rise out of the floor (not judged): Ĵ² > 0 by {K_SCAN:g} s.e. at every t_c, down to "
                         f"{tcs[0]:g} cs")
        else:
            gap_e = abs(math.log10(t_s) - math.log10(t_e)) / step if cross else math.nan
            notes.append(f"rise out of the floor (not judged): Ĵ² > 0 by {K_SCAN:g} s.e. from t_c = {tcs[ie]:g} cs on "
                         f"(t_E = {t_e:.3g} cs)" + (f", {gap_e:.2f} grid steps from t_σ" if cross else ""))
    parts["σ = 1 where J_u rises sharply"] = coincide
    big = judge.greater(ss[0], constant(SIGMA_BIG), K)
    parts[f"σ(t_c = {tcs[0]:g}) > {SIGMA_BIG:g}"] = big.verdict
    notes.append(f"σ(t_c = {tcs[0]:g}) − {SIGMA_BIG:g}: {big.text()} → {big.verdict}")
    notes += measure_note(var)
    rows = [[f"{t:g}", ju_text(a, var), p.text(), b.text(), str(a.n)] for t, a, p, b in zip(tcs, sj, pj, ss)]
    return Verdict(5, combine(parts.values()), RULE5, ["t_c [cs]", "J_u" if var == J2 else "J", "paper's J", "σ", "seeds"], rows, notes,
                   parts, data={"t_sigma": t_s, "t_J": t_j, "t_E": t_e, "gap": gap, "gap_E": gap_e,
                                "sigma_smallest": ss[0], "tcs": tcs})
