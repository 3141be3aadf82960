"""The paper's figures from sweep directories (matplotlib, no pyplot, no display).

Every drawing function takes ``ax=None`` (or ``axes=None`` for a multi-panel figure)
and returns what it drew on; given ``None`` it makes its own figure. The figures:

* :func:`fig1` — J versus α, one curve per t_c (paper Fig. 1);
* :func:`fig2` — the bed at phase 0 and each grain's displacement after 10 periods,
  one panel per t_c (Fig. 2), one run (one seed) per panel;
* :func:`fig3` — the field J̃(r) on the cell grid, arrows ×4, averaged over seeds (Fig. 3);
* :func:`fig4` — (a) J and (b) σ versus t_c (Fig. 4);
* :func:`walls` — J and σ with lateral-wall dissipation factor 20 and 1 (claim 6 of
  docs/report.md, "The paper's claims");
* :func:`~vibrobed.viz.grids.models` and :func:`~vibrobed.viz.grids.overview` — J and σ per variant, and any
  other grid (in :mod:`vibrobed.viz.grids`).

Every figure shows the mean over seeds with error bars = standard error over seeds,
and the single seeds as faint points (docs/report.md, "Statistics"). :func:`plot_sweep` draws the
figure that fits a sweep directory and writes ``DIR/<figure>.png`` and ``.pdf``.

What the figures compute is in :mod:`vibrobed.analysis` (the sweeps, the mobile fractions, the
mean flux field, the σ = 1 crossing, the statistics over seeds); the shared drawing helpers are in
:mod:`vibrobed.viz.common`, the onset figures in :mod:`vibrobed.viz.onsets`.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from vibrobed.analysis.curves import log_crossing
from vibrobed.analysis.mobility import mobile_fractions, run_mobile_fractions
from vibrobed.analysis.stats import seed_stats, stat_of
from vibrobed.analysis.sweeps import SweepData, has_unbiased, load, mean_field
from vibrobed.runner.convection import roll_amplitude
from vibrobed.viz.common import (
    ax_or_new,
    axes_or_new,
    errorbar_with_seeds,
    figure_stamp,
    marker_for,
    params_text,
    plain_log,
    record_figure,
    sampling_text,
    save,
    set_title,
    unbiased_errorbar,
    unchanged_figure,
)
from vibrobed.viz.grids import models, overview
from vibrobed.viz.onsets import onsets_by_variant
from vibrobed.viz.wall_friction import wall_friction_map

FIGURES = ("fig1", "fig2", "fig3", "fig4", "walls", "models", "wall_friction")


# -- Fig. 1 -------------------------------------------------------------------------
def fig1(source, ax=None, var: str = "J"):
    """J versus α, one curve per t_c (paper Fig. 1); mean ± se over seeds, seeds faint. ``var="J2_u"``: the
    unbiased J_u of the seed mean of Ĵ² instead (:func:`vibrobed.viz.common.unbiased_errorbar`)."""
    data = load(source)
    ds = data.ds
    ax = ax_or_new(ax, (7.0, 5.0))
    da = ds[var]
    tcs = sorted(ds["contact_time"].values.tolist(), reverse=True) if "contact_time" in da.dims else [None]
    low = 0.0
    for i, tc in enumerate(tcs):
        one = da if tc is None else da.sel(contact_time=tc)
        label = "" if tc is None else f"t_c = {tc:g} cs"
        if var == "J2_u":
            one = one.dropna("alpha", how="all")
            y = unbiased_errorbar(ax, one["alpha"].values, one, marker=marker_for(tc or 0, i), color=f"C{i}",
                                  label=label, ls="-")
            low = min(low, float(np.nanmin(y)) if np.isfinite(y).any() else 0.0)
        else:
            errorbar_with_seeds(ax, one["alpha"].values, one, marker=marker_for(tc or 0, i), color=f"C{i}", label=label)
    ax.set_xlabel("α = A0 ω² / g")
    ax.set_ylabel({"J": "convection strength J (Eq. 8) [cells/sample]",
                   "J2_u": "unbiased J_u = sign(Ĵ²)·sqrt(‖Ĵ²‖) [cells/sample]"}.get(var, var))
    ax.set_ylim(bottom=low * 1.1 if low < 0 else 0)
    if var == "J2_u":
        ax.axhline(0.0, color="k", lw=0.8)
        ax.grid(alpha=0.3)
        ax.legend(title="J_u of the seed mean of Ĵ² (bars: its ± s.e.)", title_fontsize=7.5, fontsize=8.5)
        set_title(ax, "Fig. 1 without the noise floor: J_u versus α", data)
        return ax
    ax.grid(alpha=0.3)
    ax.legend(title="mean ± s.e. over seeds (faint: single seeds)", title_fontsize=7.5, fontsize=8.5)
    set_title(ax, "Fig. 1: convection strength J versus α", data)
    ax.text(0.99, 0.01, sampling_text(data), transform=ax.transAxes, ha="right", va="bottom", fontsize=7, color="0.4")
    return ax


def fig1_pair(source, axes=None):
    """Fig. 1 twice: (a) the paper's J, (b) the unbiased J_u, side by side."""
    data = load(source)
    axes = axes_or_new(axes, 2, (14.0, 5.2))
    fig1(data, axes[0])
    fig1(data, axes[1], var="J2_u")
    return axes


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
    ax = ax_or_new(ax, (5, 5))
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
    axes = axes_or_new(axes, len(points), _box_figsize(len(points), width, top), sharey=True)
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

    An arrow is ``magnify`` × J̃ cells long (the paper's ×4); the key shows ``ref`` cells/sample. The title
    gives J of the drawn field and its roll amplitude R (:func:`vibrobed.runner.convection.roll_amplitude`;
    R > 0: grains fall at the side walls and rise in the centre).
    ``top``: upper edge of the cell grid drawn [mm].
    """
    ax = ax_or_new(ax, (5, 5))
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
    R = roll_amplitude(np.stack([u, w]))
    ax.set_title(f"{label}\nJ of the mean field = {J:.3g} cells/sample; roll R = {R:.3g} "
                 f"({'down' if R > 0 else 'up'} at the side walls)", fontsize=8.5, loc="left")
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
    axes = axes_or_new(axes, len(points), _box_figsize(len(points), width, top + 2.5 * cell, 4.6, 1.9), sharey=True)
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
                 f"(one cell long = {1 / magnify:g} cells/sample)\n{params_text(data)}; {sampling_text(data)}", fontsize=9)
    return axes


# -- Fig. 4 -------------------------------------------------------------------------
def _vs_tc(ax, data: SweepData, var: str, color="C0", marker="o"):
    da = data.ds[var]
    errorbar_with_seeds(ax, da["contact_time"].values, da, marker=marker, color=color, label="mean ± s.e. over seeds")
    ax.set_xscale("log")
    plain_log(ax.xaxis)
    tcs = np.asarray(da["contact_time"].values, dtype=float)
    if len(tcs) <= 6:  # few points: label the grid values themselves
        ax.set_xticks(sorted(tcs), [f"{t:.3g}" for t in sorted(tcs)])
    ax.set_xlabel("contact time t_c [cs]")
    ax.grid(alpha=0.3, which="both")


def fig4_J(source, ax=None):
    """(a) J versus t_c, log x; with the unbiased J_u beside it where the runs have Ĵ²."""
    data = load(source)
    ax = ax_or_new(ax)
    _vs_tc(ax, data, "J")
    low = 0.0
    if has_unbiased(data.ds):
        da = data.ds["J2_u"]
        y = unbiased_errorbar(ax, da["contact_time"].values, da, marker="D", color="C2", xlog=True, offset=1.04,
                              label="unbiased J_u (seed mean of Ĵ² ± s.e.)")
        low = min(0.0, float(np.nanmin(y)) if np.isfinite(y).any() else 0.0)
        ax.axhline(0.0, color="k", lw=0.8)
    ax.set_ylim(bottom=low * 1.1 if low < 0 else 0)
    ax.set_ylabel("convection strength J, J_u [cells/sample]")
    ax.set_title("(a) J versus t_c", fontsize=9.5, loc="left")
    return ax


def fig4_sigma(source, ax=None):
    """(b) σ versus t_c, log x (log y when every σ is positive), with the line σ = 1."""
    data = load(source)
    ax = ax_or_new(ax)
    _vs_tc(ax, data, "sigma", color="C1", marker="s")
    vals = data.ds["sigma"].values
    vals = vals[np.isfinite(vals)]
    if len(vals) and (vals > 0).all():
        ax.set_yscale("log")
        plain_log(ax.yaxis)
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
    axes = axes_or_new(axes, 2, (11, 4.6))
    fig4_J(data, axes[0])
    mean, _, _ = seed_stats(data.ds["sigma"])
    for i, x in enumerate(log_crossing(mean["contact_time"].values, mean.values, 1.0, "down", ylog=True)):
        axes[0].axvline(x, color="0.5", ls=":", lw=1, label="σ crosses 1" if i == 0 else None)
    axes[0].legend(fontsize=8)
    fig4_sigma(data, axes[1])
    axes[0].figure.suptitle(f"Fig. 4: convection strength and detachment ratio versus contact time\n{params_text(data)}",
                            fontsize=9)
    return axes


# -- walls (claim 6) -------------------------------------------------------------------
def walls_panel(source, var: str = "J", ax=None):
    """``var`` versus t_c (categories) for each lateral-wall dissipation factor."""
    data = load(source)
    ax = ax_or_new(ax)
    da = data.ds[var]
    tcs = sorted(da["contact_time"].values.tolist(), reverse=True)
    wfs = sorted(da["wall_factor"].values.tolist(), reverse=True)
    for j, wf in enumerate(wfs):
        one = da.sel(wall_factor=wf).sel(contact_time=tcs)
        off = 1.0 + 0.12 * (j - (len(wfs) - 1) / 2)
        x = np.arange(len(tcs)) + 1.0
        errorbar_with_seeds(ax, x, one, marker="os^D"[j % 4], color=f"C{j + 2}", label=f"D̃/D = {wf:g}", offset=off, ls="none")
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
    axes = axes_or_new(axes, 2, (10, 4.5))
    walls_panel(data, "J", axes[0])
    axes[0].set_title("(a) J", fontsize=9.5, loc="left")
    walls_panel(data, "sigma", axes[1])
    axes[1].set_title("(b) σ", fontsize=9.5, loc="left")
    axes[0].figure.suptitle(f"Lateral-wall dissipation: D̃ = 20 D (paper) versus D̃ = D\n{params_text(data)}", fontsize=9)
    return axes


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


def plot_sweep(directory: str | Path, if_changed: bool = False) -> list[Path]:
    """Draw the figure that fits the sweep in ``directory``; writes ``DIR/<figure>.png`` and ``.pdf``.

    ``if_changed``: keep the figure that this version drew from the same ``sweep.nc`` (:func:`~vibrobed.viz.common.figure_stamp`),
    so that a study run again over finished sweeps draws nothing twice."""
    d = Path(directory)
    stamp = figure_stamp(d)
    if if_changed and (kept := unchanged_figure(d, stamp)):
        return kept
    data = load(d)
    name = figure_name(data)
    draw = {"fig1": fig1_pair if has_unbiased(data.ds) else fig1, "fig2": fig2, "fig3": fig3, "fig4": fig4, "walls": walls, "models": models,
            "onsets": onsets_by_variant, "sweep": overview, "wall_friction": wall_friction_map}[name]
    drawn = draw(data)
    ax0 = drawn[0] if isinstance(drawn, list) else drawn
    paths = save(ax0.figure, d / name)
    record_figure(d, stamp, paths)
    return paths
