"""The reproduction report: run the paper's experiments, draw the figures, judge the claims.

:func:`reproduce` runs the five experiments of :mod:`vibrobed.study.experiments` (fig1, fig2,
fig3, fig4, walls) into ``out/<name>/``, all sharing one runs directory ``out/runs``
(identical configs run once), draws every figure (:mod:`vibrobed.viz.figures`) and writes
``out/REPORT.md`` and ``out/REPORT.html`` (figures inline). :func:`write_report`
rebuilds the report from the sweeps already in ``out``.

Each claim of SPEC §9 gets a verdict — reproduced / not reproduced / ambiguous —
from a rule implemented here (``claim1`` … ``claim6``) and stated in the report; the
functions take small xarray datasets, so each rule is testable on synthetic data.

The statistics (SPEC §10, :mod:`vibrobed.analysis.stats`, from :mod:`scipy.stats`): every number is
a mean over seeds ± its standard error (sample standard deviation / sqrt(n)). "a > b" is established when
a − b > k·sqrt(se_a² + se_b²) (k = 2, or 3 where one side was picked as the maximum or
first crossing of a scan); right sign but below that → ambiguous; wrong sign → not
reproduced. A claim with several parts is reproduced when every part is, not reproduced
when any part is, ambiguous otherwise.
"""

from __future__ import annotations

import base64
import json
import math
import os
import platform
import sys
import time
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from vibrobed.analysis.stats import Stat, spearman, stat_of
from vibrobed.viz.figures import MOVE_THRESHOLD_D0, log_crossing

REPRODUCED = "reproduced"
NOT_REPRODUCED = "not reproduced"
AMBIGUOUS = "ambiguous"
VERDICTS = (REPRODUCED, NOT_REPRODUCED, AMBIGUOUS)

K = 2.0  # significance of a pre-specified comparison, in combined standard errors
K_SCAN = 3.0  # the same where one side is the maximum or first crossing of a scan (look-elsewhere)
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


# -- statistics and verdict algebra ----------------------------------------------------------
@dataclass(frozen=True)
class Comparison:
    """Outcome of "a > b": the difference, its combined standard error, and the verdict."""

    diff: float
    se: float
    k: float
    verdict: str
    note: str = ""

    @property
    def z(self) -> float:
        """The difference in combined standard errors (±inf when the error is zero)."""
        return self.diff / self.se if self.se > 0 else (math.inf if self.diff > 0 else -math.inf if self.diff < 0 else 0.0)

    def text(self) -> str:
        """The comparison as printed in the report: Δ ± se, its z and the margin it needed."""
        if not math.isfinite(self.diff):
            return f"no data ({self.note})" if self.note else "no data"
        z = self.z
        ztxt = f"{z:.1f}" if math.isfinite(z) else ("∞" if z > 0 else "−∞")
        return f"Δ = {self.diff:.3g} ± {self.se:.2g} ({ztxt} s.e.; needs > {self.k:.3g})"


_MARGINS: dict = {}  # nominal k (and (k, "threshold")) → the margin in force (the settled reproduction widens them)
_SYMMETRIC = [False]  # True: "not reproduced" also needs the margin (a − b < −k·se), not just the wrong sign


@contextmanager
def margins(mapping: dict[float, float], symmetric: bool = True):
    """Judge with other margins: each nominal k of the rules (K, K_SCAN) → the margin to use
    (:mod:`vibrobed.analysis.sequential` gives them per look; a key (k, "threshold") gives the margin of a
    comparison with an exact threshold, a one-sample test), and with ``symmetric`` a comparison whose
    sign is wrong is "not reproduced" only beyond the margin (else ambiguous). The fixed rule
    calls any wrong sign "not reproduced"; in a sequential design that would end a claim on a
    fluctuation of 3 seeds, so the settled reproduction judges both directions alike."""
    old, old_sym = dict(_MARGINS), _SYMMETRIC[0]
    _MARGINS.clear()
    _MARGINS.update(mapping)
    _SYMMETRIC[0] = symmetric
    try:
        yield
    finally:
        _MARGINS.clear()
        _MARGINS.update(old)
        _SYMMETRIC[0] = old_sym


def greater(a: Stat, b: Stat, k: float = K) -> Comparison:
    """Is ``a`` > ``b``? Reproduced if a − b > k·sqrt(se_a² + se_b²); ambiguous if only the sign is right.
    ``k`` is the rule's nominal margin; inside :func:`margins` the margin mapped to it is used."""
    k = _MARGINS.get((k, "threshold"), _MARGINS.get(k, k)) if -1 in (a.n, b.n) else _MARGINS.get(k, k)
    if not (math.isfinite(a.mean) and math.isfinite(b.mean)):
        return Comparison(math.nan, math.nan, k, AMBIGUOUS, "a value is missing")
    diff = a.mean - b.mean
    se_a = a.se if math.isfinite(a.se) else (0.0 if a.n == -1 else math.nan)
    se_b = b.se if math.isfinite(b.se) else (0.0 if b.n == -1 else math.nan)
    se = math.sqrt(se_a**2 + se_b**2)
    if not math.isfinite(se):
        return Comparison(diff, se, k, AMBIGUOUS if diff > 0 else NOT_REPRODUCED, "fewer than 2 seeds: no error bar")
    if diff > k * se:
        return Comparison(diff, se, k, REPRODUCED)
    if _SYMMETRIC[0]:
        return Comparison(diff, se, k, NOT_REPRODUCED if diff < -k * se else AMBIGUOUS)
    return Comparison(diff, se, k, AMBIGUOUS if diff > 0 else NOT_REPRODUCED)


def constant(value: float) -> Stat:
    """A threshold as a Stat without error (n = −1 marks an exact number)."""
    return Stat(float(value), 0.0, -1)


def combine(verdicts) -> str:
    """All parts reproduced → reproduced; any part not reproduced → not reproduced; else ambiguous."""
    v = list(verdicts)
    if v and all(x == REPRODUCED for x in v):
        return REPRODUCED
    if any(x == NOT_REPRODUCED for x in v):
        return NOT_REPRODUCED
    return AMBIGUOUS


def stats_along(da, dim: str) -> tuple[list[float], list[Stat]]:
    """(coordinate values ascending, Stat over seeds at each) of a DataArray with dims (dim, seed)."""
    xs = sorted(float(v) for v in da[dim].values)
    return xs, [stat_of(da.sel({dim: x}).values) for x in xs]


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
        """The claim as stated in SPEC §9."""
        return CLAIMS[self.claim]


def _no_data(claim: int, rule: str, what: str) -> Verdict:
    return Verdict(claim, AMBIGUOUS, rule, notes=[f"no data: {what}"], parts={"data": AMBIGUOUS})


def _fmt(x: float, spec: str = ".3g") -> str:
    return "—" if x is None or not math.isfinite(x) else format(x, spec)


# -- claim 1 ---------------------------------------------------------------------------
RULE1 = (f"For each t_c of Fig. 1: (a) rise — J at the α of the largest mean J exceeds J at the smallest α by "
         f"> {K_SCAN:g} combined s.e. ({K_SCAN:g}, not {K:g}, because the maximum is picked from the scan); (b) fall — "
         f"J at the largest α lies below that maximum by > {K_SCAN:g} s.e. Part (a) must hold for every t_c; part (b) "
         f"for at least one t_c. If no t_c falls significantly, (b) is ambiguous (the grid may not reach dilution), "
         f"never 'not reproduced'.")


