"""What every figure of :mod:`vibrobed.viz` shares: a Figure without pyplot, axes made when none are
given, the PNG/PDF writer, the markers of the paper's contact times, the parameters line, and the
mean ± standard error over seeds drawn as error bars with the single seeds faint
(docs/report.md, "Statistics").
"""

from __future__ import annotations

import hashlib
import json
import math
from pathlib import Path

import numpy as np

from vibrobed._version import __version__
from vibrobed.analysis.stats import seed_stats
from vibrobed.analysis.sweeps import SweepData
from vibrobed.files import atomic_write_text

DPI = 150
# the paper's markers for the contact times of Fig. 1
TC_MARKERS = {0.141: "^", 0.1: "x", 0.0316: "o", 0.00316: "s"}
OTHER_MARKERS = ("D", "v", "P", "*", "<", ">", "h")


def new_figure(figsize=(6.4, 4.8)):
    """A matplotlib Figure that needs no pyplot and no display (renders with Agg)."""
    from matplotlib.figure import Figure

    return Figure(figsize=figsize, layout="constrained")


def ax_or_new(ax, figsize=(6.4, 4.8)):
    """``ax``, or the axes of a new figure of ``figsize`` [inches] when ``ax`` is None."""
    return new_figure(figsize).add_subplot() if ax is None else ax


def axes_or_new(axes, n: int, figsize, **kw) -> list:
    """``axes`` as a flat list of at least ``n``, or a new figure's row of ``n`` axes (``kw``: to ``subplots``)."""
    if axes is not None:
        axes = list(np.ravel(axes))
        if len(axes) < n:
            raise ValueError(f"need {n} axes, got {len(axes)}")
        return axes
    fig = new_figure(figsize)
    return list(np.ravel(fig.subplots(1, n, squeeze=False, **kw)))


def save(fig, path_stem: str | Path) -> list[Path]:
    """Write ``path_stem.png`` (dpi 150) and ``path_stem.pdf``; returns both paths."""
    stem = Path(path_stem)
    stem.parent.mkdir(parents=True, exist_ok=True)
    out = []
    for ext in ("png", "pdf"):
        p = stem.with_name(stem.name + f".{ext}")
        fig.savefig(p, dpi=DPI)
        out.append(p)
    return out


FIGURE_STAMP = "figure.json"  # what a sweep's figure was drawn from, beside the figure


def figure_stamp(directory: Path) -> dict:
    """What a sweep's figure depends on: the SHA-256 of its ``sweep.nc`` and vibrobed's version."""
    return {"sweep_sha256": hashlib.sha256((directory / "sweep.nc").read_bytes()).hexdigest(), "version": __version__}


def unchanged_figure(directory: Path, stamp: dict) -> list[Path] | None:
    """The figure's files when ``directory/figure.json`` records ``stamp`` and the files are all there, else None."""
    try:
        old = json.loads((directory / FIGURE_STAMP).read_text())
    except (OSError, ValueError):
        return None
    files = [directory / f for f in old.get("files", [])]
    same = {k: old.get(k) for k in stamp} == stamp
    return files if same and files and all(f.exists() for f in files) else None


def record_figure(directory: Path, stamp: dict, paths: list[Path]) -> None:
    """Write ``directory/figure.json``: the figure's ``stamp`` and its files' names."""
    atomic_write_text(directory / FIGURE_STAMP, json.dumps({**stamp, "files": [p.name for p in paths]}, indent=2) + "\n")


