"""Figures of sweeps over variants and of any other grid: :func:`models` (J and σ against t_c, one line per
contact model or preparation) and :func:`overview` (one quantity against a grid's first numeric dim)."""

from __future__ import annotations

import numpy as np

from vibrobed.analysis.sweeps import load
from vibrobed.viz.common import OTHER_MARKERS, ax_or_new, axes_or_new, errorbar_with_seeds, plain_log, set_title


def overview(source, ax=None, var: str = "J"):
    """``var`` versus the first numeric grid dim, one curve per value of the next dim (the others at their first
    value); a grid of labels alone (variants) is drawn at evenly spaced, labelled positions."""
    data = load(source)
    ax = ax_or_new(ax)
    dims = data.grid_dims
    da = data.ds[var]
    if not dims:
        errorbar_with_seeds(ax, [0.0], da.expand_dims(point=[0]), marker="o", color="C0", label=var)
        return ax
    numeric = [d for d in dims if np.issubdtype(da[d].dtype, np.number)]
    xdim = numeric[0] if numeric else dims[0]
    rest = [d for d in dims if d != xdim]
    da = da.isel({d: 0 for d in rest[1:]})
    if numeric:
        xs = np.asarray(da[xdim].values, dtype=float)
    else:
        xs = np.arange(da[xdim].size, dtype=float)
        ax.set_xticks(xs, [str(v) for v in da[xdim].values.tolist()])
    curves = da[rest[0]].values.tolist() if rest else [None]
    for i, c in enumerate(curves):
        one = da if c is None else da.sel({rest[0]: c})
        text = "" if c is None else f"{rest[0]} = {c:g}" if isinstance(c, int | float) else f"{rest[0]} = {c}"
        errorbar_with_seeds(ax, xs, one, marker=OTHER_MARKERS[i % len(OTHER_MARKERS)], color=f"C{i}", label=text)
    finite = xs[np.isfinite(xs)]
    if numeric and len(finite) > 2 and (finite > 0).all() and finite.max() / finite.min() > 20:
        ax.set_xscale("log")
    ax.set_xlabel(xdim)
    ax.set_ylabel(var)
    ax.grid(alpha=0.3)
    if len(curves) > 1:
        ax.legend(fontsize=8)
    set_title(ax, f"{var} over the sweep (mean ± s.e. over seeds)", data)
    return ax


def models(source, axes=None):
    """The experiment ``models``: J and σ versus t_c at α = 2, one line per contact model."""
    data = load(source)
    axes = axes_or_new(axes, 2, (11.0, 4.3))
    ds = data.ds
    for i, label in enumerate(ds["variant"].values.tolist()):
        sub = ds.sel(variant=label)
        for ax, var in zip(axes, ("J", "sigma")):
            errorbar_with_seeds(ax, sub["contact_time"].values, sub[var], marker="osD^v"[i % 5], color=f"C{i}",
                                 label=label, xlog=True, offset=1.0 + 0.03 * (i - 2))
    tcs = sorted(float(t) for t in ds["contact_time"].values)
    for ax, lab in zip(axes, ("convection strength J [cells/sample]", "detachment ratio σ")):
        ax.set_xscale("log")
        plain_log(ax.xaxis)
        if len(tcs) <= 6:  # few points: label the grid values themselves
            ax.set_xticks(tcs, [f"{t:.3g}" for t in tcs])
        ax.set_xlabel("contact time t_c [cs]")
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3, which="both")
    axes[1].set_yscale("log")
    axes[0].legend(fontsize=8)
    what = "preparation" if data.spec is not None and data.spec.name.startswith("preparation") else "contact model"
    axes[0].set_title(f"J versus t_c at α = 2, per {what}", fontsize=9.5, loc="left")
    axes[1].set_title("σ versus t_c", fontsize=9.5, loc="left")
    return axes
