"""Figures: each renders from a tiny sweep, draws what it says (arrows, scales, axes), and the data helpers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vibrobed.analysis import curves, mobility, stats, sweeps
from vibrobed.reproduction.pipeline import tiny_specs
from vibrobed.runner.results import Result
from vibrobed.study.sweep import SweepSpec, load_sweep, run_sweep
from vibrobed.viz import common
from vibrobed.viz import figures as plots

# every test that shares the tiny reproduction in the session's tiny_paper directory runs on one xdist
# worker (--dist loadgroup), so the reproduction is made once, not once per worker
pytestmark = pytest.mark.xdist_group("tiny_paper")

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    """The five experiments shrunk to seconds, in one directory shared by the test modules (runs are reused)."""
    out = tmp_path_factory.getbasetemp() / "tiny_paper"
    for name, spec in tiny_specs().items():
        run_sweep(spec, out / name, runs_dir=out / "runs", progress=False, workers=1)
    return out


@pytest.mark.parametrize("name", [f for f in plots.FIGURES if f in tiny_specs()])
def test_each_figure_renders_png_and_pdf(tiny, name):
    # the wall-friction map renders from a synthetic sweep (tests/unit/test_wall_friction_report.py)
    paths = plots.plot_sweep(tiny / name)
    assert [p.name for p in paths] == [f"{name}.png", f"{name}.pdf"]
    png, pdf = paths
    assert png.read_bytes()[:8] == PNG_MAGIC and png.stat().st_size > 10_000
    assert pdf.read_bytes()[:5] == b"%PDF-" and pdf.stat().st_size > 5_000


def test_a_figure_is_redrawn_only_when_its_sweep_or_the_version_changed(tiny, tmp_path, monkeypatch):
    import shutil

    d = tmp_path / "fig3"
    shutil.copytree(tiny / "fig3", d)
    (tmp_path / "runs").symlink_to(tiny / "runs")  # the figure reads its runs beside the sweep
    for f in ("fig3.png", "fig3.pdf", common.FIGURE_STAMP):
        (d / f).unlink(missing_ok=True)
    first = plots.plot_sweep(d, if_changed=True)  # no figure yet: drawn
    stamp = {p.name: p.stat().st_mtime_ns for p in first}
    assert plots.plot_sweep(d, if_changed=True) == first and {p.name: p.stat().st_mtime_ns for p in first} == stamp
    ds = load_sweep(d)  # the same sweep with one J changed: a new hash, so drawn again
    ds["J"][(0,) * ds["J"].ndim] = ds["J"][(0,) * ds["J"].ndim] + 1.0
    ds.load().to_netcdf(d / "sweep.nc")
    plots.plot_sweep(d, if_changed=True)
    again = {p.name: p.stat().st_mtime_ns for p in first}
    assert all(again[k] > stamp[k] for k in stamp)
    monkeypatch.setattr(common, "__version__", "0.0.0")  # another version: drawn again
    plots.plot_sweep(d, if_changed=True)
    assert all(p.stat().st_mtime_ns > again[p.name] for p in first)
    (d / "fig3.pdf").unlink()  # a file gone: drawn again
    assert [p.name for p in plots.plot_sweep(d, if_changed=True)] == ["fig3.png", "fig3.pdf"] and (d / "fig3.pdf").exists()


def test_fig1_one_curve_per_tc_with_seed_means(tiny):
    ds = load_sweep(tiny / "fig1")
    ax = plots.fig1(tiny / "fig1")
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels == [f"t_c = {tc:g} cs" for tc in sorted(ds["contact_time"].values, reverse=True)]
    assert len(ax.containers) == ds.sizes["contact_time"]  # one errorbar container per t_c
    # the first curve is the seed mean at the largest t_c, its error bars the standard error over seeds
    tc = float(ds["contact_time"].max())
    J = ds["J"].sel(contact_time=tc).values
    line, _, (bars,) = ax.containers[0]
    np.testing.assert_allclose(line.get_ydata(), J.mean(axis=-1))
    half = np.array([abs(seg[1, 1] - seg[0, 1]) / 2 for seg in bars.get_segments()])
    np.testing.assert_allclose(half, J.std(axis=-1, ddof=1) / math.sqrt(J.shape[-1]), rtol=1e-9)
    assert "N = 20" in ax.get_title(loc="left") and "3 seeds" in ax.get_title(loc="left")
    assert "α" in ax.get_xlabel() and "cells/sample" in ax.get_ylabel()


def test_displacement_map_draws_true_diameter_circles_and_true_length_arrows(tiny):
    ds = load_sweep(tiny / "fig2")
    key = str(ds["run_key"].isel(contact_time=0, seed=0).values)
    res = Result.load(tiny / "runs" / key)
    ax = plots.displacement_map(res)
    from matplotlib.collections import PatchCollection
    from matplotlib.quiver import Quiver

    (q,) = [c for c in ax.collections if isinstance(c, Quiver)]
    assert q.scale == 1 and q.scale_units == "xy" and q.angles == "xy"
    np.testing.assert_allclose(np.c_[q.U, q.V], res.dataset["map_displacement"].values)
    np.testing.assert_allclose(q.XY, res.dataset["map_start"].values)
    (circles,) = [c for c in ax.collections if isinstance(c, PatchCollection)]
    assert len(circles.get_paths()) == res.config.n_grains
    assert ax.get_aspect() == 1.0
    walls = [line for line in ax.lines if len(line.get_xdata()) == 4]
    assert walls and max(walls[0].get_xdata()) == pytest.approx(res.config.box_width)


def test_fig3_is_the_seed_mean_field_drawn_four_times_longer(tiny):
    ds = load_sweep(tiny / "fig3")
    keys = ds["run_key"].isel(contact_time=0).values
    runs = [tiny / "runs" / str(k) for k in keys]
    mean = sweeps.mean_field(runs)
    fields = [Result.load(r).dataset["flux"] for r in runs]
    # cells a run never reached count as zero
    nz = max(f.sizes["cell_z"] for f in fields)
    manual = np.mean([np.pad(f.values, ((0, 0), (0, 0), (0, nz - f.sizes["cell_z"]))) for f in fields], axis=0)
    np.testing.assert_allclose(mean.transpose("component", "cell_x", "cell_z").values, manual)
    cell = 2.0
    ax = plots.flux_field(mean, cell_size=cell, width=10.0)
    from matplotlib.quiver import Quiver, QuiverKey

    (q,) = [c for c in ax.collections if isinstance(c, Quiver)]
    assert q.scale == pytest.approx(1 / (4 * cell))  # an arrow of J̃ = 0.25 cells/sample is one cell long
    assert q.scale_units == "xy" and q.angles == "xy"
    (key,) = [a for a in ax.artists if isinstance(a, QuiverKey)]
    assert key.U == 0.25 and "0.25 cells/sample" in key.text.get_text()


def test_fig4_log_tc_axis_and_sigma_one_line(tiny):
    a, b = plots.fig4(tiny / "fig4")
    assert a.get_xscale() == "log" and b.get_xscale() == "log"
    assert any(np.allclose(line.get_ydata(), 1.0) for line in b.lines)
    assert "t_c" in a.get_xlabel() and "[cs]" in a.get_xlabel()


def test_walls_compares_both_wall_factors(tiny):
    a, _ = plots.walls(tiny / "walls")
    labels = [t.get_text() for t in a.get_legend().get_texts()]
    assert labels == ["D̃/D = 20", "D̃/D = 1"]
    assert [t.get_text() for t in a.get_xticklabels()] == ["t_c = 0.222 cs", "t_c = 0.1 cs"]


def test_plot_sweep_guesses_the_figure_from_the_grid(tiny):
    base = tiny_specs()["fig4"].base
    cases = {
        "fig4": SweepSpec("a", base, {"contact_time": [0.1, 0.222]}, (0, 1, 2)),
        "walls": SweepSpec("b", base, {"wall_factor": [20.0, 1.0], "contact_time": [0.222]}, (0, 1, 2)),
        "sweep": SweepSpec("c", {**{k: v for k, v in base.items() if k != "alpha"}, "contact_time": 0.222},
                           {"alpha": [1.0, 2.0]}, (0,)),
    }
    # a grid whose first dim is labels (variants), as the experiment wall-friction-event: drawn against alpha
    labelled = SweepSpec("e", {**{k: v for k, v in base.items() if k != "alpha"}, "contact_time": 0.222},
                         {"alpha": [1.0, 2.0]}, (0,), variants={"eps 0.9": {}, "eps 0.8": {"restitution": 0.8}})
    computed = []
    for expected, spec in cases.items():
        d = tiny / f"guess_{spec.name}"
        run_sweep(spec, d, runs_dir=tiny / "runs", progress=False, on_point=lambda c, s: computed.append(c))
        assert computed == []  # every point is already in the shared runs
        png, _ = plots.plot_sweep(d)
        assert png.name == f"{expected}.png" and png.stat().st_size > 10_000
    d = tiny / "guess_e"
    run_sweep(labelled, d, runs_dir=tiny / "runs", progress=False)
    png, _ = plots.plot_sweep(d)
    assert png.name == "sweep.png" and png.stat().st_size > 10_000
    ax = plots.overview(d)
    assert ax.get_xlabel() == "alpha" and [t.get_text() for t in ax.get_legend().get_texts()] == [
        "variant = eps 0.9", "variant = eps 0.8"]


def test_mobile_fractions_by_region():
    # a 4 × 4 bed of d0 = 2 in a box of 4 d0: rows at z = 1, 3, 5, 7; only the top row and one grain below move
    start = np.array([[1 + 2 * i, 1 + 2 * j] for j in range(4) for i in range(4)], dtype=float)
    disp = np.zeros_like(start)
    disp[start[:, 1] == 7] = [2.5, 0.0]  # > 1 d0
    disp[0] = [0.0, 1.9]  # < 1 d0: does not count
    disp[5] = [-3.0, 0.0]  # second row
    f = mobility.mobile_fractions(start, disp, diameter=2.0, width=8.0)
    assert f["top"] == 1.0 and f["all"] == 5 / 16
    assert f["lower"] == 1 / 8 and f["upper"] == 4 / 8
    assert f["below_top"] == 1 / 12


def test_log_crossing_and_seed_stats():
    x = [0.01, 0.1, 1.0]
    assert curves.log_crossing(x, [10.0, 2.0, 0.0], 1.0) == [pytest.approx(10 ** -0.5)]
    assert curves.log_crossing(x, [10.0, 2.0, 1.5], 1.0) == []
    assert curves.log_crossing(x, [0.0, 2.0, 0.5], 1.0, "up") == [pytest.approx(10 ** -1.5)]
    assert curves.log_crossing(x, [100.0, 10.0, 0.1], 1.0, ylog=True) == [pytest.approx(10 ** -0.5)]  # log-log straight
    s = stats.stat_of([1.0, 2.0, np.nan, 3.0])
    assert (s.mean, s.n) == (2.0, 3) and s.se == pytest.approx(1 / math.sqrt(3))
    assert math.isnan(stats.stat_of([4.0]).se) and stats.stat_of([]).n == 0
    import xarray as xr

    da = xr.DataArray([[1.0, 3.0], [2.0, np.nan]], dims=("alpha", "seed"))
    mean, se, n = stats.seed_stats(da)
    assert mean.values.tolist() == [2.0, 2.0] and n.values.tolist() == [2, 1]
    assert se.values[0] == pytest.approx(1.0) and math.isnan(se.values[1])


def test_every_figure_draws_on_the_axes_it_is_given(tiny):
    """ax= / axes=: the function draws on the caller's axes, returns them, and makes no figure of its own."""
    from matplotlib.collections import PatchCollection
    from matplotlib.container import ErrorbarContainer
    from matplotlib.figure import Figure
    from matplotlib.quiver import Quiver

    def errorbars(ax):
        return [c for c in ax.containers if isinstance(c, ErrorbarContainer)]

    fig = Figure()
    ax = fig.add_subplot()
    assert plots.fig1(tiny / "fig1", ax=ax) is ax and len(errorbars(ax)) == 2
    for name, fn in (("fig4", plots.fig4_J), ("fig4", plots.fig4_sigma), ("walls", plots.walls_panel),
                     ("fig4", plots.overview)):
        fig = Figure()
        ax = fig.add_subplot()
        assert fn(tiny / name, ax=ax) is ax and errorbars(ax) and fig.axes == [ax]
    for name, fn, n in (("fig2", plots.fig2, 3), ("fig3", plots.fig3, 2), ("fig4", plots.fig4, 2), ("walls", plots.walls, 2)):
        fig = Figure()
        axes = list(fig.subplots(1, n))
        assert fn(tiny / name, axes=axes) == axes and len(fig.axes) == n
        assert all(a.collections or a.containers for a in axes)
    ds = load_sweep(tiny / "fig2")
    res = Result.load(tiny / "runs" / str(ds["run_key"].isel(contact_time=0, seed=0).values))
    fig = Figure()
    a, b = fig.subplots(1, 2)
    assert plots.displacement_map(res, ax=a) is a
    assert [type(c) for c in a.collections] == [PatchCollection, Quiver]
    cfg = res.config
    assert plots.flux_field(res.dataset["flux"], ax=b, cell_size=cfg.cell_size * cfg.diameter, width=cfg.box_width) is b
    assert any(isinstance(c, Quiver) for c in b.collections) and fig.axes == [a, b]


def test_sweep_summary_table_is_the_seed_mean_and_standard_error(tiny):
    from vibrobed.analysis.sweeps import summary_table

    ds = load_sweep(tiny / "walls")
    table = summary_table(ds, ("J", "sigma"))
    assert list(table.index.names) == ["wall_factor", "contact_time"] and len(table) == 4
    J = ds["J"].sel(wall_factor=1.0, contact_time=0.1).values
    row = table.loc[(1.0, 0.1)]
    assert row["J"] == pytest.approx(J.mean()) and row["J_se"] == pytest.approx(J.std(ddof=1) / math.sqrt(3))
    assert row["ok"] == 3 and row["failed"] == 0 and row["missing"] == 0
    assert "<table" in table._repr_html_()