def params_text(data: SweepData, skip=()) -> str:
    """The fixed parameters of a sweep in the paper's words (fields in ``skip`` left out)."""
    b = data.base
    if not b:
        return ""
    skip = set(skip) | set(data.grid_dims)
    parts = [f"N = {b['n_grains']}", f"ε = {b['restitution']:g}", f"d0 = {b['diameter']:g} mm",
             f"L = {b['width']:g} d0", f"A0 = {b['amplitude']:g} mm"]
    if "alpha" not in skip:
        parts.append(f"α = {b['alpha']:g}")
    if "contact_time" not in skip:
        parts.append(f"t_c = {b['contact_time']:g} cs")
    if "wall_factor" not in skip and b.get("wall_factor", 20.0) != 20.0:
        parts.append(f"wall factor {b['wall_factor']:g}")
    if "wall_tangential_factor" not in skip and b.get("wall_tangential_factor") is not None:
        parts.append(f"side walls' D̃_t/D_t {b['wall_tangential_factor']:g}")
    if b.get("gravity", 1.0) != 1.0:
        parts.append(f"g = {b['gravity']:g} mm/cs²")
    parts.append(f"{b['periods']} periods after {b['transient']}")
    ok = (data.ds["status"] == "ok").sum("seed").values if "status" in data.ds else np.array([data.n_seeds])
    lo, hi = (int(ok.min()), int(ok.max())) if ok.size else (data.n_seeds, data.n_seeds)
    parts.append(f"{hi} seed{'s' if hi != 1 else ''}" if lo == hi else f"{lo}–{hi} seeds a point")
    return ", ".join(parts)


def sampling_text(data: SweepData) -> str:
    """How J was sampled: the interval Δt between samples and the cells' frame and size [d0]."""
    b = data.base
    k = b.get("flux_samples_per_period", 1)
    dt = "Δt = T" if k == 1 else f"Δt = T/{k}"
    return f"sample {dt}, {b.get('flux_frame', 'container')}-frame cells of {b.get('cell_size', 1.0):g} d0"


def marker_for(tc: float, i: int) -> str:
    """The paper's marker of the contact time ``tc`` [cs], else the ``i``-th of the others."""
    for k, m in TC_MARKERS.items():
        if math.isclose(tc, k, rel_tol=1e-3):
            return m
    return OTHER_MARKERS[i % len(OTHER_MARKERS)]


def errorbar_with_seeds(ax, x, da, *, marker, color, label, xlog=False, offset=1.0, ls="-"):
    """Mean ± se over seeds as error bars, each seed as a faint point."""
    mean, se, _ = seed_stats(da)
    xs = np.asarray(x, dtype=float) * offset if xlog else np.asarray(x, dtype=float) + (offset - 1.0)
    open_marker = marker not in ("x", "+")
    ax.errorbar(xs, mean.values, yerr=se.fillna(0).values, marker=marker, color=color, ms=7, capsize=3, lw=1.2, ls=ls,
                mfc="none" if open_marker else color, mew=1.4, label=label)
    vals = da.transpose(..., "seed").values
    for j in range(vals.shape[-1]):
        ax.plot(xs, vals[..., j], linestyle="none", marker=marker, color=color, ms=4, alpha=0.3, mew=0.8,
                mfc="none" if open_marker else color)


def set_title(ax, title: str, data: SweepData, skip=()):
    """``title`` above the sweep's fixed parameters (:func:`params_text`), small, left."""
    ax.set_title(f"{title}\n{params_text(data, skip)}", fontsize=8.5, loc="left")


def plain_log(axis) -> None:
    """Log-axis tick labels as plain numbers (0.01, 0.1) instead of powers of ten."""
    from matplotlib.ticker import FuncFormatter, NullFormatter

    axis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    axis.set_minor_formatter(NullFormatter())


def unbiased_errorbar(ax, x, da_j2, *, marker, color, label, offset=1.0, xlog=False, ls="--"):
    """J_u = sign(m)·sqrt(‖m‖) of the seed mean m of Ĵ² (``da_j2``, dims (x, seed)), with the image of m ± s.e. as
    its (asymmetric) error bar: the estimator the report judges. No single seeds: a seed's J_u is not it."""
    mean, se, _ = seed_stats(da_j2)
    m, e = mean.values.astype(float), se.fillna(0).values.astype(float)

    def ssqrt(v):
        return np.sign(v) * np.sqrt(np.abs(v))

    y = ssqrt(m)
    xs = np.asarray(x, dtype=float) * offset if xlog else np.asarray(x, dtype=float) + (offset - 1.0)
    ax.errorbar(xs, y, yerr=[y - ssqrt(m - e), ssqrt(m + e) - y], marker=marker, color=color, ms=6, capsize=3, lw=1.2,
                ls=ls, mfc=color, mew=1.0, label=label)
    return y
