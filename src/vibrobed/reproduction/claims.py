"""The paper's claims 1–6 and the rule that judges each (docs/report.md, "The paper's claims" and "The rules,
on the unbiased J").

Each ``claimN`` takes a small xarray dataset (the sweep of the figure the claim is about, or
``None`` where it is missing) and a :class:`~vibrobed.reproduction.rules.Judge`, and returns a
:class:`~vibrobed.reproduction.verdict.Verdict`: reproduced / not reproduced / intermediate / ambiguous,
the rule's text (``RULEN``, printed in the report), a table of the evidence and the verdict of each part.
The rules judge the seed mean of the unbiased Ĵ² (:mod:`vibrobed.reproduction.verdict`), with the paper's
J beside it. The rules are fixed before the data; the thresholds below are theirs. Claims 4 and 5 are in
:mod:`vibrobed.reproduction.regions` and :mod:`vibrobed.reproduction.detachment`; :func:`evaluate` judges
all six from a reproduction directory.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from vibrobed.analysis.onsets import Onset, grid_bracket, onset_table
from vibrobed.analysis.stats import spearman, stat_of, stats_along
from vibrobed.reproduction.detachment import RULE5, SIGMA_BIG, claim5
from vibrobed.reproduction.regions import MOVING, RULE4, STILL, claim4
from vibrobed.reproduction.render import fmt
from vibrobed.reproduction.rules import (
    AMBIGUOUS,
    FIXED,
    INTERMEDIATE,
    K_SCAN,
    NOT_REPRODUCED,
    REPRODUCED,
    Comparison,
    Judge,
    K,
    combine,
)
from vibrobed.reproduction.verdict import (
    CLAIMS,
    J2,
    PAPER_J,
    Verdict,
    ju_text,
    measure,
    measure_note,
    no_data,
    signed_sqrt,
    unit_name,
)

__all__ = ["CLAIMS", "LARGE_TC", "MOVING", "ONSET_LARGE_MAX", "ONSET_LARGE_OK", "ONSET_MIN_RISE", "ONSET_SMALL_AMBIG",
           "ONSET_SMALL_MIN", "RULE1", "RULE2", "RULE3", "RULE4", "RULE5", "RULE6", "SIGMA_BIG", "STILL", "Verdict",
           "claim1", "claim2", "claim3", "claim4", "claim5", "claim6", "evaluate", "onset_min_rise", "onset_threshold",
           "onsets"]

ONSET_MIN_RISE = 0.05  # the onset threshold: this × the largest seed-mean J_u of Fig. 1 (J: a rise over the baseline)
ONSET_LARGE_OK = 1.25  # claim 2: large t_c starts "near α ≈ 1": α_c ≤ this (intermediate up to ONSET_LARGE_MAX)
ONSET_LARGE_MAX = 1.5
ONSET_SMALL_MIN = 2.0  # the smallest t_c starts "above α = 2": α_c > this (intermediate down to ONSET_SMALL_AMBIG)
ONSET_SMALL_AMBIG = 1.5
LARGE_TC = 0.1  # "large t_c" of Fig. 1: t_c ≥ this


# -- claim 1 ---------------------------------------------------------------------------
RULE1 = (f"On the seed mean of Ĵ², for each t_c of Fig. 1: (a) rise — Ĵ² at the α of its largest seed mean exceeds "
         f"Ĵ² at the smallest α by > {K_SCAN:g} combined s.e. ({K_SCAN:g}, not {K:g}, because the maximum is picked "
         f"from the scan); (b) fall — Ĵ² at the largest α lies below that maximum by > {K_SCAN:g} s.e. Part (a) must "
         f"hold for every t_c; part (b) for at least one t_c. If no t_c falls significantly, (b) is ambiguous (the "
         f"grid may not reach dilution), never 'not reproduced'.")


def claim1(ds, judge: Judge = FIXED) -> Verdict:
    """Ĵ² rises from the smallest α to its maximum for every t_c, and falls at the largest α for at least one."""
    if ds is None or "alpha" not in ds.dims or "contact_time" not in ds.dims:
        return no_data(1, RULE1, "the fig1 sweep (dims contact_time × alpha) is missing")
    var = measure(ds)
    rows, rises, falls = [], [], []
    for tc in sorted(ds["contact_time"].values.tolist(), reverse=True):
        alphas, st = stats_along(ds[var].sel(contact_time=tc), "alpha")
        _, pj = stats_along(ds[PAPER_J].sel(contact_time=tc), "alpha")
        means = np.array([s.mean for s in st])
        if not np.isfinite(means).any():
            rises.append(AMBIGUOUS)
            rows.append([f"{tc:g}", "—", "—", "no data", "no data", "—"])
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
            fall_v = fall.verdict
            fall_txt = f"at α = {alphas[-1]:g}: {ju_text(st[-1], var)}; {fall.text()} → {fall.verdict}"
        falls.append(fall_v)
        rows.append([f"{tc:g}", f"{ju_text(st[0], var)} (α={alphas[0]:g})", f"{ju_text(st[i], var)} (α={alphas[i]:g})",
                     f"{rise.text()} → {rise.verdict}", fall_txt, f"{pj[0].text()} / {pj[i].text()}"])
    part_a = combine(rises)
    part_b = REPRODUCED if REPRODUCED in falls else AMBIGUOUS
    return Verdict(1, combine([part_a, part_b]), RULE1,
                   ["t_c [cs]", f"{unit_name(var)} at the smallest α", "at its largest mean", "(a) rise (Δ on Ĵ²)",
                    "(b) fall at the largest α", "paper's J there (smallest α / maximum)"], rows, measure_note(var),
                   parts={"(a) rise with α": part_a, "(b) fall at large α": part_b})


# -- claim 2 ---------------------------------------------------------------------------
RULE2 = (f"Onset α_c(t_c): where the seed-mean J_u(α) first rises through J_th = {ONSET_MIN_RISE:g} × the largest "
         f"seed-mean J_u of Fig. 1 (on Ĵ²: through J_th², interpolated linearly in α; no baseline, since Ĵ² has no "
         f"floor), on the grid bisected twice near each onset, with the 90 % percentile interval of 2000 bootstrap "
         f"resamples of the seeds. Large t_c (≥ {LARGE_TC:g} cs): the interval wholly ≤ {ONSET_LARGE_OK:g} → "
         f"reproduced; wholly > {ONSET_LARGE_MAX:g}, or no onset → not reproduced; wholly inside "
         f"({ONSET_LARGE_OK:g}, {ONSET_LARGE_MAX:g}] → intermediate; across {ONSET_LARGE_OK:g} or "
         f"{ONSET_LARGE_MAX:g} → ambiguous. The smallest t_c: wholly > {ONSET_SMALL_MIN:g} (open to +∞ where "
         f"resamples have no onset in a grid reaching above {ONSET_SMALL_MIN:g}) → reproduced; wholly ≤ "
         f"{ONSET_SMALL_AMBIG:g} → not reproduced; wholly inside ({ONSET_SMALL_AMBIG:g}, {ONSET_SMALL_MIN:g}] → "
         f"intermediate; across {ONSET_SMALL_AMBIG:g} or {ONSET_SMALL_MIN:g} → ambiguous.")


def onset_threshold(ds, var: str | None = None) -> tuple[float, float]:
    """(the largest seed mean of ``var`` over ``ds`` in J's units, the onset threshold in ``var``'s units): on Ĵ²,
    (J_u,max, (ONSET_MIN_RISE·J_u,max)²), an absolute threshold; on the paper's J, (J_max, ONSET_MIN_RISE·J_max),
    a rise over the baseline (vibrobed 0.2's rule)."""
    var = var or measure(ds)
    mean_all = ds[var].mean("seed", skipna=True).values
    top = float(np.nanmax(mean_all)) if np.isfinite(mean_all).any() else math.nan
    if var == J2:
        ju_max = signed_sqrt(top)
        return ju_max, (ONSET_MIN_RISE * ju_max) ** 2 if math.isfinite(ju_max) and ju_max > 0 else 0.0
    return top, ONSET_MIN_RISE * top if math.isfinite(top) else 0.0


def onset_min_rise(ds) -> tuple[float, float]:
    """vibrobed 0.2's onset rule on the paper's J: (the largest seed-mean J, ONSET_MIN_RISE × it)."""
    return onset_threshold(ds, PAPER_J)


def onsets(ds, threshold: float | None = None, var: str | None = None) -> dict[float, Onset]:
    """Claim 2's onsets α_c(t_c) of a sweep (contact_time, alpha, seed) with their bootstrap intervals: on Ĵ²
    through the absolute threshold, or on J over its baseline (``threshold``: of :func:`onset_threshold`)."""
    var = var or measure(ds)
    if threshold is None:
        threshold = onset_threshold(ds, var)[1]
    return onset_table(ds, threshold, var=var, absolute=var == J2)


def _band(o: Onset, ok_at_most: float, bad_above: float, large: bool, grid_top: float) -> str:
    """Claim 2's verdict of one onset interval against its band."""
    if o.n_seeds == 0 or math.isnan(o.lo):
        return AMBIGUOUS
    lo, hi = o.lo, o.hi
    if large:  # early is good: ≤ ok, intermediate up to bad, late beyond
        if hi <= ok_at_most:
            return REPRODUCED
        if lo > bad_above:
            return NOT_REPRODUCED
        return INTERMEDIATE if lo > ok_at_most and hi <= bad_above else AMBIGUOUS
    # the smallest t_c: late is good (> bad_above = ONSET_SMALL_MIN), early (≤ ok_at_most = ONSET_SMALL_AMBIG) fails
    if lo > bad_above:
        return REPRODUCED if math.isfinite(lo) or grid_top > bad_above else AMBIGUOUS
    if hi <= ok_at_most:
        return NOT_REPRODUCED
    return INTERMEDIATE if lo > ok_at_most and hi <= bad_above else AMBIGUOUS


def claim2(ds, judge: Judge = FIXED, threshold: float | None = None) -> Verdict:
    """Onset near α ≈ 1 for large t_c, above α = 2 for the smallest t_c, judged on the onsets' intervals.
    ``ds``: Fig. 1 with its bisection points (``merged_fig1``); ``threshold``: of :func:`onset_threshold` (by
    default from ``ds``). The rule needs no margin, so ``judge`` does not change it."""
    if ds is None or "alpha" not in ds.dims or "contact_time" not in ds.dims:
        return no_data(2, RULE2, "the fig1 sweep (dims contact_time × alpha) is missing")
    var = measure(ds)
    top, thr = onset_threshold(ds, var)
    if threshold is not None:
        thr = threshold
    table = onsets(ds, thr, var)
    paper = onsets(ds, onset_min_rise(ds)[1], PAPER_J)  # vibrobed 0.2's onset on J, beside
    tcs = sorted(table, reverse=True)
    large = [t for t in tcs if t >= LARGE_TC] or tcs[:1]
    small = tcs[-1] if len(tcs) > 1 and tcs[-1] not in large else None
    rows, parts = [], {}
    for tc in tcs:
        o = table[tc]
        row = ds[var].sel(contact_time=tc).dropna("alpha", how="all")
        alphas = sorted(row["alpha"].values.tolist())
        st0 = stat_of(row.sel(alpha=alphas[0]).values) if alphas else None
        br = grid_bracket(alphas, o) if alphas else None
        if tc in large:
            v = _band(o, ONSET_LARGE_OK, ONSET_LARGE_MAX, True, alphas[-1] if alphas else math.nan)
            parts[f"large t_c = {tc:g}"] = v
            role = "large"
        elif tc == small:
            v = _band(o, ONSET_SMALL_AMBIG, ONSET_SMALL_MIN, False, alphas[-1] if alphas else math.nan)
            parts[f"smallest t_c = {tc:g}"] = v
            role = "smallest"
        else:
            v, role = "(not judged)", "—"
        rows.append([f"{tc:g}", role, ju_text(st0, var) if st0 else "—", o.text(),
                     "—" if br is None else f"({br[0]:g}, {br[1]:g}]", str(o.n_seeds), paper[tc].text(), v])
    th_j = signed_sqrt(thr) if var == J2 else thr
    notes = [f"onset threshold: J_th = {ONSET_MIN_RISE:g} × {fmt(top)} = {fmt(th_j)} cells/sample"
             + (f" (Ĵ² = {fmt(thr)})" if var == J2 else " over the baseline"), *measure_note(var),
             "the last column but one: the onset of the paper's J by vibrobed 0.2's rule (baseline + "
             f"{ONSET_MIN_RISE:g} × the largest mean J), for comparison"]
    if small is None:
        parts["smallest t_c"] = AMBIGUOUS
        notes.append("the grid has no small t_c (< 0.1 cs) to test the second half of the claim")
    return Verdict(2, combine(parts.values()), RULE2,
                   ["t_c [cs]", "role", f"{unit_name(var)} at the smallest α", "onset α_c [90 % interval]",
                    "grid interval", "seeds", "α_c of the paper's J", "verdict"], rows, notes, parts,
                   data={"onsets": table, "threshold": thr, "threshold_J": th_j, "var": var})


# -- claim 3 ---------------------------------------------------------------------------
RULE3 = (f"Over the t_c of Fig. 4 (α = 2), on the seed mean of Ĵ²: Spearman's rank correlation ρ of the seed means "
         f"with t_c must be > 0, and Ĵ² at the largest t_c must exceed Ĵ² at the smallest by > {K:g} combined s.e. "
         f"Both → reproduced; ρ ≤ 0 or the wrong sign of that difference → not reproduced; otherwise ambiguous.")


def claim3(ds, judge: Judge = FIXED) -> Verdict:
    """At fixed α, Ĵ² decreases as t_c decreases."""
    if ds is None or "contact_time" not in ds.dims or ds.sizes["contact_time"] < 2:
        return no_data(3, RULE3, "the fig4 sweep (dim contact_time, ≥ 2 values) is missing")
    var = measure(ds)
    tcs, st = stats_along(ds[var], "contact_time")
    _, pj = stats_along(ds[PAPER_J], "contact_time")
    rho = spearman(tcs, [s.mean for s in st])
    end = judge.greater(st[-1], st[0], K)
    if (math.isfinite(rho) and rho <= 0) or end.verdict == NOT_REPRODUCED:
        v = NOT_REPRODUCED
    elif math.isfinite(rho) and rho > 0 and end.verdict == REPRODUCED:
        v = REPRODUCED
    else:
        v = AMBIGUOUS
    rows = [[f"{t:g}", ju_text(s, var), a.text(), str(s.n)] for t, s, a in zip(tcs, st, pj)]
    notes = [f"Spearman ρ(t_c, mean {'Ĵ²' if var == J2 else 'J'}) = {fmt(rho, '.2f')} over {len(tcs)} t_c",
             f"t_c = {tcs[-1]:g} against {tcs[0]:g}: {end.text()} → {end.verdict}", *measure_note(var)]
    return Verdict(3, v, RULE3, ["t_c [cs]", unit_name(var), "paper's J", "seeds"], rows, notes,
                   {"ρ > 0": REPRODUCED if rho > 0 else NOT_REPRODUCED if math.isfinite(rho) else AMBIGUOUS,
                    "largest t_c above the smallest": end.verdict},
                   data={"rho": rho, "ends": (st[0], st[-1]), "tcs": tcs, "var": var})


# -- claim 6 ---------------------------------------------------------------------------
RULE6 = (f"For each t_c of the walls sweep (0.222 and 0.1 cs, α = 2), on the seed mean of Ĵ²: with the paper's "
         f"lateral-wall factor (20) it must exceed that with factor 1 by > {K:g} combined s.e. Every t_c → reproduced; "
         f"the wrong sign at any t_c → not reproduced; otherwise ambiguous.")


def claim6(ds, judge: Judge = FIXED) -> Verdict:
    """Ĵ²(wall factor 1) < Ĵ²(wall factor 20) at each t_c."""
    if ds is None or "wall_factor" not in ds.dims or ds.sizes["wall_factor"] < 2:
        return no_data(6, RULE6, "the walls sweep (dims wall_factor × contact_time) is missing")
    var = measure(ds)
    wfs = sorted(ds["wall_factor"].values.tolist())
    lo, hi = wfs[0], wfs[-1]
    tcs = sorted(ds["contact_time"].values.tolist(), reverse=True) if "contact_time" in ds.dims else [None]
    rows, parts, values = [], {}, {}
    for tc in tcs:
        sel = ds if tc is None else ds.sel(contact_time=tc)
        a, b = stat_of(sel[var].sel(wall_factor=hi).values), stat_of(sel[var].sel(wall_factor=lo).values)
        pa, pb = stat_of(sel[PAPER_J].sel(wall_factor=hi).values), stat_of(sel[PAPER_J].sel(wall_factor=lo).values)
        c = judge.greater(a, b, K)
        name = "all" if tc is None else f"t_c = {tc:g}"
        parts[name] = c.verdict
        values[tc] = (a, b)
        rows.append([name, ju_text(a, var), ju_text(b, var), c.text(), f"{pa.text()} / {pb.text()}", c.verdict])
    return Verdict(6, combine(parts.values()), RULE6,
                   ["", f"J_u, wall factor {hi:g}", f"J_u, wall factor {lo:g}", "Δ on Ĵ²",
                    f"paper's J ({hi:g} / {lo:g})", "verdict"], rows, measure_note(var), parts=parts,
                   data={"values": values, "var": var})


# -- all six ---------------------------------------------------------------------------
def evaluate(out: str | Path, judge: Judge = FIXED) -> list[Verdict]:
    """The verdicts of claims 1–6 from the sweeps in ``out`` (``out/fig1`` … ``out/walls``), on the paper's t_c;
    claim 2 on Fig. 1 with its bisection points (``fig1-refine``), its threshold from Fig. 1's grid."""
    from vibrobed.analysis.mobility import fractions_dataset
    from vibrobed.analysis.sweeps import merged_fig1, paper_grid, sweep_or_none

    out = Path(out)
    fig1 = paper_grid(sweep_or_none(out, "fig1"))
    fig4 = paper_grid(sweep_or_none(out, "fig4"))
    fr = fractions_dataset(out / "fig2") if (out / "fig2" / "sweep.nc").exists() else None
    merged = paper_grid(merged_fig1(out)) if fig1 is not None else None
    thr = onset_threshold(fig1)[1] if fig1 is not None and "alpha" in fig1.dims else None
    return [claim1(fig1, judge), claim2(merged, judge, thr), claim3(fig4, judge), claim4(fr, judge),
            claim5(fig4, judge), claim6(sweep_or_none(out, "walls"), judge)]
