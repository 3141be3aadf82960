"""The paper's claims 1–6 and the rule that judges each (docs/report.md, "The paper's claims").

Each ``claimN`` takes a small xarray dataset (the sweep of the figure the claim is about, or
``None`` where it is missing) and a :class:`~vibrobed.reproduction.rules.Judge`, and returns a
:class:`Verdict`: reproduced / not reproduced / ambiguous, the rule's text (``RULEN``, printed in
the report), a table of the evidence and the verdict of each part. The rules are fixed before the
data; the thresholds below are theirs. :func:`evaluate` judges all six from a reproduction directory.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from vibrobed.analysis.curves import log_crossing
from vibrobed.analysis.mobility import MOVE_THRESHOLD_D0
from vibrobed.analysis.stats import Stat, spearman, stat_of, stats_along
from vibrobed.reproduction.render import fmt
from vibrobed.reproduction.rules import (
    AMBIGUOUS,
    FIXED,
    K_SCAN,
    NOT_REPRODUCED,
    REPRODUCED,
    Comparison,
    Judge,
    K,
    combine,
    constant,
)

ONSET_MIN_RISE = 0.05  # onset also needs J − J_base > this × the largest mean J of Fig. 1
ONSET_LARGE_OK = 1.25  # claim 2: large t_c starts "near α ≈ 1": α_c ≤ this (ambiguous up to ONSET_LARGE_MAX)
ONSET_LARGE_MAX = 1.5
ONSET_SMALL_MIN = 2.0  # realistic t_c starts "above α = 2": α_c > this (ambiguous down to ONSET_SMALL_AMBIG)
ONSET_SMALL_AMBIG = 1.5
LARGE_TC = 0.1  # "large t_c" of Fig. 1: t_c ≥ this
MOVING = 1 / 3  # claim 4: a region convects if more than this fraction of its grains moved > 1 d0
STILL = 0.2  # ... and is still if less than this fraction did
SIGMA_BIG = 3.0  # claim 5: "σ ≫ 1" means σ > this at the smallest t_c

CLAIMS = {
    1: "J generally grows with α, and falls again at large α as the bed dilutes.",
    2: "For large t_c convection starts near α ≈ 1; for t_c = 0.00316 cs it starts above α = 2.",
    3: "At fixed α = 2, J decreases as t_c decreases.",
    4: "At α = 2: t_c = 0.222 cs convects in the whole volume, 0.1 cs in the upper half, 0.01 cs shows only some "
       "motion in the top layer.",
    5: "The sharp rise of J with t_c coincides with σ dropping below about 1; σ ≫ 1 for realistic t_c.",
    6: "The rolls come from the strong dissipation at the lateral walls: with wall factor 1 instead of 20, "
       "convection weakens.",
}


@dataclass
class Verdict:
    """A claim's verdict, the rule that gave it, and the evidence (a table and notes)."""

    claim: int
    verdict: str
    rule: str
    header: list[str] = field(default_factory=list)
    rows: list[list[str]] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    parts: dict[str, str] = field(default_factory=dict)
    data: dict[str, Any] = field(default_factory=dict)

    @property
    def text(self) -> str:
        """The claim as stated in docs/report.md, "The paper's claims"."""
        return CLAIMS[self.claim]


def no_data(claim: int, rule: str, what: str) -> Verdict:
    """The verdict of a claim whose data is missing: ambiguous, with a note that says what is missing."""
    return Verdict(claim, AMBIGUOUS, rule, notes=[f"no data: {what}"], parts={"data": AMBIGUOUS})


# -- claim 1 ---------------------------------------------------------------------------
RULE1 = (f"For each t_c of Fig. 1: (a) rise — J at the α of the largest mean J exceeds J at the smallest α by "
         f"> {K_SCAN:g} combined s.e. ({K_SCAN:g}, not {K:g}, because the maximum is picked from the scan); (b) fall — "
         f"J at the largest α lies below that maximum by > {K_SCAN:g} s.e. Part (a) must hold for every t_c; part (b) "
         f"for at least one t_c. If no t_c falls significantly, (b) is ambiguous (the grid may not reach dilution), "
         f"never 'not reproduced'.")


