"""Onsets of convection α_c(t_c) with uncertainty: a bootstrap over seeds (docs/report.md, "Settling the claims").

The rule, fixed before any data (the report's claim 2 uses its absolute form on the unbiased Ĵ²,
``absolute=True``: the threshold is a fixed number, with no baseline, since Ĵ² has no noise floor):

* The baseline b is the seed-mean J at the smallest α of the grid; the threshold is
  b + ``min_rise`` (the report uses ONSET_MIN_RISE × the largest mean J of Fig. 1, as the
  rule of claim 2 does, and holds it fixed in every resample).
* α_c is where the seed-mean J(α) first rises through the threshold, linearly interpolated
  between the two grid points around the crossing; no crossing: the onset lies beyond the
  grid (``None``). Interpolation across a coarse interval is biased where J(α) has a kink;
  the interval says how uncertain the seeds make α_c, and refining the grid near it
  (:func:`bisection_alpha`) removes the bias.
* Uncertainty: the seeds are resampled with replacement (the same seeds at every α, since
  a seed is one settled bed shaken at each α), ``n_boot`` = 2000 times with a fixed random
  seed, and α_c recomputed; the 90 % interval is the 5th–95th percentile of those values.
  Resamples without an onset count as +∞, so an interval may be open above ("> α_max").
* Refinement: the next α to run is the midpoint of the grid interval that holds α_c
  (:func:`bisection_alpha`), which halves the grid's contribution to the uncertainty.

Everything is vectorised over the resamples (NumPy), so a table of onsets takes milliseconds. The onset
figure is :func:`vibrobed.viz.onsets.plot_onsets`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

N_BOOT = 2000
LEVEL = 0.9
BOOT_SEED = 20261214  # the resampling is reproducible


@dataclass(frozen=True)
class Onset:
    """α_c with its bootstrap interval (``hi`` = inf when over 5 % of resamples had no onset)."""

    value: float | None
    lo: float
    hi: float
    n_seeds: int
    no_onset_fraction: float

    def text(self) -> str:
        if self.value is None:
            return f"none in the grid (90 % interval: {self._interval()})"
        return f"{self.value:.3g} [{self._interval()}]"

    def _interval(self) -> str:
        hi = "∞" if not math.isfinite(self.hi) else f"{self.hi:.3g}"
        lo = "∞" if not math.isfinite(self.lo) else f"{self.lo:.3g}"
        return f"{lo}, {hi}"


def crossing(alphas: np.ndarray, means: np.ndarray, threshold: np.ndarray, skip_baseline: bool = True) -> np.ndarray:
    """First upward crossing of ``threshold`` by each row of ``means`` (rows: resamples), interpolated
    linearly in α; inf where a row never crosses. ``means`` (B, nα), ``threshold`` (B,). With
    ``skip_baseline`` the first column is the baseline and never an onset; without, a row already above
    at the first α crosses there (``alphas[0]``)."""
    above = means > threshold[:, None]
    if skip_baseline:
        above[:, 0] = False  # the baseline itself is not an onset
    any_above = above.any(axis=1)
    first = np.argmax(above, axis=1)
    prev = np.maximum(first - 1, 0)
    rows = np.arange(means.shape[0])
    y0, y1 = means[rows, prev], means[rows, first]
    a0, a1 = alphas[prev], alphas[first]
    with np.errstate(invalid="ignore", divide="ignore"):
        f = np.where(y1 > y0, (threshold - y0) / (y1 - y0), 1.0)
    a = a0 + np.clip(f, 0.0, 1.0) * (a1 - a0)
    return np.where(any_above, a, np.inf)


def onset_of(alphas, j, min_rise: float, n_boot: int = N_BOOT, level: float = LEVEL, seed: int = BOOT_SEED,
             absolute: bool = False) -> Onset:
    """α_c of one t_c from ``j`` (nα × n_seeds; NaN for missing runs), with its bootstrap interval.

    The threshold is the baseline (the seed mean at the smallest α, in every resample its own) plus
    ``min_rise``; with ``absolute``, ``min_rise`` itself, and the smallest α may be the onset."""
    alphas = np.asarray(alphas, dtype=float)
    j = np.asarray(j, dtype=float)
    if j.ndim != 2 or j.shape[0] == 0:  # no α with data (a row not yet run)
        return Onset(None, math.nan, math.nan, 0, math.nan)
    keep = np.isfinite(j).all(axis=0)  # seeds finished at every α (paired resampling)
    j = j[:, keep]
    n = j.shape[1]
    if n == 0:
        return Onset(None, math.nan, math.nan, 0, math.nan)
    full = j.mean(axis=1)
    base = 0.0 if absolute else full[0]
    value = float(crossing(alphas, full[None, :], np.array([base + min_rise]), skip_baseline=not absolute)[0])
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, n, size=(n_boot, n))
    means = j[:, idx].mean(axis=2).T  # (B, nα)
    thr = np.full(n_boot, min_rise) if absolute else means[:, 0] + min_rise
    boot = crossing(alphas, means, thr, skip_baseline=not absolute)
    tail = (1.0 - level) / 2.0
    b = np.sort(boot)  # order statistics (a resample without an onset is +inf and sorts last)
    lo, hi = b[int(math.floor(tail * (n_boot - 1)))], b[int(math.ceil((1.0 - tail) * (n_boot - 1)))]
    return Onset(value if math.isfinite(value) else None, float(lo), float(hi), n, float(np.mean(~np.isfinite(boot))))


def onset_table(ds, min_rise: float, var: str = "J", absolute: bool = False) -> dict[float, Onset]:
    """α_c(t_c) of ``var`` for every t_c of a sweep with dims (contact_time, alpha, seed) (``absolute``: see
    :func:`onset_of`)."""
    out = {}
    for tc in sorted(ds["contact_time"].values.tolist(), reverse=True):
        da = ds[var].sel(contact_time=tc).dropna("alpha", how="all").sortby("alpha").transpose("alpha", "seed")
        out[float(tc)] = onset_of(da["alpha"].values, da.values, min_rise, absolute=absolute)
    return out


def grid_bracket(alphas, onset: Onset) -> tuple[float, float] | None:
    """The grid interval (last α below, first α above the threshold) that holds α_c."""
    if onset.value is None:
        return None
    a = np.sort(np.asarray(alphas, dtype=float))
    i = int(np.searchsorted(a, onset.value))
    if i == 0 or i >= len(a):
        return None
    return float(a[i - 1]), float(a[i])


def bisection_alpha(alphas, onset: Onset) -> float | None:
    """The α to run next: the midpoint of the grid interval that holds α_c (None without an onset)."""
    br = grid_bracket(alphas, onset)
    return None if br is None else 0.5 * (br[0] + br[1])