def claim1(ds) -> Verdict:
    """J rises from the smallest α to its maximum for every t_c, and falls at the largest α for at least one."""
    if ds is None or "alpha" not in ds.dims or "contact_time" not in ds.dims:
        return _no_data(1, RULE1, "the fig1 sweep (dims contact_time × alpha) is missing")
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
            rise = greater(st[i], st[0], K_SCAN)
        rises.append(rise.verdict)
        if i == len(st) - 1:
            fall_v, fall_txt = AMBIGUOUS, "maximum at the largest α (no dilution within the grid)"
        else:
            fall = greater(st[i], st[-1], K_SCAN)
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


def onset(alphas: list[float], stats: list[Stat], min_rise: float = 0.0, k: float = K_SCAN) -> int | None:
    """Index of the first α whose J exceeds the baseline (index 0) by k s.e. and by ``min_rise``; None if none."""
    base = stats[0]
    for i in range(1, len(stats)):
        c = greater(stats[i], base, k)
        if c.verdict == REPRODUCED and c.diff > min_rise:
            return i
    return None


def onset_min_rise(ds) -> tuple[float, float]:
    """(the largest seed-mean J of ``ds``, claim 2's minimum rise for an onset: ONSET_MIN_RISE × it; 0 without data)."""
    mean_all = ds["J"].mean("seed", skipna=True).values
    jmax = float(np.nanmax(mean_all)) if np.isfinite(mean_all).any() else math.nan
    return jmax, ONSET_MIN_RISE * jmax if math.isfinite(jmax) else 0.0


def claim2(ds) -> Verdict:
    """Onset near α ≈ 1 for large t_c, above α = 2 for the smallest t_c."""
    if ds is None or "alpha" not in ds.dims or "contact_time" not in ds.dims:
        return _no_data(2, RULE2, "the fig1 sweep (dims contact_time × alpha) is missing")
    tcs = sorted(ds["contact_time"].values.tolist(), reverse=True)
    jmax, min_rise = onset_min_rise(ds)
    large = [t for t in tcs if t >= LARGE_TC] or tcs[:1]
    small = tcs[-1] if len(tcs) > 1 and tcs[-1] not in large else None
    rows, parts, onsets = [], {}, {}
    for tc in tcs:
        alphas, st = stats_along(ds["J"].sel(contact_time=tc), "alpha")
        i = onset(alphas, st, min_rise)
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
    notes = [f"minimum rise for an onset: {ONSET_MIN_RISE:g} × {_fmt(jmax)} = {_fmt(min_rise)} cells/sample"]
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


def claim3(ds) -> Verdict:
    """At fixed α, J decreases as t_c decreases."""
    if ds is None or "contact_time" not in ds.dims or ds.sizes["contact_time"] < 2:
        return _no_data(3, RULE3, "the fig4 sweep (dim contact_time, ≥ 2 values) is missing")
    tcs, st = stats_along(ds["J"], "contact_time")
    rho = spearman(tcs, [s.mean for s in st])
    end = greater(st[-1], st[0], K)
    if (math.isfinite(rho) and rho <= 0) or end.verdict == NOT_REPRODUCED:
        v = NOT_REPRODUCED
    elif math.isfinite(rho) and rho > 0 and end.verdict == REPRODUCED:
        v = REPRODUCED
    else:
        v = AMBIGUOUS
    rows = [[f"{t:g}", s.text(), str(s.n)] for t, s in zip(tcs, st)]
    notes = [f"Spearman ρ(t_c, J) = {_fmt(rho, '.2f')} over {len(tcs)} t_c",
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


def fractions_dataset(source):
    """Per-run mobile fractions of a fig2 sweep: Dataset (grid dims..., seed) with lower, upper, top, below_top, all."""
    import xarray as xr

    from vibrobed.viz.figures import load, run_mobile_fractions

    data = load(source)
    J = data.ds["J"]
    keys = ("all", "lower", "upper", "top", "below_top")
    arrays = {k: np.full(J.shape, np.nan) for k in keys}
    for idx in np.ndindex(J.shape):
        one = data.ds.isel(dict(zip(J.dims, idx)))
        if str(one["status"].values) != "ok":
            continue
        f = run_mobile_fractions(data.runs / str(one["run_key"].values))
        if f is not None:
            for k in keys:
                arrays[k][idx] = f[k]
    ds = xr.Dataset({k: (J.dims, v) for k, v in arrays.items()}, coords={d: J[d].values for d in J.dims})
    ds.attrs["displacement_periods"] = data.base.get("displacement_periods", 10)
    return ds


def claim4(fr) -> Verdict:
    """Whole volume (largest t_c), upper half (middle), top layer only (smallest)."""
    if fr is None or "contact_time" not in fr.dims:
        return _no_data(4, RULE4, "the fig2 sweep (dim contact_time) or its displacement maps are missing")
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
        checks += [(f"t_c = {a:g}: lower half convects", greater(st[a]["lower"], moving)),
                   (f"t_c = {a:g}: upper half convects", greater(st[a]["upper"], moving))]
    if len(tcs) >= 3:
        b = tcs[1]
        checks += [(f"t_c = {b:g}: upper half convects", greater(st[b]["upper"], moving)),
                   (f"t_c = {b:g}: lower half still", greater(still, st[b]["lower"]))]
    if len(tcs) >= 2:
        c = tcs[-1]
        checks.append((f"t_c = {c:g}: still below the top layer", greater(still, st[c]["below_top"])))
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


def claim5(ds) -> Verdict:
    """σ crossing 1 coincides with the sharpest rise of J in t_c; σ ≫ 1 at the smallest t_c."""
    if ds is None or "contact_time" not in ds.dims or ds.sizes["contact_time"] < 3:
        return _no_data(5, RULE5, "the fig4 sweep (dim contact_time, ≥ 3 values) is missing")
    tcs, sj = stats_along(ds["J"], "contact_time")
    _, ss = stats_along(ds["sigma"], "contact_time")
    lt = np.log10(tcs)
    mj = np.array([s.mean for s in sj])
    slopes = np.diff(mj) / np.diff(lt)
    parts, notes = {}, []
    if np.isfinite(slopes).any():
        i = int(np.nanargmax(slopes))
        rise = greater(sj[i + 1], sj[i], K)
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
        rng = f" (mean ± s.e. cross at {_fmt(lo[0] if lo else math.nan)} … {_fmt(hi[0] if hi else math.nan)})"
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
    big = greater(ss[0], constant(SIGMA_BIG), K)
    parts[f"σ(t_c = {tcs[0]:g}) > {SIGMA_BIG:g}"] = big.verdict
    notes.append(f"σ(t_c = {tcs[0]:g}) − {SIGMA_BIG:g}: {big.text()} → {big.verdict}")
    rows = [[f"{t:g}", a.text(), b.text(), str(a.n)] for t, a, b in zip(tcs, sj, ss)]
    return Verdict(5, combine(parts.values()), RULE5, ["t_c [cs]", "J [cells/sample]", "σ", "seeds"], rows, notes, parts,
                   data={"t_sigma": t_s, "t_J": t_j})


# -- claim 6 ---------------------------------------------------------------------------
RULE6 = (f"For each t_c of the walls sweep (0.222 and 0.1 cs, α = 2): J with the paper's lateral-wall factor (20) "
         f"must exceed J with factor 1 by > {K:g} combined s.e. Every t_c → reproduced; J(1) ≥ J(20) at any t_c → not "
         f"reproduced; otherwise ambiguous.")


def claim6(ds) -> Verdict:
    """J(wall factor 1) < J(wall factor 20) at each t_c."""
    if ds is None or "wall_factor" not in ds.dims or ds.sizes["wall_factor"] < 2:
        return _no_data(6, RULE6, "the walls sweep (dims wall_factor × contact_time) is missing")
    wfs = sorted(ds["wall_factor"].values.tolist())
    lo, hi = wfs[0], wfs[-1]
    tcs = sorted(ds["contact_time"].values.tolist(), reverse=True) if "contact_time" in ds.dims else [None]
    rows, parts = [], {}
    for tc in tcs:
        sel = ds["J"] if tc is None else ds["J"].sel(contact_time=tc)
        a, b = stat_of(sel.sel(wall_factor=hi).values), stat_of(sel.sel(wall_factor=lo).values)
        c = greater(a, b, K)
        name = "all" if tc is None else f"t_c = {tc:g}"
        parts[name] = c.verdict
        rows.append([name, a.text(), b.text(), c.text(), c.verdict])
    return Verdict(6, combine(parts.values()), RULE6,
                   ["", f"J, wall factor {hi:g}", f"J, wall factor {lo:g}", "J(20) − J(1)", "verdict"], rows, parts=parts)


# -- the report ------------------------------------------------------------------------
def _sweep(out: Path, name: str):
    from vibrobed.study.sweep import load_sweep

    p = out / name / "sweep.nc"
    return load_sweep(out / name) if p.exists() else None


def paper_grid(ds):
    """``ds`` without the realistic t_c (0.001 cs) that the full Fig. 1 and Fig. 4 sweeps add to the paper's
    grid: the claims' rules were written for the paper's t_c (claim 2's smallest t_c is the paper's 0.00316 cs),
    so they are judged on those alone; :func:`realistic_blocks` reports the added point."""
    from vibrobed.study.experiments import REALISTIC_TC

    if ds is None or "contact_time" not in ds.dims:
        return ds
    keep = [t for t in ds["contact_time"].values.tolist() if not math.isclose(t, REALISTIC_TC)]
    return ds.sel(contact_time=keep) if 0 < len(keep) < ds.sizes["contact_time"] else ds


def evaluate(out: str | Path) -> list[Verdict]:
    """The verdicts of claims 1–6 from the sweeps in ``out`` (``out/fig1`` … ``out/walls``), on the paper's t_c."""
    out = Path(out)
    fig1 = paper_grid(_sweep(out, "fig1"))
    fig4 = paper_grid(_sweep(out, "fig4"))
    fr = fractions_dataset(out / "fig2") if (out / "fig2" / "sweep.nc").exists() else None
    return [claim1(fig1), claim2(fig1), claim3(fig4), claim4(fr), claim5(fig4), claim6(_sweep(out, "walls"))]


def machine_info() -> dict[str, Any]:
    """Versions (vibrobed, Python, numpy, numba), platform, CPU count and git commit, for the report."""
    import numba

    from vibrobed._version import __version__

    return {
        "vibrobed": __version__, "python": sys.version.split()[0], "numpy": np.__version__, "numba": numba.__version__,
        "platform": platform.platform(), "processor": platform.processor() or platform.machine(),
        "cpu_count": os.cpu_count(), "git_commit": _git_commit(),
    }


def _git_commit() -> str | None:
    import subprocess

    try:
        r = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, timeout=5,
                           cwd=Path(__file__).parent)
    except (OSError, subprocess.SubprocessError):
        return None
    return (r.stdout.strip() or None) if r.returncode == 0 else None