def claim1(ds, judge: Judge = FIXED) -> Verdict:
    """J rises from the smallest α to its maximum for every t_c, and falls at the largest α for at least one."""
    if ds is None or "alpha" not in ds.dims or "contact_time" not in ds.dims:
        return no_data(1, RULE1, "the fig1 sweep (dims contact_time × alpha) is missing")
    rows, rises, falls = [], [], []
    for tc in sorted(ds["contact_time"].values.tolist(), reverse=True):
        alphas, st = stats_along(ds["J"].sel(contact_time=tc), "alpha")
        means = np.array([s.mean for s in st])
        if not np.isfinite(means).any():
            rises.append(AMBIGUOUS)
            rows.append([f"{tc:g}", "—", "—", "no data", "no data"])
            continue
        i = int(np.nanargmax(means))
        if i == 0:
            rise = Comparison(0.0, 0.0, K_SCAN, NOT_REPRODUCED, "largest at the smallest α")
        else:
            rise = judge.greater(st[i], st[0], K_SCAN)
        rises.append(rise.verdict)
        if i == len(st) - 1:
            fall_v, fall_txt = AMBIGUOUS, "maximum at the largest α (no dilution within the grid)"
        else:
            fall = judge.greater(st[i], st[-1], K_SCAN)
            fall_v, fall_txt = fall.verdict, f"J(α={alphas[-1]:g}) = {st[-1].text()}: {fall.text()} → {fall.verdict}"
        falls.append(fall_v)
        rows.append([f"{tc:g}", f"{st[0].text()} (α={alphas[0]:g})", f"{st[i].text()} (α={alphas[i]:g})",
                     f"{rise.text()} → {rise.verdict}", fall_txt])
    part_a = combine(rises)
    part_b = REPRODUCED if REPRODUCED in falls else AMBIGUOUS
    return Verdict(1, combine([part_a, part_b]), RULE1,
                   ["t_c [cs]", "J at smallest α", "largest mean J", "(a) rise", "(b) fall at the largest α"], rows,
                   parts={"(a) rise with α": part_a, "(b) fall at large α": part_b})


# -- claim 2 ---------------------------------------------------------------------------
RULE2 = (f"Onset α_c(t_c): the smallest α of the grid where J exceeds the baseline J(smallest α) by > {K_SCAN:g} "
         f"combined s.e. and by more than {ONSET_MIN_RISE:g} × the largest mean J of Fig. 1 (so a significant but "
         f"negligible flux is not an onset). The onset lies between the previous grid point and α_c; α_c is quoted "
         f"± half the spacing to its neighbouring grid points (grid resolution; no bootstrap). Large t_c "
         f"(≥ {LARGE_TC:g} cs): α_c ≤ {ONSET_LARGE_OK:g} reproduced, ≤ {ONSET_LARGE_MAX:g} ambiguous, later or never "
         f"not reproduced. The smallest t_c: α_c > {ONSET_SMALL_MIN:g} or no onset in a grid reaching above "
         f"{ONSET_SMALL_MIN:g} reproduced; {ONSET_SMALL_AMBIG:g} < α_c ≤ {ONSET_SMALL_MIN:g} ambiguous; "
         f"α_c ≤ {ONSET_SMALL_AMBIG:g} not reproduced.")


def onset(alphas: list[float], stats: list[Stat], min_rise: float = 0.0, k: float = K_SCAN,
          judge: Judge = FIXED) -> int | None:
    """Index of the first α whose J exceeds the baseline (index 0) by k s.e. and by ``min_rise``; None if none."""
    base = stats[0]
    for i in range(1, len(stats)):
        c = judge.greater(stats[i], base, k)
        if c.verdict == REPRODUCED and c.diff > min_rise:
            return i
    return None


def onset_min_rise(ds) -> tuple[float, float]:
    """(the largest seed-mean J of ``ds``, claim 2's minimum rise for an onset: ONSET_MIN_RISE × it; 0 without data)."""
    mean_all = ds["J"].mean("seed", skipna=True).values
    jmax = float(np.nanmax(mean_all)) if np.isfinite(mean_all).any() else math.nan
    return jmax, ONSET_MIN_RISE * jmax if math.isfinite(jmax) else 0.0


