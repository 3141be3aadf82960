"""The hysteresis loop of a ramp (:mod:`vibrobed.study.ramp`): J_u and the roll amplitude against α,
up and down, one colour per contact time; the onsets of :func:`vibrobed.analysis.hysteresis.hysteresis`
marked on the α axis."""

from __future__ import annotations

import math

import numpy as np

from vibrobed.runner.convection import signed_sqrt
from vibrobed.viz.common import axes_or_new, marker_for


def _branch(ax, alphas, mean, se, *, color, marker, ls, label):
    ax.fill_between(alphas, mean - se, mean + se, color=color, alpha=0.15, lw=0)
    ax.plot(alphas, mean, ls=ls, marker=marker, ms=4, color=color, label=label)


def plot_ramp(ramps: dict[float, tuple], axes=None):
    """``ramps``: {t_c: (dataset, hysteresis dict)}. Left: J_u of the seed-mean Ĵ² (band: ± one standard error
    of Ĵ², mapped through the signed square root); right: the roll amplitude's seed mean ± its error.
    Up branches solid, down branches dashed; the up (▲) and down (▼) onsets with their 90 % intervals."""
    axes = axes_or_new(axes, 2, (11.0, 4.4))
    for i, (tc, (ds, hy)) in enumerate(sorted(ramps.items(), reverse=True)):
        color, marker = f"C{i}", marker_for(tc, i)
        alphas, branch = ds["alpha"].values, ds["branch"].values
        n = ds.sizes["seed"]
        for var, ax in (("J2_u", axes[0]), ("roll", axes[1])):
            v = ds[var].transpose("seed", "step").values
            m = np.nanmean(v, axis=0)
            se = np.nanstd(v, axis=0, ddof=1) / math.sqrt(n) if n > 1 else np.zeros_like(m)
            for sel, ls, tag in ((branch > 0, "-", "up"), (branch < 0, "--", "down")):
                idx = np.nonzero(sel)[0]
                if tag == "down":  # join the down branch to the top of the ramp
                    idx = np.concatenate([np.nonzero(branch > 0)[0][-1:], idx])
                a = alphas[idx]
                if var == "J2_u":
                    mean = np.array([signed_sqrt(x) for x in m[idx]])
                    lo = np.array([signed_sqrt(x) for x in m[idx] - se[idx]])
                    hi = np.array([signed_sqrt(x) for x in m[idx] + se[idx]])
                    ax.fill_between(a, lo, hi, color=color, alpha=0.15, lw=0)
                    ax.plot(a, mean, ls=ls, marker=marker, ms=4, color=color,
                            label=f"t_c = {tc:g} cs, {tag}" if tag == "up" else None)
                else:
                    _branch(ax, a, m[idx], se[idx], color=color, marker=marker, ls=ls, label=None)
        for ax, h in ((axes[0], hy), (axes[1], hy.get("roll"))):
            if h is None:
                continue
            for key, sym in (("onset_up", "^"), ("onset_down", "v")):
                v = h.get(key)
                if v is not None:
                    lo, hi = h[f"{key}_90"]
                    ax.errorbar([v], [h["threshold"]], xerr=[[v - lo], [min(hi, alphas.max()) - v]], fmt=sym,
                                color=color, ms=8, capsize=3, mec="k", mew=0.5)
            if math.isfinite(h["threshold"]):
                ax.axhline(h["threshold"], color=color, lw=0.6, ls=":")
    axes[0].set_xlabel("α")
    axes[0].set_ylabel("J_u [cells per sample]")
    axes[0].set_title("unbiased convection strength (solid: α up, dashed: down)", fontsize=9)
    axes[1].set_xlabel("α")
    axes[1].set_ylabel("roll amplitude R [cells per sample]")
    axes[1].set_title("R > 0: grains fall at the side walls", fontsize=9)
    axes[1].axhline(0.0, color="0.6", lw=0.6)
    axes[0].legend(fontsize=8)
    return axes[0].figure