FIGURE_CAPTIONS = {
    "fig1": "Fig. 1 — convection strength J versus α for each t_c (mean ± s.e. over seeds; faint: single seeds).",
    "fig2": "Fig. 2 — the bed at phase 0 and each grain's displacement over the map window, α = 2, one run per t_c "
            "(fractions over all seeds in the panel titles).",
    "fig3": "Fig. 3 — the flux field J̃(r) at α = 2, averaged over seeds, arrows ×4.",
    "fig4": "Fig. 4 — (a) J and (b) σ versus t_c at α = 2; dotted: where mean σ crosses 1.",
    "walls": "Lateral-wall dissipation factor 20 (paper) versus 1: J and σ at α = 2.",
}
FIGURE_CLAIMS = {"fig1": (1, 2), "fig2": (4,), "fig3": (4,), "fig4": (3, 5), "walls": (6,)}


def _seed_range(seeds) -> str:
    s = sorted(seeds)
    return "—" if not s else f"{s[0]}–{s[-1]}" if s == list(range(s[0], s[-1] + 1)) and len(s) > 2 else ", ".join(map(str, s))


def _spec_rows(out: Path, names) -> list[list[str]]:
    from vibrobed.study.sweep import load_spec

    rows = []
    for name in names:
        d = out / name
        if not (d / "sweep.json").exists():
            continue
        spec = load_spec(d)
        ds = _sweep(out, name)
        st = [x for x in ds["status"].values.ravel().tolist() if x != "not asked"] if ds is not None else []
        grid = "; ".join(f"{k} = {', '.join(f'{v:g}' for v in vals)}" for k, vals in spec.grid.items())
        base = spec.base
        fixed = ", ".join(f"{k} = {v:g}" if isinstance(v, int | float) else f"{k} = {v}" for k, v in base.items())
        seeds = _seed_range(spec.seeds)
        if spec.extra_seeds:
            most = max(len(set(spec.seeds) | set(v)) for v in spec.extra_seeds.values())
            seeds = (f"{seeds}; up to {most} at {len(spec.extra_seeds)} points" if spec.seeds else
                     f"per point, up to {most} (at {len(spec.extra_seeds)} points)")
        cost = (f"{ds.attrs.get('core_hours', math.nan):.2f} ({100 * ds.attrs.get('preparation_share', math.nan):.0f} %)"
                if ds is not None else "—")
        rows.append([name, grid, fixed, seeds, str(len(st)), str(st.count("ok")),
                     str(st.count("failed")), str(st.count("missing")), cost])
    return rows


def _wall_text(seconds: float | None) -> str:
    if seconds is None or not math.isfinite(seconds):
        return "unknown"
    h, rem = divmod(int(round(seconds)), 3600)
    m, s = divmod(rem, 60)
    return f"{seconds:.0f} s ({h} h {m:02d} min {s:02d} s)"


