"""The wall-friction study's figure: J_u(t_c, μ_w) and σ(t_c, μ_w) as maps, one row per pair model.

Each cell is the seed mean over the runs at (t_c, μ_w): J_u = sign·sqrt of the seed mean of Ĵ² (the unbiased
convection strength the report judges), and σ on a log scale, with the value written in the cell (grey where the
seed mean of σ is ≤ 0: a bed held by its walls compacts, h_cm < h_cm,0). μ_w = inf is
the paper's viscous side wall. What the maps show is judged in :mod:`vibrobed.reproduction.wall_friction`.
"""

from __future__ import annotations

import math

import numpy as np

from vibrobed.analysis.stats import seed_stats
from vibrobed.analysis.sweeps import load
from vibrobed.viz.common import new_figure


def _label(mu: float) -> str:
    return "∞ (paper)" if math.isinf(mu) else f"{mu:g}"


def _cells(ax, values, tcs, mus, *, cmap, norm, fmt, positive_only=False):
    """One map of ``values[t_c, μ_w]`` with each value written in its cell; ``positive_only`` (a log scale): the
    cells ≤ 0 are grey, their value written."""
    from matplotlib.patches import Rectangle

    x = np.arange(len(tcs) + 1) - 0.5
    y = np.arange(len(mus) + 1) - 0.5
    shown = np.ma.masked_where(~(values > 0), values) if positive_only else values
    mesh = ax.pcolormesh(x, y, shown.T, cmap=cmap, norm=norm, shading="flat")
    for i in range(len(tcs)):
        for j in range(len(mus)):
            v = values[i, j]
            if np.isfinite(v) and positive_only and v <= 0:
                ax.add_patch(Rectangle((i - 0.5, j - 0.5), 1.0, 1.0, color="0.8", lw=0))
                ax.text(i, j, fmt(v), ha="center", va="center", fontsize=6.5, color="k")
            elif np.isfinite(v):
                r, g, b_, _ = mesh.cmap(norm(v))
                dark = 0.299 * r + 0.587 * g + 0.114 * b_ < 0.5  # white text on dark cells
                ax.text(i, j, fmt(v), ha="center", va="center", fontsize=6.5, color="w" if dark else "k")
    ax.set_xticks(range(len(tcs)), [f"{t:g}" for t in tcs], rotation=60, fontsize=7.5)
    ax.set_yticks(range(len(mus)), [_label(m) for m in mus], fontsize=8)
    ax.set_xlabel("contact time t_c [cs]")
    ax.set_ylabel("side walls' μ_w")
    return mesh


def wall_friction_map(source, axes=None):
    """The J_u and σ maps of a ``wall-friction`` sweep (dims variant, contact_time, wall_friction, seed);
    returns the axes."""
    from matplotlib.colors import LogNorm, TwoSlopeNorm

    data = load(source)
    ds = data.ds
    variants = ds["variant"].values.tolist() if "variant" in ds.dims else [None]
    if axes is None:
        fig = new_figure((11.0, 3.4 * len(variants) + 0.4))
        axes = list(np.ravel(fig.subplots(len(variants), 2, squeeze=False)))
    tcs = ds["contact_time"].values.tolist()
    mus = ds["wall_friction"].values.tolist()
    j2 = ds["J2_u"]
    top = float(np.nanmax(np.abs(seed_stats(j2)[0].values))) if np.isfinite(j2.values).any() else 1.0
    top = math.sqrt(top) if top > 0 else 1.0
    for k, var in enumerate(variants):
        sub = ds if var is None else ds.sel(variant=var)
        m = seed_stats(sub["J2_u"].transpose("contact_time", "wall_friction", "seed"))[0].values
        ju = np.sign(m) * np.sqrt(np.abs(m))
        s = seed_stats(sub["sigma"].transpose("contact_time", "wall_friction", "seed"))[0].values
        a, b = axes[2 * k], axes[2 * k + 1]
        mesh = _cells(a, ju, tcs, mus, cmap="RdBu_r", norm=TwoSlopeNorm(0.0, -top, top), fmt=lambda v: f"{v:.2f}")
        a.figure.colorbar(mesh, ax=a, label="J_u [cells/sample]")
        a.set_title(f"J_u of the seed mean of Ĵ²{'' if var is None else ' — ' + var}", fontsize=9, loc="left")
        pos = s[np.isfinite(s) & (s > 0)]
        norm = LogNorm(max(pos.min(), 0.1), max(pos.max(), 10.0)) if pos.size else LogNorm(0.1, 10.0)
        mesh = _cells(b, s, tcs, mus, cmap="viridis", norm=norm, fmt=lambda v: f"{v:.2g}", positive_only=True)
        b.figure.colorbar(mesh, ax=b, label="σ (Eq. 10)")
        b.set_title("detachment ratio σ (> 1: detached; grey, ≤ 0: compacted)", fontsize=9, loc="left")
    return axes