def claim2(ds, judge: Judge = FIXED) -> Verdict:
    """Onset near α ≈ 1 for large t_c, above α = 2 for the smallest t_c."""
    if ds is None or "alpha" not in ds.dims or "contact_time" not in ds.dims:
        return no_data(2, RULE2, "the fig1 sweep (dims contact_time × alpha) is missing")
    tcs = sorted(ds["contact_time"].values.tolist(), reverse=True)
    jmax, min_rise = onset_min_rise(ds)
    large = [t for t in tcs if t >= LARGE_TC] or tcs[:1]
    small = tcs[-1] if len(tcs) > 1 and tcs[-1] not in large else None
    rows, parts, onsets = [], {}, {}
    for tc in tcs:
        alphas, st = stats_along(ds["J"].sel(contact_time=tc), "alpha")
        i = onset(alphas, st, min_rise, judge=judge)
        if i is None:
            onsets[tc] = None
            txt, bracket = f"none up to α = {alphas[-1]:g}", f"> {alphas[-1]:g}"
        else:
            lo = (alphas[i] - alphas[i - 1]) / 2
            hi = (alphas[i + 1] - alphas[i]) / 2 if i + 1 < len(alphas) else lo
            onsets[tc] = alphas[i]
            txt = f"{alphas[i]:g} (−{lo:.2g}/+{hi:.2g})"
            bracket = f"({alphas[i - 1]:g}, {alphas[i]:g}]"
        role = "large" if tc in large else ("smallest" if tc == small else "—")
        if tc in large:
            a = onsets[tc]
            v = NOT_REPRODUCED if a is None else REPRODUCED if a <= ONSET_LARGE_OK else AMBIGUOUS if a <= ONSET_LARGE_MAX else NOT_REPRODUCED
            parts[f"large t_c = {tc:g}"] = v
        elif tc == small:
            a = onsets[tc]
            if a is None:
                v = REPRODUCED if alphas[-1] > ONSET_SMALL_MIN else AMBIGUOUS
            else:
                v = REPRODUCED if a > ONSET_SMALL_MIN else AMBIGUOUS if a > ONSET_SMALL_AMBIG else NOT_REPRODUCED
            parts[f"smallest t_c = {tc:g}"] = v
        else:
            v = "(not judged)"
        rows.append([f"{tc:g}", role, st[0].text(), txt, bracket, v])
    notes = [f"minimum rise for an onset: {ONSET_MIN_RISE:g} × {fmt(jmax)} = {fmt(min_rise)} cells/sample"]
    if small is None:
        parts["smallest t_c"] = AMBIGUOUS
        notes.append("the grid has no small t_c (< 0.1 cs) to test the second half of the claim")
    return Verdict(2, combine(parts.values()), RULE2,
                   ["t_c [cs]", "role", "baseline J (smallest α)", "onset α_c", "onset lies in", "verdict"], rows, notes,
                   parts, data={"onsets": onsets, "min_rise": min_rise})


# -- claim 3 ---------------------------------------------------------------------------
RULE3 = (f"Over the t_c of Fig. 4 (α = 2): the Spearman rank correlation ρ of mean J with t_c must be > 0, and J at "
         f"the largest t_c must exceed J at the smallest by > {K:g} combined s.e. Both → reproduced; ρ ≤ 0 or the "
         f"wrong sign of that difference → not reproduced; otherwise ambiguous.")


def claim3(ds, judge: Judge = FIXED) -> Verdict:
    """At fixed α, J decreases as t_c decreases."""
    if ds is None or "contact_time" not in ds.dims or ds.sizes["contact_time"] < 2:
        return no_data(3, RULE3, "the fig4 sweep (dim contact_time, ≥ 2 values) is missing")
    tcs, st = stats_along(ds["J"], "contact_time")
    rho = spearman(tcs, [s.mean for s in st])
    end = judge.greater(st[-1], st[0], K)
    if (math.isfinite(rho) and rho <= 0) or end.verdict == NOT_REPRODUCED:
        v = NOT_REPRODUCED
    elif math.isfinite(rho) and rho > 0 and end.verdict == REPRODUCED:
        v = REPRODUCED
    else:
        v = AMBIGUOUS
    rows = [[f"{t:g}", s.text(), str(s.n)] for t, s in zip(tcs, st)]
    notes = [f"Spearman ρ(t_c, J) = {fmt(rho, '.2f')} over {len(tcs)} t_c",
             f"J(t_c = {tcs[-1]:g}) − J(t_c = {tcs[0]:g}): {end.text()} → {end.verdict}"]
    return Verdict(3, v, RULE3, ["t_c [cs]", "J [cells/sample]", "seeds"], rows, notes,
                   {"ρ > 0": REPRODUCED if rho > 0 else NOT_REPRODUCED if math.isfinite(rho) else AMBIGUOUS,
                    "J(largest) > J(smallest)": end.verdict}, data={"rho": rho})