def build_blocks(out: Path, verdicts: list[Verdict], meta: dict[str, Any]) -> list[tuple]:
    """The report as a list of blocks (heading, paragraph, table, list, image), rendered to Markdown."""
    names = [n for n in ("fig1", "fig1-refine", "fig2", "fig3", "fig4", "walls", "preparation", "preparation-onsets",
                         "models") if (out / n).exists()]
    mode = meta.get("mode", "unknown")
    b: list[tuple] = [("h1", "Reproduction of Luding et al., Phys. Rev. E 50, R1762 (1994)")]
    b.append(("p", "S. Luding, E. Clément, A. Blumen, J. Rajchenbach, J. Duran, \"Onset of convection in molecular "
                   "dynamics simulations of grains\". This report is generated by `vibrobed reproduce`: every number "
                   "and verdict below comes from the sweeps in this directory, by the rules stated with each claim."))
    if mode != "full":
        b.append(("p", f"**Parameters: {mode}.** These are not the paper's full runs (fewer points, periods or grains); "
                       "the verdicts below are smoke tests of the pipeline, not a reproduction."))
    settled = meta.get("settle")
    b.append(("h2", "Verdicts"))
    if settled:
        b += settled_blocks(settled, verdicts, out)
    else:
        b.append(("table", ["claim (SPEC §9)", "verdict", "parts"],
                  [[f"{v.claim}. {v.text}", f"**{v.verdict}**", "; ".join(f"{k}: {p}" for k, p in v.parts.items())]
                   for v in verdicts]))
    b.append(("h2", "Run"))
    info = meta.get("machine", {})
    b.append(("ul", [
        f"parameters: **{mode}** (`{meta.get('command', 'vibrobed reproduce')}`)",
        f"wall time of the whole reproduction: {_wall_text(meta.get('wall_time_s'))}; runs computed now: "
        f"{meta.get('computed', '?')}, reused from earlier: {meta.get('reused', '?')}; summed run wall time "
        f"{_fmt(meta.get('run_seconds', math.nan), '.0f')} s",
        *[f"the runs behind {what} ({st['runs']} runs): computed between {st['first_start']} and {st['last_end']}, "
          f"{_wall_text(st['wall_s'])} of wall time over however many invocations built this directory, "
          f"{st['core_hours']:.2f} core-hours" for what, st in
          (("everything but the experiment `models`", (meta.get("study") or {}).get("without models", {})),
           ("the whole directory", (meta.get("study") or {}).get("all", {}))) if st.get("runs")],
        f"vibrobed {info.get('vibrobed', '?')} (git {info.get('git_commit') or 'unknown'}), Python {info.get('python', '?')}, "
        f"numpy {info.get('numpy', '?')}, numba {info.get('numba', '?')}",
        f"machine: {info.get('platform', '?')}, {info.get('processor', '?')}, {info.get('cpu_count', '?')} CPUs",
        f"started {meta.get('started', '?')}; executor: {meta.get('scheduler') or 'local process pool'}, "
        f"workers {meta.get('workers') or 'all CPUs'}",
    ]))
    b.append(("table", ["sweep", "grid", "fixed settings", "seeds", "runs", "ok", "failed", "missing",
                        "core-hours (preparing beds)"], _spec_rows(out, names)))
    b.append(("p", "Core-hours: the finished runs' wall times, one core each, each run once within a sweep (sweeps share "
                   "runs, so the column does not add up to the study's total); in brackets the share spent settling "
                   "and tapping beds (a settled bed is shared by all runs of its preparation, e.g. every α of Fig. 1 "
                   "at one t_c and seed)."))
    failed = meta.get("failed") or []
    if failed:
        b.append(("p", f"**{len(failed)} failed point(s)** (left out of every mean):"))
        b.append(("ul", failed[:50]))
    b.append(("h2", "Statistics"))
    b.append(("p", f"Each value is the mean over seeds ± its standard error (sample s.d. / sqrt(n), n = number of "
                   f"finished seeds; SPEC §10). A comparison \"a > b\" is **established** when a − b > k·sqrt(se_a² + "
                   f"se_b²), with k = {K:g} for a pre-specified pair and k = {K_SCAN:g} where one side was picked from a "
                   f"scan (a maximum or a first crossing). The right sign below that margin is **ambiguous**; the wrong "
                   f"sign is **not reproduced**. A claim with several parts is reproduced when all parts are, not "
                   f"reproduced when any is, ambiguous otherwise. With 3 seeds the standard error is itself uncertain "
                   f"(by about ±50 %), so a 2-s.e. margin is a modest test; read the ambiguous verdicts as 'more seeds "
                   f"needed'. J is in cells per sample (by default one sample per period, at phase 0, in cells that move "
                   f"with the box); it is the norm of a noisy mean field, so it has a positive noise floor, which is why "
                   f"onsets are measured against the small-α baseline. The paper's absolute values are not recoverable, "
                   f"so every rule is about trends and thresholds."))
    for v in verdicts:
        final = settled["claims"][str(v.claim)] if settled else None
        b.append(("h2", f"Claim {v.claim}: {final['verdict'] if final else v.verdict}"))
        b.append(("p", f"**Claim.** {v.text}"))
        b.append(("p", f"**Rule.** {v.rule}"))
        if v.rows:
            b.append(("table", v.header, v.rows))
        if v.notes:
            b.append(("ul", v.notes))
        if final:
            b.append(("p", f"**Settled verdict: {final['verdict']}** ({final['note']}; "
                           + "; ".join(f"{k}: {p}" for k, p in final["parts"].items()) + "). The table and notes above "
                           f"use the fixed margins on all seeds, which give: {v.verdict}."))
        else:
            b.append(("p", "**Verdict: " + v.verdict + "**" + (" (" + "; ".join(f"{k}: {p}" for k, p in v.parts.items())
                                                               + ")" if v.parts else "")))
        for name, claims in FIGURE_CLAIMS.items():
            if v.claim == claims[0] and (out / name / f"{name}.png").exists():
                b.append(("img", f"{name}/{name}.png", FIGURE_CAPTIONS[name]))
        if v.claim == 2 and "min_rise" in v.data:
            b += _onset_blocks(out, v.data["min_rise"])
    b += realistic_blocks(out)
    b += preparation_blocks(out)
    b += beyond_blocks(out)
    return b


def _onset_blocks(out: Path, min_rise: float) -> list[tuple]:
    """Onsets with bootstrap intervals (:mod:`vibrobed.analysis.onsets`); beside claim 2's verdict, which they do not change."""
    from vibrobed.analysis.onsets import LEVEL, N_BOOT, bisection_alpha, grid_bracket, onset_table, plot_onsets
    from vibrobed.reproduction.adaptive import merged_fig1

    ds = _sweep(out, "fig1")
    if ds is None or "alpha" not in ds.dims or "contact_time" not in ds.dims:
        return []
    ds = merged_fig1(out)  # with the bisection points near the onsets, where they were run
    table = onset_table(ds, min_rise)
    rows, grids = [], {}
    for tc, o in table.items():
        alphas = grids[tc] = sorted(ds["J"].sel(contact_time=tc).dropna("alpha", how="all")["alpha"].values.tolist())
        nxt, br = bisection_alpha(alphas, o), grid_bracket(alphas, o)
        rows.append([f"{tc:g}", "none in the grid" if o.value is None else f"{o.value:.3g}", o._interval(),
                     "—" if br is None else f"({br[0]:g}, {br[1]:g}]", str(o.n_seeds),
                     f"{100 * o.no_onset_fraction:.0f} %", "—" if nxt is None else f"{nxt:.3g}"])
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.6, 4.0))
    plot_onsets(table, ax=ax, alphas=grids)
    fig.tight_layout()
    fig.savefig(out / "fig1" / "onsets.png", dpi=120)
    plt.close(fig)
    return [
        ("h2", "Onsets with uncertainty"),
        ("p", f"α_c is where the seed-mean J(α) first rises through the baseline (smallest α) + {_fmt(min_rise)} "
              f"cells/sample (claim 2's minimum rise), interpolated linearly between grid points; its "
              f"{100 * LEVEL:.0f} % interval is the percentile interval of {N_BOOT} bootstrap resamples of the seeds "
              f"(the same seeds at every α). Rule fixed in `vibrobed.analysis.onsets`; it informs, and does not change, claim "
              f"2's verdict. With 3 seeds a percentile interval is too narrow: on synthetic beds it covered the true "
              f"crossing in about 60 % of studies (86 % with 8 seeds), so read these intervals as lower bounds on the "
              f"uncertainty. Where J jumps between two grid points the seeds agree on the crossing and the interval is "
              f"narrow, but the interpolation across the grid interval is then the larger uncertainty: the grid "
              f"interval column (grey bars in the figure) bounds it; the settled reproduction narrows it by bisection "
              f"(the sweep `fig1-refine`: the midpoint of that interval, run with the row's seeds, twice). The last "
              f"column is the α a further bisection would run."),
        ("table", ["t_c [cs]", "α_c", f"{100 * LEVEL:.0f} % interval", "grid interval", "seeds", "resamples without onset",
                   "next α (bisection)"], rows),
        ("img", "fig1/onsets.png", "The onset curve α_c(t_c), with the bootstrap intervals of the table."),
    ]


