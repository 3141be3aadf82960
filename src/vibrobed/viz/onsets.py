"""Figures of the onsets of convection α_c(t_c) (:mod:`vibrobed.analysis.onsets`): the onset curve with
its bootstrap intervals and grid brackets, and the onsets per variant of a sweep of preparations
or contact models."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from vibrobed.analysis.onsets import Onset, grid_bracket
from vibrobed.analysis.sweeps import load
from vibrobed.viz.common import ax_or_new, plain_log


def plot_onsets(table: dict[float, Onset], ax=None, alphas=None):
    """The onset curve α_c(t_c) with its 90 % intervals (an open interval: an arrow up; no onset: a
    triangle at the bottom of its interval) and, given the grid ``alphas`` (one list, or {t_c: list}
    where bisection refined some rows), the grid interval that holds each α_c as a grey bar (the
    uncertainty the interpolation leaves). Returns the axes."""
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(5.6, 4.0))
    tcs = np.array(sorted(table))
    for k, tc in enumerate(tcs):
        o = table[tc]
        grid = alphas.get(tc) if isinstance(alphas, dict) else alphas
        br = grid_bracket(grid, o) if grid is not None else None
        if br is not None:
            ax.plot([tc, tc], br, color="0.75", lw=8, solid_capstyle="butt", zorder=0,
                    label="grid interval holding α_c" if k == 0 else None)
        top = o.hi if math.isfinite(o.hi) else None
        if o.value is not None:
            lo, hi = o.value - o.lo, (top - o.value) if top is not None else 0.0
            ax.errorbar([tc], [o.value], yerr=[[max(lo, 0.0)], [max(hi, 0.0)]], fmt="o", color="C0", capsize=3,
                        label="α_c, 90 % bootstrap interval" if k == 0 else None)
        if top is None and math.isfinite(o.lo):
            ax.annotate("", xy=(tc, o.lo + 0.6), xytext=(tc, o.lo), arrowprops={"arrowstyle": "->", "color": "C3"})
        if o.value is None and math.isfinite(o.lo):
            ax.plot([tc], [o.lo], "^", color="C3")
    ax.set_xscale("log")
    ax.set_xlabel("contact time t_c [cs]")
    ax.set_ylabel("onset α_c (90 % interval)")
    ax.set_title("Onset of convection: bootstrap over seeds", fontsize=10)
    if ax.get_legend_handles_labels()[0]:  # a sweep with no onset found draws no labelled marks
        ax.legend(fontsize=8, loc="upper right")
    return ax


def save_onset_curve(table: dict[float, Onset], path: Path, alphas=None, dpi: int = 120) -> Path:
    """:func:`plot_onsets` of ``table`` (and the grid ``alphas``) on a figure of its own, written to ``path`` (PNG)."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.6, 4.0))
    plot_onsets(table, ax=ax, alphas=alphas)
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


def onsets_by_variant(source, ax=None, min_rise_fraction: float = 0.05):
    """α_c(t_c) with 90 % bootstrap intervals, one curve per variant of a (variant, contact_time, alpha) sweep;
    the threshold is min_rise_fraction × the largest mean J of the whole sweep (the report's rule)."""
    from vibrobed.analysis.onsets import onset_table

    data = load(source)
    ax = ax_or_new(ax)
    ds = data.ds
    jmax = float(np.nanmax(ds["J"].mean("seed").values))
    for i, label in enumerate(ds["variant"].values.tolist()):
        table = onset_table(ds.sel(variant=label), min_rise_fraction * jmax)
        tcs = np.array(sorted(table)) * (1.0 + 0.04 * (i - 1))
        vals = [table[t].value if table[t].value is not None else np.nan for t in sorted(table)]
        lo = [max(v - table[t].lo, 0) if np.isfinite(v) else 0 for v, t in zip(vals, sorted(table))]
        hi = [max(table[t].hi - v, 0) if np.isfinite(v) and np.isfinite(table[t].hi) else 0 for v, t in zip(vals, sorted(table))]
        ax.errorbar(tcs, vals, yerr=[lo, hi], marker="osD"[i % 3], color=f"C{i}", capsize=3, label=label)
    ax.set_xscale("log")
    plain_log(ax.xaxis)
    ax.set_xlabel("contact time t_c [cs]")
    tcs = sorted(float(t) for t in ds["contact_time"].values)
    if len(tcs) <= 6:
        ax.set_xticks(tcs, [f"{t:.3g}" for t in tcs])
    ax.set_ylabel("onset α_c (90 % bootstrap interval)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, which="both")
    ax.set_title("Onset of convection per preparation", fontsize=9.5, loc="left")
    return ax