# -- claim 4 ---------------------------------------------------------------------------
RULE4 = (f"From the Fig. 2 runs (α = 2), per run: the fraction of grains displaced by more than "
         f"{MOVE_THRESHOLD_D0:g} d0 over the map window (10 periods), in the lower and upper half of the bed (split at "
         f"the median starting height), in the top layer (the round(L/d0) highest grains) and below it; then mean ± "
         f"s.e. over seeds. A region 'convects' if its fraction is above {MOVING:.2g} (one grain in three), is 'still' "
         f"if below {STILL:g} (one in five); in between it is partly mobile. These thresholds are our choice (the paper "
         f"gives no numbers; we set them after looking at quick-run maps, before the full runs); each comparison "
         f"with a threshold uses the {K:g}-s.e. rule. The largest t_c of Fig. 2 (0.222 cs) must convect in both "
         f"halves; the middle one (0.1 cs) in the upper half with a still lower half; the smallest (0.01 cs) must be "
         f"still below the top layer.")


def claim4(fr, judge: Judge = FIXED) -> Verdict:
    """Whole volume (largest t_c), upper half (middle), top layer only (smallest)."""
    if fr is None or "contact_time" not in fr.dims:
        return no_data(4, RULE4, "the fig2 sweep (dim contact_time) or its displacement maps are missing")
    tcs = sorted(fr["contact_time"].values.tolist(), reverse=True)
    rows, parts = [], {}
    st = {tc: {k: stat_of(fr[k].sel(contact_time=tc).values) for k in ("lower", "upper", "top", "below_top")} for tc in tcs}
    for tc in tcs:
        s = st[tc]
        rows.append([f"{tc:g}", s["lower"].text(".2f"), s["upper"].text(".2f"), s["top"].text(".2f"),
                     s["below_top"].text(".2f"), str(s["lower"].n)])
    moving, still = constant(MOVING), constant(STILL)
    checks = []
    if len(tcs) >= 1:
        a = tcs[0]
        checks += [(f"t_c = {a:g}: lower half convects", judge.greater(st[a]["lower"], moving)),
                   (f"t_c = {a:g}: upper half convects", judge.greater(st[a]["upper"], moving))]
    if len(tcs) >= 3:
        b = tcs[1]
        checks += [(f"t_c = {b:g}: upper half convects", judge.greater(st[b]["upper"], moving)),
                   (f"t_c = {b:g}: lower half still", judge.greater(still, st[b]["lower"]))]
    if len(tcs) >= 2:
        c = tcs[-1]
        checks.append((f"t_c = {c:g}: still below the top layer", judge.greater(still, st[c]["below_top"])))
    for name, c in checks:
        parts[name] = c.verdict
    notes = [f"{name}: {c.text()} → {c.verdict}" for name, c in checks]
    if len(tcs) < 3:
        parts["three t_c"] = AMBIGUOUS
        notes.append(f"only {len(tcs)} t_c in the sweep; the claim needs three (whole volume, upper half, top layer)")
    dp = fr.attrs.get("displacement_periods", 10)
    notes.append(f"map window: {dp} periods")
    return Verdict(4, combine(parts.values()), RULE4,
                   ["t_c [cs]", "lower half", "upper half", "top layer", "below top layer", "seeds"], rows, notes, parts)


# -- claim 5 ---------------------------------------------------------------------------
RULE5 = (f"Over the t_c of Fig. 4: t_σ = where mean σ first drops below 1 as t_c grows (log σ interpolated "
         f"linearly in log t_c; the crossings of mean ± s.e. give its range); t_J = the geometric midpoint of the adjacent t_c pair "
         f"with the largest ΔJ / Δlog t_c, which must itself be a rise of > {K:g} combined s.e. Coincidence: "
         f"|log t_σ − log t_J| ≤ one grid step of that pair → reproduced, ≤ two steps → ambiguous, more (or σ never "
         f"crossing 1 while J rises sharply) → not reproduced. Second part: σ at the smallest t_c > {SIGMA_BIG:g} "
         f"({K:g}-s.e. rule).")