REALISTIC_RULE = (f"The paper calls t_c ≈ 0.001 cs realistic (steel) and stops at 0.00316 cs; the full Fig. 1 and Fig. 4 "
                  f"sweeps add 0.001 cs, which the claims above leave out (their rules name the paper's grid). Three "
                  f"extrapolations of the paper's conclusions, stated before the runs: (i) J(α = 2) at 0.001 cs lies "
                  f"below J at 0.00316 cs, by the {K:g}-s.e. rule (claim 3 goes on); (ii) σ at 0.001 cs exceeds "
                  f"{SIGMA_BIG:g}, by the {K:g}-s.e. rule (claim 5's σ ≫ 1 at the realistic t_c); (iii) the onset "
                  f"at 0.001 cs is no earlier than at 0.00316 cs: reproduced when the 90 % interval of α_c(0.001) "
                  f"lies wholly at or above that of α_c(0.00316), not reproduced when wholly below, ambiguous when "
                  f"they overlap or neither t_c has an onset in the grid (an onset beyond the grid is an interval "
                  f"open to +∞). The realistic point keeps its first round's 3 seeds (it feeds no claim, so the "
                  f"settle rounds give it none); the 0.00316 cs side has the seeds its claims settled with. Fixed "
                  f"margins, not settled: read these as the first look.")


def onset_not_earlier(later, earlier) -> str:
    """Rule (iii): is the onset ``later`` no earlier than ``earlier``? By their 90 % intervals (an onset
    beyond the grid: open to +∞): wholly at or above → reproduced, wholly below → not reproduced,
    overlapping, or neither with an onset in the grid → ambiguous."""
    if math.isinf(later.lo) and math.isinf(earlier.lo):
        return AMBIGUOUS
    if later.lo >= earlier.hi:
        return REPRODUCED
    if later.hi < earlier.lo:
        return NOT_REPRODUCED
    return AMBIGUOUS


def _at(ds, tc: float):
    """``ds`` at the contact time that matches ``tc`` (None if none does)."""
    hit = [t for t in ds["contact_time"].values.tolist() if math.isclose(t, tc)]
    return ds.sel(contact_time=hit[0]) if hit else None


def realistic_blocks(out: Path) -> list[tuple]:
    """The realistic contact time t_c = 0.001 cs against the paper's smallest, or "not yet run"."""
    from vibrobed.analysis.onsets import onset_table
    from vibrobed.reproduction.adaptive import merged_fig1
    from vibrobed.study.experiments import REALISTIC_TC

    b: list[tuple] = [("h2", f"The realistic contact time, t_c = {REALISTIC_TC:g} cs"), ("p", "**Rule.** " + REALISTIC_RULE)]
    fig4, fig1 = _sweep(out, "fig4"), _sweep(out, "fig1")
    rows = []

    def ready(ds):
        if ds is None or "contact_time" not in ds.dims or ds.sizes["contact_time"] < 2:
            return None
        one = _at(ds, REALISTIC_TC)
        return None if one is None or _unfinished(one) or not (one["status"] == "ok").any() else one

    real4 = ready(fig4)
    if real4 is not None:
        small = min(t for t in fig4["contact_time"].values.tolist() if not math.isclose(t, REALISTIC_TC))
        ref4 = fig4.sel(contact_time=small)
        jr, js = stat_of(real4["J"].values), stat_of(ref4["J"].values)
        sr = stat_of(real4["sigma"].values)
        c1, c2 = greater(js, jr, K), greater(sr, constant(SIGMA_BIG), K)
        rows.append([f"(i) J(α = 2): {REALISTIC_TC:g} below {small:g} cs", f"{jr.text()} vs {js.text()}", c1.text(),
                     f"**{c1.verdict}**"])
        rows.append([f"(ii) σ({REALISTIC_TC:g} cs) > {SIGMA_BIG:g}",
                     f"σ = {sr.text()} (at {small:g} cs: {stat_of(ref4['sigma'].values).text()})", c2.text(),
                     f"**{c2.verdict}**"])
    else:
        rows += [["(i) J(α = 2)", "not yet run", "—", "—"], [f"(ii) σ > {SIGMA_BIG:g}", "not yet run", "—", "—"]]
    if ready(fig1) is not None and "alpha" in fig1.dims:
        merged = merged_fig1(out)
        table = onset_table(merged, onset_min_rise(paper_grid(fig1))[1])
        real = next((o for t, o in table.items() if math.isclose(t, REALISTIC_TC)), None)
        others = [t for t in table if not math.isclose(t, REALISTIC_TC)]
        ref_tc = min(others) if others else None
        ref = table[ref_tc] if ref_tc is not None else None
        if real is None or ref is None or real.n_seeds == 0 or ref.n_seeds == 0:
            rows.append(["(iii) onset α_c", "not yet run", "—", "—"])
        else:
            v = onset_not_earlier(real, ref)
            rows.append([f"(iii) onset α_c: {REALISTIC_TC:g} no earlier than {ref_tc:g} cs",
                         f"{real.text()} vs {ref.text()}", "90 % intervals", f"**{v}**"])
    else:
        rows.append(["(iii) onset α_c", "not yet run", "—", "—"])
    b.append(("table", ["extrapolation", "values (mean ± s.e.; α_c [90 % interval])", "margin", "verdict"], rows))
    b.append(("p", "Fig. 1 and Fig. 4 above show the point (the leftmost t_c of Fig. 4; its own curve in Fig. 1)."))
    return b


BEYOND_RULE = ("Each contact model of the experiment `models` (α = 2, the t_c of Fig. 4 and the realistic 0.001 cs) is "
               "judged by the rules of claims 3 and 5 exactly as stated above for the paper's model, fixed before its "
               "data: does J still fall with t_c, and does its rise still coincide with σ dropping below about 1?")


def _unfinished(ds) -> str:
    """'' when every run of ``ds`` that was asked for has finished (ok or failed), else 'k of n runs finished'."""
    st = ds["status"].values.ravel().tolist()
    asked = [x for x in st if x != "not asked"]
    done = sum(x in ("ok", "failed") for x in asked)
    return "" if done == len(asked) else f"{done} of {len(asked)} runs finished"


