"""Onset hysteresis from a ramp (:mod:`vibrobed.study.ramp`): the up and down onsets and whether they differ.

The rule, fixed before any data, on J_u and, beside it, on the roll amplitude R: the threshold is ``rise`` (5 %)
× the largest J_u of the seed-mean Ĵ² (or the largest seed-mean R) on the ramp (J_u has no noise floor, so
no baseline is subtracted), held fixed in every resample. The up onset is where J_u of the seed mean first
rises through it on the way up; the down onset where it last stands above it on the way down. Both are
interpolated linearly in α between the two steps around the crossing (an onset at or below the ramp's first α
is reported as that α). Their 90 % intervals come from resampling the seeds with replacement (2000 times, a
fixed random seed). The onsets differ, a subcritical (hysteretic) onset, when the two intervals do not
overlap. First, though, the ramp must show convection: the seeds' means of Ĵ² (or R) over the ramp's top third
(both branches) must stand more than 3 standard errors above 0; otherwise there is no onset to find, and the
verdict says so.
"""

from __future__ import annotations

import math

import numpy as np

from vibrobed.analysis.onsets import crossing
from vibrobed.runner.convection import signed_sqrt

N_BOOT = 2000
BOOT_SEED = 20261217


def hysteresis(ds, rise: float = 0.05, n_boot: int = N_BOOT, seed: int = BOOT_SEED) -> dict:
    """Up and down onsets of a ramp dataset (dims seed, step; coords alpha, branch), from the seed mean of Ĵ²
    (J_u, the verdict) and, beside them under ``"roll"``, from the seed mean of the roll amplitude R (the same
    rule on R: linear, so its seed mean is unbiased, and far less noisy over short steps)."""
    out = _onsets(ds, "J2_u", np.vectorize(signed_sqrt, otypes=[float]), rise, n_boot, seed)
    roll = _onsets(ds, "roll", lambda v: v, rise, n_boot, seed)
    out["roll"] = {k: roll[k] for k in ("threshold", "onset_up", "onset_up_90", "onset_down", "onset_down_90",
                                        "hysteretic", "verdict")}
    return out


def _onsets(ds, var: str, transform, rise: float, n_boot: int, seed: int) -> dict:
    alphas = ds["alpha"].values
    branch = ds["branch"].values
    j2 = ds[var].transpose("seed", "step").values
    j2 = j2[np.isfinite(j2).all(axis=1)]
    n = j2.shape[0]
    if n == 0:
        raise ValueError(f"hysteresis: no seed has {var} at every step")
    # is there convection on the ramp at all? the seeds' means over its top third (both branches), one per seed
    top = alphas >= alphas.max() - (alphas.max() - alphas.min()) / 3.0
    per_seed = j2[:, top].mean(axis=1)
    m_top = float(per_seed.mean())
    se_top = float(per_seed.std(ddof=1) / math.sqrt(n)) if n > 1 else math.inf
    if not m_top > 3.0 * se_top:
        return {"threshold": math.nan, "threshold_J_u": math.nan, "onset_up": None, "onset_up_90": (math.nan, math.nan),
                "onset_down": None, "onset_down_90": (math.nan, math.nan), "seeds": int(n), "hysteretic": False,
                "top_mean": m_top, "top_se": se_top,
                "verdict": (f"no convection resolved on the ramp ({var} over its top third: {m_top:.3g} ± {se_top:.2g}, "
                            f"within 3 standard errors of 0): no onset")}
    up = np.nonzero(branch > 0)[0]
    # the down branch read in increasing α, ending at the top of the ramp
    down = np.concatenate([np.nonzero(branch < 0)[0][::-1], up[-1:]])
    ju = transform
    threshold = rise * float(np.nanmax(ju(j2.mean(axis=0))))

    def onsets(means: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        v = ju(means)
        th = np.full(v.shape[0], threshold)
        return (crossing(alphas[up], v[:, up], th, skip_baseline=False),
                crossing(alphas[down], v[:, down], th, skip_baseline=False))

    u, d = onsets(j2.mean(axis=0)[None, :])
    idx = np.random.default_rng(seed).integers(0, n, size=(n_boot, n))
    bu, bd = onsets(j2[idx].mean(axis=1))

    def interval(b):
        b = np.sort(b)
        return float(b[int(math.floor(0.05 * (n_boot - 1)))]), float(b[int(math.ceil(0.95 * (n_boot - 1)))])

    iu, idn = interval(bu), interval(bd)
    differ = bool(iu[1] < idn[0] or idn[1] < iu[0])
    return {
        "threshold": threshold, "threshold_J_u": threshold, "onset_up": _finite(u[0]), "onset_up_90": iu, "onset_down": _finite(d[0]),
        "onset_down_90": idn, "seeds": int(n), "hysteretic": differ, "top_mean": m_top, "top_se": se_top,
        "verdict": ("the up and down onsets differ: a subcritical (hysteretic) onset" if differ else
                    "the up and down onsets agree within their 90 % intervals: no hysteresis resolved"),
    }


def _finite(v: float) -> float | None:
    return float(v) if math.isfinite(v) else None