def claim5(ds, judge: Judge = FIXED) -> Verdict:
    """σ crossing 1 coincides with the sharpest rise of J in t_c; σ ≫ 1 at the smallest t_c."""
    if ds is None or "contact_time" not in ds.dims or ds.sizes["contact_time"] < 3:
        return no_data(5, RULE5, "the fig4 sweep (dim contact_time, ≥ 3 values) is missing")
    tcs, sj = stats_along(ds["J"], "contact_time")
    _, ss = stats_along(ds["sigma"], "contact_time")
    lt = np.log10(tcs)
    mj = np.array([s.mean for s in sj])
    slopes = np.diff(mj) / np.diff(lt)
    parts, notes = {}, []
    if np.isfinite(slopes).any():
        i = int(np.nanargmax(slopes))
        rise = judge.greater(sj[i + 1], sj[i], K)
        t_j = float(10 ** ((lt[i] + lt[i + 1]) / 2))
        step = float(lt[i + 1] - lt[i])
        notes.append(f"sharpest rise of J: between t_c = {tcs[i]:g} and {tcs[i + 1]:g} (t_J = {t_j:.3g} cs): "
                     f"{rise.text()} → {rise.verdict}")
    else:
        rise, t_j, step = None, math.nan, math.nan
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
    parts["σ = 1 where J rises sharply"] = coincide
    big = judge.greater(ss[0], constant(SIGMA_BIG), K)
    parts[f"σ(t_c = {tcs[0]:g}) > {SIGMA_BIG:g}"] = big.verdict
    notes.append(f"σ(t_c = {tcs[0]:g}) − {SIGMA_BIG:g}: {big.text()} → {big.verdict}")
    rows = [[f"{t:g}", a.text(), b.text(), str(a.n)] for t, a, b in zip(tcs, sj, ss)]
    return Verdict(5, combine(parts.values()), RULE5, ["t_c [cs]", "J [cells/sample]", "σ", "seeds"], rows, notes, parts,
                   data={"t_sigma": t_s, "t_J": t_j})


# -- claim 6 ---------------------------------------------------------------------------
RULE6 = (f"For each t_c of the walls sweep (0.222 and 0.1 cs, α = 2): J with the paper's lateral-wall factor (20) "
         f"must exceed J with factor 1 by > {K:g} combined s.e. Every t_c → reproduced; J(1) ≥ J(20) at any t_c → not "
         f"reproduced; otherwise ambiguous.")


def claim6(ds, judge: Judge = FIXED) -> Verdict:
    """J(wall factor 1) < J(wall factor 20) at each t_c."""
    if ds is None or "wall_factor" not in ds.dims or ds.sizes["wall_factor"] < 2:
        return no_data(6, RULE6, "the walls sweep (dims wall_factor × contact_time) is missing")
    wfs = sorted(ds["wall_factor"].values.tolist())
    lo, hi = wfs[0], wfs[-1]
    tcs = sorted(ds["contact_time"].values.tolist(), reverse=True) if "contact_time" in ds.dims else [None]
    rows, parts = [], {}
    for tc in tcs:
        sel = ds["J"] if tc is None else ds["J"].sel(contact_time=tc)
        a, b = stat_of(sel.sel(wall_factor=hi).values), stat_of(sel.sel(wall_factor=lo).values)
        c = judge.greater(a, b, K)
        name = "all" if tc is None else f"t_c = {tc:g}"
        parts[name] = c.verdict
        rows.append([name, a.text(), b.text(), c.text(), c.verdict])
    return Verdict(6, combine(parts.values()), RULE6,
                   ["", f"J, wall factor {hi:g}", f"J, wall factor {lo:g}", "J(20) − J(1)", "verdict"], rows, parts=parts)


# -- all six ---------------------------------------------------------------------------
def evaluate(out: str | Path, judge: Judge = FIXED) -> list[Verdict]:
    """The verdicts of claims 1–6 from the sweeps in ``out`` (``out/fig1`` … ``out/walls``), on the paper's t_c."""
    from vibrobed.analysis.mobility import fractions_dataset
    from vibrobed.analysis.sweeps import paper_grid, sweep_or_none

    out = Path(out)
    fig1 = paper_grid(sweep_or_none(out, "fig1"))
    fig4 = paper_grid(sweep_or_none(out, "fig4"))
    fr = fractions_dataset(out / "fig2") if (out / "fig2" / "sweep.nc").exists() else None
    return [claim1(fig1, judge), claim2(fig1, judge), claim3(fig4, judge), claim4(fr, judge), claim5(fig4, judge),
            claim6(sweep_or_none(out, "walls"), judge)]