def beyond_blocks(out: Path) -> list[tuple]:
    """"Beyond the paper": the verdicts of claims 3 and 5 per contact model (SPEC §11), or "not yet run"."""
    from vibrobed.study.experiments import MODELS

    b: list[tuple] = [("h2", "Beyond the paper: other contact laws"), ("p", "**Rule.** " + BEYOND_RULE)]
    ds = _sweep(out, "models")
    rows = []
    for label in MODELS:
        if ds is None or "variant" not in ds.dims or label not in ds["variant"].values.tolist():
            rows.append([label, "not yet run", "not yet run", "—"])
            continue
        sub = ds.sel(variant=label)
        unfinished = _unfinished(sub)
        if unfinished:
            rows.append([label, f"not yet run ({unfinished})", f"not yet run ({unfinished})", "—"])
            continue
        v3, v5 = claim3(sub), claim5(sub)
        n = int((sub["status"] == "ok").sum("seed").min())
        rows.append([label, f"**{v3.verdict}**", f"**{v5.verdict}**", str(n)])
    b.append(("table", ["contact model", "claim 3: J falls with t_c", "claim 5: rise where σ ≈ 1, σ ≫ 1 at small t_c",
                        "seeds per point (least)"], rows))
    b.append(("p", "The hard-disk limit t_c → 0 (the event-driven engine): not yet run. The engine runs "
                   "(`--engine event`) and agrees with the soft engine on J at four of six points with t_c ≤ 0.01 cs, "
                   "but not on h_cm, v0 and σ: the paper's side walls hold the soft bed as it rises (their viscous "
                   "tangential force grows as 1/t_c in a lasting contact, which hard disks do not have). Without the "
                   "walls' tangential dashpot h_cm, v0 and σ close in as t_c falls and agree at t_c = 0.001 cs, "
                   "except v0 at α = 2 (4 % high) (docs/event-engine.md). With the paper's walls the event engine "
                   "is not the soft model's limit, so it is not a point of this study."))
    if ds is not None and (out / "models" / "models.png").exists():
        b.append(("img", "models/models.png", "J and σ versus t_c at α = 2 for the five contact models "
                                              "(mean ± s.e. over seeds; single seeds faint)."))
    return b


PREPARATION_RULE = ("The rest state is a choice (SPEC §6, §13). The experiments `preparation` (α = 2, the t_c of Fig. 4) "
                    "and `preparation-onsets` (the grid of Fig. 1) repeat the claims' data for a tapped bed (the "
                    "default), a poured one (no taps) and a slightly polydisperse one (w = 0.05); each is judged by the "
                    "rules of claims 2, 3 and 5 as stated above, and a verdict *changes* when it differs from the "
                    "tapped bed's. Claims 1, 4 and 6 are not covered by these experiments.")


def preparation_blocks(out: Path) -> list[tuple]:
    """Preparation sensitivity: claims 2, 3, 5 and α_c per preparation, or "not yet run"."""
    from vibrobed.analysis.onsets import onset_table
    from vibrobed.study.experiments import PREPARATIONS

    b: list[tuple] = [("h2", "Preparation sensitivity"), ("p", "**Rule.** " + PREPARATION_RULE)]
    at2, grid = _sweep(out, "preparation"), _sweep(out, "preparation-onsets")
    labels = list(PREPARATIONS)

    def sub(ds, label):
        if ds is None or "variant" not in ds.dims or label not in ds["variant"].values.tolist():
            return None
        one = ds.sel(variant=label)
        return None if _unfinished(one) else one

    rows, onset_rows = [], []
    for claim, fn, src in ((2, claim2, grid), (3, claim3, at2), (5, claim5, at2)):
        vs = {lab: (fn(sub(src, lab)).verdict if sub(src, lab) is not None else None) for lab in labels}
        ref = vs[labels[0]]
        cells = [f"**{v}**" if v else "not yet run" for v in vs.values()]
        ran = [v for v in vs.values() if v]
        change = ("not yet run" if ref is None or len(ran) < 2 else
                  "yes" if any(v and v != ref for v in vs.values()) else "no")
        rows.append([str(claim), *cells, change])
    if grid is not None:
        fig1 = paper_grid(_sweep(out, "fig1"))  # claim 2's minimum rise, the same for every preparation
        rise = onset_min_rise(fig1 if fig1 is not None else grid)[1]
        for lab in labels:
            s_ = sub(grid, lab)
            if s_ is None:
                onset_rows.append([lab, "not yet run"])
                continue
            t = onset_table(s_, rise)
            onset_rows.append([lab, "; ".join(f"{tc:g}: {o.text()}" for tc, o in t.items())])
    b.append(("table", ["claim", *labels, "verdict changes?"], rows))
    b.append(("table", ["preparation", "onset α_c [90 % interval] per t_c (cs)"],
              onset_rows or [[lab, "not yet run"] for lab in labels]))
    b.append(("p", "The onsets here use claim 2's minimum rise for every preparation, on Fig. 1's grid without "
                   "bisection and with 3 seeds: compare the preparations with each other. Where J(α) has a kink "
                   "inside a grid interval the interpolated onset is biased low; the bisected onsets above (tapped "
                   "bed) remove that bias."))
    for name, cap in (("preparation", "J and σ versus t_c at α = 2 per preparation."),
                      ("preparation-onsets", "Onsets α_c(t_c) per preparation, with 90 % bootstrap intervals.")):
        fig = out / name / ("models.png" if name == "preparation" else "onsets.png")
        if fig.exists():
            b.append(("img", f"{name}/{fig.name}", cap))
    return b


def why_undecided(out: Path, settled: dict) -> dict[str, list[str]]:
    """For each claim still undecided after the last look, why: per open part, its evidence at the last
    look's margins (claim 2: where its onset lies against the rule's band, on the grid and bisected)."""
    from vibrobed.analysis.onsets import onset_table
    from vibrobed.analysis.sequential import look_margins
    from vibrobed.reproduction.adaptive import merged_fig1

    ls = tuple(settled["looks"])
    with margins(look_margins((K, K_SCAN), ls, len(ls) - 1)):
        vs = {str(v.claim): v for v in evaluate(out)}
    table = None
    reasons: dict[str, list[str]] = {}
    for c, st in settled["claims"].items():
        if st["verdict"] != AMBIGUOUS:
            continue
        lines = []
        for part in [p for p, pv in st["parts"].items() if pv == AMBIGUOUS]:
            v = vs[c]
            if c == "2" and part.startswith("large t_c = "):
                tc = float(part.split("= ")[1])
                grid_a = next((a for t, a in v.data.get("onsets", {}).items() if math.isclose(t, tc)), None)
                if table is None and (out / "fig1" / "sweep.nc").exists():
                    table = onset_table(merged_fig1(out), v.data.get("min_rise", 0.0))
                o = next((o for t, o in (table or {}).items() if math.isclose(t, tc)), None)
                txt = (f"{part}: the grid onset α_c = {'none' if grid_a is None else f'{grid_a:g}'} (at the last "
                       f"look's margins) against the rule's band ({ONSET_LARGE_OK:g}, {ONSET_LARGE_MAX:g}], which it "
                       f"calls ambiguous")
                if o is not None and o.value is not None:
                    from vibrobed.analysis.onsets import grid_bracket

                    row = merged_fig1(out)["J"].sel(contact_time=tc, method="nearest").dropna("alpha", how="all")
                    br = grid_bracket(row["alpha"].values.tolist(), o)
                    txt += f"; on the bisected grid α_c = {o.text()} ({o.n_seeds} seeds)"
                    if br is not None:
                        txt += f", in the grid interval ({br[0]:g}, {br[1]:g}]"
                    if ONSET_LARGE_OK < o.lo and o.hi <= ONSET_LARGE_MAX:
                        txt += (": the onset lies inside that band, between the rule's 'near α ≈ 1' "
                                f"(≤ {ONSET_LARGE_OK:g}) and 'late' (> {ONSET_LARGE_MAX:g}), so more seeds would narrow "
                                "its interval without leaving the band")
                lines.append(txt)
            else:
                note = next((n for n in v.notes if n.startswith(part)), None)
                lines.append(f"{note} (at the last look's margins)" if note else f"{part}: ambiguous at the last look")
        reasons[c] = lines
    return reasons


