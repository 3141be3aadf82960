"""The paper's figures from sweep directories (matplotlib, no pyplot, no display).

Every drawing function takes ``ax=None`` (or ``axes=None`` for a multi-panel figure)
and returns what it drew on; given ``None`` it makes its own figure. The figures:

* :func:`fig1` — J versus α, one curve per t_c (paper Fig. 1);
* :func:`fig2` — the bed at phase 0 and each grain's displacement after 10 periods,
  one panel per t_c (Fig. 2), one run (one seed) per panel;
* :func:`fig3` — the field J̃(r) on the cell grid, arrows ×4, averaged over seeds (Fig. 3);
* :func:`fig4` — (a) J and (b) σ versus t_c (Fig. 4);
* :func:`walls` — J and σ with lateral-wall dissipation factor 20 and 1 (SPEC §9.6).

Every figure shows the mean over seeds with error bars = standard error over seeds,
and the single seeds as faint points (SPEC §10). :func:`plot_sweep` draws the figure
that fits a sweep directory and writes ``DIR/<figure>.png`` and ``.pdf``.

The data helpers (:func:`mobile_fractions`, :func:`mean_field`, :func:`log_crossing`) are shared
with :mod:`vibrobed.reproduction.report`; the statistics over seeds are in :mod:`vibrobed.analysis.stats`.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from vibrobed.analysis.stats import Stat, seed_stats, stat_of  # noqa: F401  (Stat: re-exported, older code imports it from here)

FIGURES = ("fig1", "fig2", "fig3", "fig4", "walls", "models")
DPI = 150
# the paper's markers for the contact times of Fig. 1
TC_MARKERS = {0.141: "^", 0.1: "x", 0.0316: "o", 0.00316: "s"}
OTHER_MARKERS = ("D", "v", "P", "*", "<", ">", "h")
MOVE_THRESHOLD_D0 = 1.0  # a grain "moves" if displaced by more than this many d0 in the map window


# -- data helpers ---------------------------------------------------------------------
@dataclass
class SweepData:
    """A loaded sweep: dataset, spec (if known), runs directory (if known)."""

    ds: Any
    spec: Any = None
    runs: Path | None = None
    directory: Path | None = None

    @property
    def base(self) -> dict[str, Any]:
        """The full config of the sweep's base (grid fields at their defaults)."""
        return json.loads(self.ds.attrs.get("base_config", "{}"))

    @property
    def grid_dims(self) -> list[str]:
        """The swept fields (the dims of ``J`` other than ``seed``)."""
        return [d for d in self.ds["J"].dims if d != "seed"]

    @property
    def n_seeds(self) -> int:
        """The number of seeds of the sweep."""
        return int(self.ds.sizes.get("seed", 1))

    def run_dirs(self, **point) -> list[tuple[int, Path]]:
        """(seed, run directory) of the finished runs at ``point`` (a value per grid dim)."""
        if self.runs is None:
            raise ValueError("this figure needs the runs: pass the sweep directory, not a dataset")
        sel = self.ds.sel(point)
        out = []
        for s in sel["seed"].values:
            one = sel.sel(seed=s)
            if str(one["status"].values) == "ok":
                out.append((int(s), self.runs / str(one["run_key"].values)))
        return out


def load(source) -> SweepData:
    """A sweep directory (str/Path), a :class:`SweepData`, or an xarray Dataset."""
    if isinstance(source, SweepData):
        return source
    if isinstance(source, str | Path):
        from vibrobed.study.sweep import load_spec, load_sweep, runs_dir_of

        d = Path(source)
        return SweepData(load_sweep(d), load_spec(d), runs_dir_of(d), d)
    return SweepData(source)


