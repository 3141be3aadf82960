"""Statistics over seeds (docs/report.md, "Statistics"): mean ± standard error, and Spearman's rank correlation.

Every figure and verdict is a mean over seeds with its standard error, the sample standard
deviation (ddof = 1) over sqrt(n) of the n finite values — :func:`scipy.stats.sem`.
Spearman's ρ is :func:`scipy.stats.spearmanr` (ties get their average rank), with the
degenerate inputs (fewer than 3 points, a constant series) answered by ``nan``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Stat:
    """Mean ± standard error over seeds (``n`` finite values; ``se`` is nan for n < 2)."""

    mean: float
    se: float
    n: int

    def text(self, fmt: str = ".3g") -> str:
        """``mean ± se`` (``n/a`` without data, ``?`` for the error of a single seed)."""
        if not math.isfinite(self.mean):
            return "n/a"
        se = format(self.se, ".2g") if math.isfinite(self.se) else "?"
        return f"{format(self.mean, fmt)} ± {se}"


def stat_of(values) -> Stat:
    """Mean and standard error (ddof = 1, :func:`scipy.stats.sem`) of the finite values."""
    from scipy import stats

    v = np.asarray(values, dtype=float).ravel()
    v = v[np.isfinite(v)]
    n = len(v)
    if n == 0:
        return Stat(math.nan, math.nan, 0)
    se = float(stats.sem(v, ddof=1)) if n >= 2 else math.nan
    return Stat(float(np.mean(v)), se, n)


def stats_along(da, dim: str) -> tuple[list[float], list[Stat]]:
    """(coordinate values ascending, :func:`stat_of` over seeds at each) of a DataArray with dims (dim, seed)."""
    xs = sorted(float(v) for v in da[dim].values)
    return xs, [stat_of(da.sel({dim: x}).values) for x in xs]


def seed_stats(da, dim: str = "seed"):
    """(mean, se, n) DataArrays over ``dim``, ignoring NaN (failed or missing runs)."""
    n = da.count(dim)
    mean = da.mean(dim, skipna=True)
    se = da.std(dim, ddof=1, skipna=True) / np.sqrt(n)
    return mean, se.where(n >= 2), n


def spearman(x, y) -> float:
    """Spearman rank correlation (ties get their average rank); nan for < 3 points or a constant input."""
    from scipy import stats

    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    keep = np.isfinite(x) & np.isfinite(y)
    x, y = x[keep], y[keep]
    if len(x) < 3 or np.ptp(x) == 0 or np.ptp(y) == 0:
        return math.nan
    return float(stats.spearmanr(x, y).statistic)