def settled_blocks(settled: dict, verdicts: list[Verdict], out: Path | None = None) -> list[tuple]:
    """The settled reproduction's verdicts (:mod:`vibrobed.reproduction.adaptive`), with the fixed-margin ones beside."""
    fixed = {str(v.claim): v for v in verdicts}
    rows = []
    for c, st in settled["claims"].items():
        v = fixed[c]
        rows.append([f"{c}. {v.text}", f"**{st['verdict']}**", st["note"], str(st["seeds"]),
                     f"{v.verdict} (3-seed rule on all seeds)"])
    seeds = "; ".join(f"{name}: {lo}–{hi} finished seeds per point" if lo != hi else f"{name}: {lo} per point"
                      for name, (lo, hi) in settled["seeds_per_point"].items())
    return [
        ("p", settled["design"]),
        ("table", ["claim (SPEC §9)", "settled verdict", "decided", "seeds", "fixed-margin rule"], rows),
        ("p", f"Seeds: {seeds}. Every point's count is in `settle.json`. The fixed-margin rule (k = {K:g} or "
              f"{K_SCAN:g} s.e. whatever the number of seeds) is kept beside the settled verdict: applied after "
              f"repeated looks it would overstate the evidence, which is why the settled verdict uses the widened "
              f"margins of the design."),
    ] + _why_blocks(out, settled)


def _why_blocks(out: Path | None, settled: dict) -> list[tuple]:
    if out is None:
        return []
    why = why_undecided(out, settled)
    if not why:
        return []
    items = [f"claim {c}: " + "; ".join(lines) for c, lines in why.items()]
    return [("p", "**Why the undecided claims stay undecided** (their open parts, at the last look):"), ("ul", items)]


def _md_cell(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def render_markdown(blocks: list[tuple]) -> str:
    """The report's blocks as Markdown (CommonMark with tables): the text of ``REPORT.md``."""
    lines: list[str] = []
    for blk in blocks:
        kind = blk[0]
        if kind == "h1":
            lines += [f"# {blk[1]}", ""]
        elif kind == "h2":
            lines += [f"## {blk[1]}", ""]
        elif kind == "p":
            lines += [blk[1], ""]
        elif kind == "ul":
            lines += [f"- {x}" for x in blk[1]] + [""]
        elif kind == "table":
            header, rows = blk[1], blk[2]
            lines.append("| " + " | ".join(_md_cell(h) for h in header) + " |")
            lines.append("|" + "---|" * len(header))
            lines += ["| " + " | ".join(_md_cell(c) for c in r) + " |" for r in rows]
            lines.append("")
        elif kind == "img":
            lines += [f"![{blk[2]}]({blk[1]})", "", f"*{blk[2]}*", ""]
    return "\n".join(lines)


HTML_STYLE = ("body{font-family:sans-serif;max-width:72em;margin:2em auto;padding:0 1em;line-height:1.45}"
              "table{border-collapse:collapse;margin:1em 0;font-size:0.9em}td,th{border:1px solid #bbb;padding:0.3em 0.5em;"
              "vertical-align:top}th{background:#eee}img{max-width:100%}code{background:#f4f4f4}")


def render_html(markdown: str, out: Path) -> str:
    """REPORT.md as one standalone HTML page (markdown-it-py, CommonMark + tables), figures inline as data URIs."""
    from markdown_it import MarkdownIt

    md = MarkdownIt("commonmark", {"html": False}).enable("table")
    tokens = md.parse(markdown)
    for tok in tokens:
        for child in tok.children or ():
            if child.type == "image":
                data = base64.b64encode((out / str(child.attrGet("src"))).read_bytes()).decode("ascii")
                child.attrSet("src", f"data:image/png;base64,{data}")
    body = md.renderer.render(tokens, md.options, {})
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n"
            f"<title>vibrobed reproduction report</title>\n<style>{HTML_STYLE}</style></head><body>\n"
            f"{body}</body></html>\n")


META_FILE = "reproduce.json"


def write_report(out: str | Path, meta: dict[str, Any] | None = None) -> Path:
    """Judge the claims from the sweeps in ``out`` and write ``REPORT.md`` and ``REPORT.html``; returns the .md path."""
    from vibrobed.runner.results import atomic_write_text

    out = Path(out)
    if meta is None:
        p = out / META_FILE
        meta = json.loads(p.read_text()) if p.exists() else {"machine": machine_info()}
    verdicts = evaluate(out)
    markdown = render_markdown(build_blocks(out, verdicts, meta))
    atomic_write_text(out / "REPORT.md", markdown)
    atomic_write_text(out / "REPORT.html", render_html(markdown, out))
    table = {str(v.claim): {"claim": v.text, "verdict": v.verdict, "parts": v.parts} for v in verdicts}
    settled = meta.get("settle") or {}
    why = why_undecided(out, settled) if settled.get("claims") else {}
    for c, st in settled.get("claims", {}).items():
        # the settled verdict leads; the fixed-margin rule's verdict on all seeds stays beside it
        table[c] = {"claim": table[c]["claim"], "verdict": st["verdict"], "parts": st["parts"], "seeds": st["seeds"],
                    "decided_at_look": st["look"], "verdict_fixed_margin": table[c]["verdict"]}
        if c in why:
            table[c]["undecided"] = f"not decided within {settled['max_seeds']} seeds: " + "; ".join(why[c])
    atomic_write_text(out / "verdicts.json", json.dumps(table, indent=2) + "\n")
    return out / "REPORT.md"


def tiny_specs(n_grains: int = 20, width: float = 5.0, periods: int = 4, transient: int = 1, seeds=(0, 1, 2)) -> dict:
    """The five experiments shrunk to seconds per run (for tests and smoke checks; NOT the paper's system).

    The α = 2 sweeps share their configs, so in one runs directory most points run once.
    """
    from vibrobed.study.sweep import SweepSpec

    base = dict(n_grains=n_grains, width=width, periods=periods, transient=transient, displacement_periods=min(10, periods))
    a2 = {**base, "alpha": 2.0}
    seeds = tuple(seeds)
    return {
        "fig1": SweepSpec("fig1", base, {"contact_time": [0.222, 0.1], "alpha": [1.0, 2.0, 3.0]}, seeds, figure="fig1"),
        "fig2": SweepSpec("fig2", a2, {"contact_time": [0.222, 0.1, 0.0316]}, seeds, figure="fig2"),
        "fig3": SweepSpec("fig3", a2, {"contact_time": [0.222, 0.1]}, seeds, figure="fig3"),
        "fig4": SweepSpec("fig4", a2, {"contact_time": [0.0316, 0.1, 0.222]}, seeds, figure="fig4"),
        "walls": SweepSpec("walls", a2, {"wall_factor": [20.0, 1.0], "contact_time": [0.222, 0.1]}, seeds, figure="walls"),
        "models": SweepSpec("models", a2, {"contact_time": [0.0316, 0.1, 0.222]}, seeds, figure="models",
                            variants=_tiny_models()),
    }


def _tiny_models() -> dict:
    from vibrobed.study.experiments import MODELS

    return {k: {**v, "dt_fraction": min(v.get("dt_fraction", 50.0), 100.0)} for k, v in MODELS.items()}