def mobile_fractions(start, displacement, diameter: float, width: float, threshold: float = MOVE_THRESHOLD_D0) -> dict[str, float]:
    """Fractions of grains displaced by more than ``threshold`` × d0, by region of the bed.

    Regions (by the grains' heights at the start of the map): ``all``; ``lower`` and
    ``upper`` halves (split at the median height, so each holds half the grains);
    ``top`` = the top layer, i.e. the round(L / d0) highest grains; ``below_top`` = all
    the others.
    """
    start = np.asarray(start, dtype=float)
    disp = np.asarray(displacement, dtype=float)
    moved = np.hypot(disp[:, 0], disp[:, 1]) > threshold * diameter
    order = np.argsort(start[:, 1], kind="stable")
    n = len(order)
    n_top = min(n, max(1, round(width / diameter)))
    lower, upper = order[: n // 2], order[n // 2:]
    top, below = order[n - n_top:], order[: n - n_top]

    def frac(idx):
        return float(moved[idx].mean()) if len(idx) else math.nan

    return {"all": frac(order), "lower": frac(lower), "upper": frac(upper), "top": frac(top), "below_top": frac(below)}


def run_mobile_fractions(run_dir: Path, threshold: float = MOVE_THRESHOLD_D0) -> dict[str, float] | None:
    """:func:`mobile_fractions` of a stored run (None if it holds no displacement map)."""
    from vibrobed.runner.results import Result

    res = Result.load(run_dir)
    ds = res.dataset
    if "map_displacement" not in ds:
        return None
    cfg = res.config
    return mobile_fractions(ds["map_start"].values, ds["map_displacement"].values, cfg.diameter, cfg.box_width, threshold)


def mean_field(run_dirs: list[Path]):
    """The flux field J̃ averaged over runs (cells a run never reached count as zero)."""
    import xarray as xr

    from vibrobed.runner.results import Result

    fields = [Result.load(d).dataset["flux"] for d in run_dirs]
    if not fields:
        return None
    stacked = xr.concat(fields, dim="run", join="outer", fill_value=0.0)
    return stacked.mean("run")


def log_crossing(x, y, level: float = 1.0, direction: str = "down", ylog: bool = False) -> list[float]:
    """Where ``y`` crosses ``level`` as ``x`` grows, interpolated linearly in log x.

    ``direction`` "down": from above to below; "up": the reverse. ``ylog``: interpolate
    log y instead of y where both neighbours are positive (a straight segment on a
    log-log plot). NaN points are skipped.
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    keep = np.isfinite(x) & np.isfinite(y) & (x > 0)
    x, y = x[keep], y[keep]
    order = np.argsort(x)
    lx, y = np.log10(x[order]), y[order]
    out = []
    for i in range(len(lx) - 1):
        a, b = y[i] - level, y[i + 1] - level
        if (direction == "down" and a > 0 >= b) or (direction == "up" and a < 0 <= b):
            if ylog and y[i] > 0 and y[i + 1] > 0 and level > 0:
                a, b = math.log10(y[i] / level), math.log10(y[i + 1] / level)
            t = a / (a - b) if a != b else 0.0
            out.append(float(10 ** (lx[i] + t * (lx[i + 1] - lx[i]))))
    return out


# -- figure plumbing ----------------------------------------------------------------
def new_figure(figsize=(6.4, 4.8)):
    """A matplotlib Figure that needs no pyplot and no display (renders with Agg)."""
    from matplotlib.figure import Figure

    return Figure(figsize=figsize, layout="constrained")


def _ax(ax, figsize=(6.4, 4.8)):
    return new_figure(figsize).add_subplot() if ax is None else ax


def _axes(axes, n: int, figsize, **kw) -> list:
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


def _sampling_text(data: SweepData) -> str:
    b = data.base
    k = b.get("flux_samples_per_period", 1)
    dt = "Δt = T" if k == 1 else f"Δt = T/{k}"
    return f"sample {dt}, {b.get('flux_frame', 'container')}-frame cells of {b.get('cell_size', 1.0):g} d0"


def _marker(tc: float, i: int) -> str:
    for k, m in TC_MARKERS.items():
        if math.isclose(tc, k, rel_tol=1e-3):
            return m
    return OTHER_MARKERS[i % len(OTHER_MARKERS)]


def _errorbar_with_seeds(ax, x, da, *, marker, color, label, xlog=False, offset=1.0, ls="-"):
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


def _title(ax, title: str, data: SweepData, skip=()):
    ax.set_title(f"{title}\n{params_text(data, skip)}", fontsize=8.5, loc="left")


# -- Fig. 1 -------------------------------------------------------------------------
def fig1(source, ax=None, var: str = "J"):
    """J versus α, one curve per t_c (paper Fig. 1); mean ± se over seeds, seeds faint."""
    data = load(source)
    ds = data.ds
    ax = _ax(ax, (7.0, 5.0))
    da = ds[var]
    tcs = sorted(ds["contact_time"].values.tolist(), reverse=True) if "contact_time" in da.dims else [None]
    for i, tc in enumerate(tcs):
        one = da if tc is None else da.sel(contact_time=tc)
        label = "" if tc is None else f"t_c = {tc:g} cs"
        _errorbar_with_seeds(ax, one["alpha"].values, one, marker=_marker(tc or 0, i), color=f"C{i}", label=label)
    ax.set_xlabel("α = A0 ω² / g")
    ax.set_ylabel("convection strength J (Eq. 8) [cells/sample]" if var == "J" else var)
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend(title="mean ± s.e. over seeds (faint: single seeds)", title_fontsize=7.5, fontsize=8.5)
    _title(ax, "Fig. 1: convection strength J versus α", data)
    ax.text(0.99, 0.01, _sampling_text(data), transform=ax.transAxes, ha="right", va="bottom", fontsize=7, color="0.4")
    return ax


# -- Fig. 2 -------------------------------------------------------------------------
def _draw_box(ax, width: float, top: float) -> None:
    ax.plot([0, 0, width, width], [top, 0, 0, top], color="k", lw=2.0, solid_joinstyle="miter", zorder=3)


def _map_top(res) -> float:
    ds = res.dataset
    z = ds["map_start"].values[:, 1]
    if "map_displacement" in ds:
        z = np.maximum(z, z + ds["map_displacement"].values[:, 1])
    return float(z.max()) + res.config.diameter


def displacement_map(run, ax=None, label: str = "", top: float | None = None):
    """One run (a run directory or a Result): grains at phase 0 as circles of diameter d0,
    and arrows of their displacements over the map window (true length, ``angles='xy'``).

    ``top``: upper edge of the panel [mm] (default: just above the highest grain or arrow tip).
    """
    from matplotlib.collections import PatchCollection
    from matplotlib.patches import Circle

    from vibrobed.runner.results import Result

    res = run if isinstance(run, Result) else Result.load(run)
    cfg = res.config
    ds = res.dataset
    ax = _ax(ax, (5, 5))
    d0, width = cfg.diameter, cfg.box_width
    ax.set_title(f"{label}t_c = {cfg.contact_time:g} cs", fontsize=9, loc="left")
    if "map_displacement" not in ds:
        ax.text(0.5, 0.5, f"no displacement map\n(periods < {cfg.displacement_periods})", transform=ax.transAxes,
                ha="center", va="center")
        return ax
    start = ds["map_start"].values
    disp = ds["map_displacement"].values
    circles = PatchCollection([Circle((x, z), d0 / 2) for x, z in start], facecolor="0.93", edgecolor="0.35", lw=0.6)
    ax.add_collection(circles)
    ax.quiver(start[:, 0], start[:, 1], disp[:, 0], disp[:, 1], angles="xy", scale_units="xy", scale=1,
              color="C3", width=0.006, headwidth=3.5, headlength=4, zorder=4)
    top = _map_top(res) if top is None else top
    _draw_box(ax, width, top)
    ax.set_xlim(-0.06 * width, 1.06 * width)
    ax.set_ylim(-0.5, top)
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("z [mm] (container frame)")
    f = mobile_fractions(start, disp, d0, width)
    ax.set_title(ax.get_title(loc="left") + f"\nmoved > d0, seed {cfg.seed}: lower half {f['lower']:.0%}, "
                 f"upper {f['upper']:.0%}, top layer {f['top']:.0%}", fontsize=8, loc="left")
    return ax


def _points(data: SweepData) -> list[dict[str, Any]]:
    """Every grid point of the sweep (one dict per combination of the grid dims), t_c descending."""
    import itertools

    dims = data.grid_dims
    vals = [data.ds[d].values.tolist() for d in dims]
    if "contact_time" in dims:
        i = dims.index("contact_time")
        vals[i] = sorted(vals[i], reverse=True)
    return [dict(zip(dims, combo)) for combo in itertools.product(*vals)]


def _panel_label(i: int) -> str:
    return f"({'abcdefghijklmnopqrstuvwxyz'[i % 26]}) "


def _box_figsize(n: int, width: float, top: float, panel_width: float = 4.3, extra: float = 1.5):
    """Figure size for ``n`` equal-aspect panels of a box ``width`` × ``top`` [mm]."""
    h = panel_width * (top + 0.5) / (1.12 * width)
    return (panel_width * n + 0.6, min(h + extra, 12.0))


def _extra_text(pt: dict) -> str:
    return ", ".join(f"{k} = {v:g}" for k, v in pt.items() if k != "contact_time")


def fig2(source, axes=None, seed: int | None = None):
    """Displacement maps after the map window (10 periods), one panel per grid point (t_c).

    ``seed``: which run to show (default: the first finished seed of each point); the
    text box gives that run's fraction of grains that moved more than d0.
    """
    from vibrobed.runner.results import Result

    data = load(source)
    points = _points(data)
    shown = []
    for pt in points:
        runs = [r for r in data.run_dirs(**pt) if seed is None or r[0] == seed]
        shown.append(Result.load(runs[0][1]) if runs else None)
    tops = [_map_top(r) for r in shown if r is not None and "map_start" in r.dataset]
    b = data.base
    width = b.get("width", 13.0) * b.get("diameter", 2.0)
    top = max(tops) if tops else width
    axes = _axes(axes, len(points), _box_figsize(len(points), width, top), sharey=True)
    for i, (ax, pt, res) in enumerate(zip(axes, points, shown)):
        extra = _extra_text(pt)
        label = _panel_label(i) + (extra + ", " if extra else "")
        if res is None:
            ax.text(0.5, 0.5, "no finished run", transform=ax.transAxes, ha="center")
            ax.set_title(label + ", ".join(f"{k} = {v:g}" for k, v in pt.items()), fontsize=9)
            continue
        displacement_map(res, ax=ax, label=label, top=top)
        fr = [f for f in (run_mobile_fractions(d) for _, d in data.run_dirs(**pt)) if f is not None]
        if len(fr) > 1:
            sts = {k: stat_of([f[k] for f in fr]) for k in ("lower", "upper", "top")}
            txt = ", ".join(f"{k} {s.mean:.0%}±{s.se:.0%}" for k, s in sts.items())
            ax.set_title(ax.get_title(loc="left") + f"\n{len(fr)} seeds, mean ± s.e.: {txt}", fontsize=8, loc="left")
        if i:
            ax.set_ylabel("")
    fig = axes[0].figure
    dp = b.get("displacement_periods", 10)
    fig.suptitle(f"Fig. 2: grains at phase 0 (circles, true size) and their displacements after {dp} periods "
                 f"(arrows, true length), one run per panel\n{params_text(data)}", fontsize=9)
    return axes


# -- Fig. 3 -------------------------------------------------------------------------
def _field_top(field, cell_size: float) -> float:
    mag = np.hypot(field.sel(component="x").values, field.sel(component="z").values)
    cz = np.broadcast_to(field["cell_z"].values[None, :], mag.shape)
    return float(cz[mag > 0].max()) + cell_size / 2 if (mag > 0).any() else 4 * cell_size


def flux_field(field, ax=None, *, cell_size: float, width: float, magnify: float = 4.0, ref: float = 0.25,
               label: str = "", top: float | None = None):
    """The field J̃(r) [cells/sample] as arrows centred on the cell centres, drawn ``magnify`` times longer.

    An arrow is ``magnify`` × J̃ cells long (the paper's ×4); the key shows ``ref`` cells/sample.
    ``top``: upper edge of the cell grid drawn [mm].
    """
    ax = _ax(ax, (5, 5))
    u = field.sel(component="x").transpose("cell_x", "cell_z").values
    w = field.sel(component="z").transpose("cell_x", "cell_z").values
    cx, cz = np.meshgrid(field["cell_x"].values, field["cell_z"].values, indexing="ij")
    nonzero = np.hypot(u, w) > 0
    grid_top = _field_top(field, cell_size) if top is None else top
    grid_top = cell_size * math.ceil(grid_top / cell_size - 1e-9)
    for x in np.arange(0, width + 1e-9, cell_size):
        ax.plot([x, x], [0, grid_top], color="0.88", lw=0.5, zorder=0)
    for z in np.arange(0, grid_top + 1e-9, cell_size):
        ax.plot([0, width], [z, z], color="0.88", lw=0.5, zorder=0)
    q = ax.quiver(cx[nonzero], cz[nonzero], u[nonzero], w[nonzero], angles="xy", scale_units="xy", pivot="middle",
                  scale=1.0 / (magnify * cell_size), color="C0", width=0.007, headwidth=3.5, headlength=4, zorder=3)
    panel_top = grid_top + 2.5 * cell_size  # room for the key
    _draw_box(ax, width, panel_top)
    ax.quiverkey(q, 0.22, 1 - 1.1 * cell_size / (panel_top + 0.5), ref, f"{ref:g} cells/sample (×{magnify:g})", labelpos="E",
                 coordinates="axes", fontproperties={"size": 7.5})
    ax.set_xlim(-0.06 * width, 1.06 * width)
    ax.set_ylim(-0.5, panel_top)
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("z [mm] (container frame)")
    J = float(np.sqrt(np.sum(u**2 + w**2)))
    ax.set_title(f"{label}\nJ of the mean field = {J:.3g} cells/sample", fontsize=8.5, loc="left")
    return ax


def fig3(source, axes=None, magnify: float = 4.0):
    """The field J̃(r) averaged over seeds, one panel per grid point (t_c), arrows ×``magnify``."""
    data = load(source)
    points = _points(data)
    b = data.base
    cell = b.get("cell_size", 1.0) * b.get("diameter", 2.0)
    width = b.get("width", 13.0) * b.get("diameter", 2.0)
    fields, runs_of = [], []
    for pt in points:
        runs = data.run_dirs(**pt)
        runs_of.append(runs)
        fields.append(mean_field([d for _, d in runs]))
    tops = [_field_top(f, cell) for f in fields if f is not None]
    top = max(tops) if tops else 4 * cell
    axes = _axes(axes, len(points), _box_figsize(len(points), width, top + 2.5 * cell, 4.6, 1.9), sharey=True)
    for i, (ax, pt, field, runs) in enumerate(zip(axes, points, fields, runs_of)):
        J = stat_of(data.ds["J"].sel(pt).values)
        tc = f"t_c = {pt['contact_time']:g} cs" if "contact_time" in pt else ""
        label = _panel_label(i) + ", ".join(t for t in (tc, _extra_text(pt)) if t)
        if field is None:
            ax.text(0.5, 0.5, "no finished run", transform=ax.transAxes, ha="center")
            ax.set_title(label, fontsize=9)
            continue
        label += f"\nmean of {len(runs)} seeds; J = {J.text()} (mean ± s.e. of the runs' J)"
        flux_field(field, ax=ax, cell_size=cell, width=width, magnify=magnify, label=label, top=top)
        if i:
            ax.set_ylabel("")
    fig = axes[0].figure
    fig.suptitle(f"Fig. 3: flux field J̃(r) (Eq. 7) averaged over seeds; arrows drawn ×{magnify:g} "
                 f"(one cell long = {1 / magnify:g} cells/sample)\n{params_text(data)}; {_sampling_text(data)}", fontsize=9)
    return axes


# -- Fig. 4 -------------------------------------------------------------------------
def _plain_log(axis) -> None:
    """Log-axis tick labels as plain numbers (0.01, 0.1) instead of powers of ten."""
    from matplotlib.ticker import FuncFormatter, NullFormatter

    axis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    axis.set_minor_formatter(NullFormatter())


def _vs_tc(ax, data: SweepData, var: str, color="C0", marker="o"):
    da = data.ds[var]
    _errorbar_with_seeds(ax, da["contact_time"].values, da, marker=marker, color=color, label="mean ± s.e. over seeds")
    ax.set_xscale("log")
    _plain_log(ax.xaxis)
    tcs = np.asarray(da["contact_time"].values, dtype=float)
    if len(tcs) <= 6:  # few points: label the grid values themselves
        ax.set_xticks(sorted(tcs), [f"{t:.3g}" for t in sorted(tcs)])
    ax.set_xlabel("contact time t_c [cs]")
    ax.grid(alpha=0.3, which="both")


def fig4_J(source, ax=None):
    """(a) J versus t_c, log x."""
    data = load(source)
    ax = _ax(ax)
    _vs_tc(ax, data, "J")
    ax.set_ylim(bottom=0)
    ax.set_ylabel("convection strength J [cells/sample]")
    ax.set_title("(a) J versus t_c", fontsize=9.5, loc="left")
    return ax


def fig4_sigma(source, ax=None):
    """(b) σ versus t_c, log x (log y when every σ is positive), with the line σ = 1."""
    data = load(source)
    ax = _ax(ax)
    _vs_tc(ax, data, "sigma", color="C1", marker="s")
    vals = data.ds["sigma"].values
    vals = vals[np.isfinite(vals)]
    if len(vals) and (vals > 0).all():
        ax.set_yscale("log")
        _plain_log(ax.yaxis)
        lo, hi = ax.get_ylim()
        ax.set_ylim(min(lo, 0.5), max(hi, 2.0))
    ax.axhline(1.0, color="k", ls="--", lw=1, label="σ = 1")
    mean, _, _ = seed_stats(data.ds["sigma"])
    for i, x in enumerate(log_crossing(mean["contact_time"].values, mean.values, 1.0, "down", ylog=True)):
        ax.axvline(x, color="0.5", ls=":", lw=1, label=f"σ crosses 1 at t_c ≈ {x:.3g} cs" if i == 0 else None)
    ax.set_ylabel("detachment ratio σ (Eq. 10)")
    ax.set_title("(b) σ versus t_c", fontsize=9.5, loc="left")
    ax.legend(fontsize=8)
    return ax


def fig4(source, axes=None):
    """Fig. 4: (a) J and (b) σ versus t_c at fixed α."""
    data = load(source)
    axes = _axes(axes, 2, (11, 4.6))
    fig4_J(data, axes[0])
    mean, _, _ = seed_stats(data.ds["sigma"])
    for i, x in enumerate(log_crossing(mean["contact_time"].values, mean.values, 1.0, "down", ylog=True)):
        axes[0].axvline(x, color="0.5", ls=":", lw=1, label="σ crosses 1" if i == 0 else None)
    axes[0].legend(fontsize=8)
    fig4_sigma(data, axes[1])
    axes[0].figure.suptitle(f"Fig. 4: convection strength and detachment ratio versus contact time\n{params_text(data)}",
                            fontsize=9)
    return axes


# -- walls (SPEC §9.6) ----------------------------------------------------------------
def walls_panel(source, var: str = "J", ax=None):
    """``var`` versus t_c (categories) for each lateral-wall dissipation factor."""
    data = load(source)
    ax = _ax(ax)
    da = data.ds[var]
    tcs = sorted(da["contact_time"].values.tolist(), reverse=True)
    wfs = sorted(da["wall_factor"].values.tolist(), reverse=True)
    for j, wf in enumerate(wfs):
        one = da.sel(wall_factor=wf).sel(contact_time=tcs)
        off = 1.0 + 0.12 * (j - (len(wfs) - 1) / 2)
        x = np.arange(len(tcs)) + 1.0
        _errorbar_with_seeds(ax, x, one, marker="os^D"[j % 4], color=f"C{j + 2}", label=f"D̃/D = {wf:g}", offset=off, ls="none")
    ax.set_xticks(np.arange(len(tcs)) + 1.0, [f"t_c = {t:g} cs" for t in tcs])
    ax.set_xlim(0.5, len(tcs) + 0.5)
    if var == "sigma":
        ax.axhline(1.0, color="k", ls="--", lw=1)
        ax.set_ylabel("detachment ratio σ")
    else:
        ax.set_ylim(bottom=0)
        ax.set_ylabel("convection strength J [cells/sample]")
    ax.grid(alpha=0.3, axis="y")
    ax.legend(title="lateral walls (mean ± s.e.)", fontsize=8, title_fontsize=8)
    return ax


def walls(source, axes=None):
    """J and σ with the paper's lateral-wall dissipation (D̃ = 20 D) and with D̃ = D."""
    data = load(source)
    axes = _axes(axes, 2, (10, 4.5))
    walls_panel(data, "J", axes[0])
    axes[0].set_title("(a) J", fontsize=9.5, loc="left")
    walls_panel(data, "sigma", axes[1])
    axes[1].set_title("(b) σ", fontsize=9.5, loc="left")
    axes[0].figure.suptitle(f"Lateral-wall dissipation: D̃ = 20 D (paper) versus D̃ = D\n{params_text(data)}", fontsize=9)
    return axes


# -- any other grid -----------------------------------------------------------------
def overview(source, ax=None, var: str = "J"):
    """``var`` versus the first grid dim, one curve per value of the second (others at their first value)."""
    data = load(source)
    ax = _ax(ax)
    dims = data.grid_dims
    da = data.ds[var]
    if not dims:
        _errorbar_with_seeds(ax, [0.0], da.expand_dims(point=[0]), marker="o", color="C0", label=var)
        return ax
    da = da.isel({d: 0 for d in dims[2:]})
    xdim = dims[0]
    xs = np.asarray(da[xdim].values, dtype=float)
    curves = da[dims[1]].values.tolist() if len(dims) > 1 else [None]
    for i, c in enumerate(curves):
        one = da if c is None else da.sel({dims[1]: c})
        _errorbar_with_seeds(ax, xs, one, marker=OTHER_MARKERS[i % len(OTHER_MARKERS)], color=f"C{i}",
                             label="" if c is None else f"{dims[1]} = {c:g}")
    if len(xs) > 2 and (xs > 0).all() and xs.max() / xs.min() > 20:
        ax.set_xscale("log")
    ax.set_xlabel(xdim)
    ax.set_ylabel(var)
    ax.grid(alpha=0.3)
    if len(curves) > 1:
        ax.legend(fontsize=8)
    _title(ax, f"{var} over the sweep (mean ± s.e. over seeds)", data)
    return ax


def models(source, axes=None):
    """The experiment ``models``: J and σ versus t_c at α = 2, one line per contact model."""
    data = load(source)
    axes = _axes(axes, 2, (11.0, 4.3))
    ds = data.ds
    for i, label in enumerate(ds["variant"].values.tolist()):
        sub = ds.sel(variant=label)
        for ax, var in zip(axes, ("J", "sigma")):
            _errorbar_with_seeds(ax, sub["contact_time"].values, sub[var], marker="osD^v"[i % 5], color=f"C{i}",
                                 label=label, xlog=True, offset=1.0 + 0.03 * (i - 2))
    tcs = sorted(float(t) for t in ds["contact_time"].values)
    for ax, lab in zip(axes, ("convection strength J [cells/sample]", "detachment ratio σ")):
        ax.set_xscale("log")
        _plain_log(ax.xaxis)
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


def onsets_by_variant(source, ax=None, min_rise_fraction: float = 0.05):
    """α_c(t_c) with 90 % bootstrap intervals, one curve per variant of a (variant, contact_time, alpha) sweep;
    the threshold is min_rise_fraction × the largest mean J of the whole sweep (the report's rule)."""
    from vibrobed.analysis.onsets import onset_table

    data = load(source)
    ax = _ax(ax)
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
    _plain_log(ax.xaxis)
    ax.set_xlabel("contact time t_c [cs]")
    tcs = sorted(float(t) for t in ds["contact_time"].values)
    if len(tcs) <= 6:
        ax.set_xticks(tcs, [f"{t:.3g}" for t in tcs])
    ax.set_ylabel("onset α_c (90 % bootstrap interval)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, which="both")
    ax.set_title("Onset of convection per preparation", fontsize=9.5, loc="left")
    return ax


def figure_name(data: SweepData) -> str:
    """The figure that fits a sweep: its spec's ``figure``, else guessed from the grid's dims."""
    if data.spec is not None and data.spec.figure in FIGURES:
        return data.spec.figure
    dims = set(data.grid_dims)
    if dims == {"variant", "contact_time", "alpha"}:
        return "onsets"
    if dims == {"variant", "contact_time"}:
        return "models"
    if dims == {"contact_time", "alpha"}:
        return "fig1"
    if dims == {"contact_time", "wall_factor"}:
        return "walls"
    if dims == {"contact_time"}:
        return "fig4"
    return "sweep"


def plot_sweep(directory: str | Path) -> list[Path]:
    """Draw the figure that fits the sweep in ``directory``; writes ``DIR/<figure>.png`` and ``.pdf``."""
    d = Path(directory)
    data = load(d)
    name = figure_name(data)
    draw = {"fig1": fig1, "fig2": fig2, "fig3": fig3, "fig4": fig4, "walls": walls, "models": models,
            "onsets": onsets_by_variant, "sweep": overview}[name]
    drawn = draw(data)
    ax0 = drawn[0] if isinstance(drawn, list) else drawn
    return save(ax0.figure, d / name)