def study_span(out: Path, names) -> dict[str, Any]:
    """When the finished runs behind the sweeps ``names`` of ``out`` were computed, whatever the invocations
    (a study resumed after a stop spans several): the first start (a run's end minus its wall time), the last
    end, the wall time between them, and the core-hours (each distinct run once)."""
    from vibrobed.runner.results import SUMMARY_FILE
    from vibrobed.study.sweep import runs_dir_of

    ends, walls = {}, {}
    for name in names:
        ds = _sweep(out, name)
        if ds is None:
            continue
        runs = runs_dir_of(out / name)
        for key, st in zip(ds["run_key"].values.ravel(), ds["status"].values.ravel()):
            f = runs / str(key) / SUMMARY_FILE
            if st == "ok" and f.exists():
                w = json.loads(f.read_text()).get("wall_time_s")
                if isinstance(w, int | float):
                    ends[str(key)], walls[str(key)] = f.stat().st_mtime, float(w)
    if not ends:
        return {"runs": 0}
    start = min(ends[k] - walls[k] for k in ends)
    end = max(ends.values())
    fmt = "%Y-%m-%d %H:%M:%S UTC"
    return {"runs": len(ends), "first_start": time.strftime(fmt, time.gmtime(start)),
            "last_end": time.strftime(fmt, time.gmtime(end)), "wall_s": end - start,
            "core_hours": sum(walls.values()) / 3600.0, "sweeps": list(names)}


def _count_finished(runs: Path) -> int:
    from vibrobed.runner.results import is_finished

    return sum(1 for d in runs.iterdir() if d.is_dir() and is_finished(d)) if runs.exists() else 0


def reproduce(out: str | Path = "docs/paper", quick: bool = False, scheduler: str | None = None,
              workers: int | None = None, *, specs=None, progress: bool = True, mode: str | None = None,
              settle: bool = False, max_seeds: int = 12, beyond: bool | dict = False) -> Path:
    """Run fig1, fig2, fig3, fig4 and walls into ``out/<name>/`` (shared runs in ``out/runs``), plot, report.

    ``specs``: replace the experiments (a dict name → SweepSpec, or a list of SweepSpecs);
    claims are judged from the sweeps named fig1 … walls. Finished runs are reused, so an
    interrupted reproduction resumes. With ``settle``, seeds are then added in rounds to the
    points of undecided claims, up to ``max_seeds``, and the onsets are bisected
    (:mod:`vibrobed.reproduction.adaptive`). With ``beyond``, the experiments beyond the paper (``preparation``,
    ``preparation-onsets``, ``models``; or a dict name → SweepSpec in their place) run too, into
    ``out/<name>/`` on the same runs directory, a sweep with variants one variant at a time.
    Returns the path of ``REPORT.md``.
    """
    from vibrobed.study.experiments import NAMES, experiment
    from vibrobed.study.sweep import gather, run_configs, write_spec
    from vibrobed.viz.figures import plot_sweep

    out = Path(out)
    if specs is None:
        specs = {n: experiment(n, quick) for n in NAMES}
        mode = mode or ("quick" if quick else "full")
    elif not isinstance(specs, dict):
        specs = {s.name: s for s in specs}
    mode = mode or "custom"
    configs = [cfg for spec in specs.values() for _, cfg in spec.points()]  # every point checked before anything runs
    out.mkdir(parents=True, exist_ok=True)
    started = time.strftime("%Y-%m-%d %H:%M:%S %Z")
    t0 = time.perf_counter()
    computed = [0]
    failed: list[str] = []

    # every point of every experiment on one executor, so both cores stay busy to the end
    runs = out / "runs"
    computed[0] = run_configs(configs, runs, scheduler=scheduler, workers=workers, progress=progress, desc="reproduce")
    phases = {"first round": time.perf_counter() - t0}
    for name, spec in specs.items():
        write_spec(spec, out / name, runs)
        ds = gather(out / name, spec)
        failed += [f"{name}: {f}" for f in json.loads(ds.attrs.get("failed", "[]"))]
    settled = None
    if settle:
        from vibrobed.reproduction.adaptive import settle as settle_rounds

        t1 = time.perf_counter()
        settled = settle_rounds(out, specs, max_seeds=max_seeds, scheduler=scheduler, workers=workers, progress=progress)
        computed[0] += settled["computed"]
        phases["settle rounds"] = time.perf_counter() - t1
        if "fig1" in specs and "alpha" in specs["fig1"].grid:
            from vibrobed.reproduction.adaptive import refine_onsets

            n0 = _count_finished(out / "runs")
            settled["bisection"] = {f"{tc:g}": a for tc, a in refine_onsets(
                out, specs["fig1"], scheduler=scheduler, workers=workers, progress=progress).items()}
            computed[0] += _count_finished(out / "runs") - n0
            phases["onset bisection"] = time.perf_counter() - t1 - phases["settle rounds"]
    beyond_names = []
    if beyond:
        from vibrobed.study.experiments import BEYOND
        from vibrobed.study.sweep import run_sweep

        n0 = _count_finished(out / "runs")
        chosen = beyond if isinstance(beyond, dict) else {n: experiment(n, quick) for n in BEYOND}
        for name in sorted(chosen, key=lambda n: n == "models"):  # the settled reproduction's parts first
            spec = chosen[name]
            if spec.variants:  # one variant after another, cheapest first: a stopped study leaves whole variants
                from vibrobed.study.sweep import _cost

                by_variant: dict[str, list] = {}
                for coords, cfg in spec.points():
                    by_variant.setdefault(coords["variant"], []).append(cfg)
                for label, cfgs in sorted(by_variant.items(), key=lambda kv: sum(_cost(c) for c in kv[1])):
                    run_configs(cfgs, runs, scheduler=scheduler, workers=workers, progress=progress,
                                desc=f"{name}: {label}")
            ds = run_sweep(spec, out / name, scheduler=scheduler, workers=workers, progress=progress, runs_dir=runs)
            failed += [f"{name}: {f}" for f in json.loads(ds.attrs.get("failed", "[]"))]
            beyond_names.append(name)
        computed[0] += _count_finished(out / "runs") - n0
        phases["beyond the paper"] = time.perf_counter() - t0 - sum(phases.values())
    for name in [*specs, *beyond_names]:
        plot_sweep(out / name)
    wall = time.perf_counter() - t0
    per_run: dict[str, float] = {}  # runs shared between sweeps count once
    asked: set[str] = set()
    for name in [*specs, *(["fig1-refine"] if settle else []), *beyond_names]:
        ds = _sweep(out, name) if (out / name).exists() else None
        if ds is not None:
            asked |= {str(k) for k, st in zip(ds["run_key"].values.ravel(), ds["status"].values.ravel())
                      if st != "not asked"}
            for key, w in zip(ds["run_key"].values.ravel(), ds["wall_time_s"].values.ravel()):
                if math.isfinite(w):
                    per_run[str(key)] = float(w)
    run_seconds = sum(per_run.values())
    present = [n for n in [*specs, "fig1-refine", "preparation", "preparation-onsets", "models"]
               if (out / n / "sweep.nc").exists()]
    study = {"without models": study_span(out, [n for n in present if n != "models"]), "all": study_span(out, present)}
    argv = " ".join(sys.argv[1:]) if Path(sys.argv[0]).name == "vibrobed" else ""
    meta = {
        "mode": mode, "wall_time_s": wall, "started": started, "computed": computed[0], "reused": max(0, len(asked) - computed[0]),
        "run_seconds": run_seconds, "phases_s": phases, "study": study, "scheduler": scheduler, "workers": workers, "failed": failed,
        "machine": machine_info(), "command": f"vibrobed {argv}" if argv else "vibrobed.reproduction.report.reproduce(...)",
    }
    if settled is not None:
        meta["settle"] = settled
    from vibrobed.runner.results import atomic_write_text

    atomic_write_text(out / META_FILE, json.dumps(meta, indent=2) + "\n")
    return write_report(out, meta)
