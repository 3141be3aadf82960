"""Sweeps from the command line: grid files, resume, the gathered dataset, plot, reproduce, bad input."""

from __future__ import annotations

import json

import numpy as np
import pytest

from vibrobed.cli.main import main
from vibrobed.config import ConfigError
from vibrobed.study.sweep import SweepSpec, load_sweep, read_grid_file, run_sweep

TINY = {"n_grains": 20, "width": 5.0, "periods": 3, "transient": 1, "displacement_periods": 3}

GRID = """
name = "tiny"
figure = "fig1"
seeds = [0, 1]
[base]
n_grains = 20
width = 5.0
periods = 3
transient = 1
displacement_periods = 3
[grid]
contact_time = [0.222, 0.1]
alpha = {range = [1.5, 2.5, 2]}
"""


def test_grid_file_lists_ranges_and_log_ranges(tmp_path):
    f = tmp_path / "g.toml"
    f.write_text('seeds = [3, 4]\n[base]\nn_grains = 30\n[grid]\nalpha = {range = [1.0, 2.0, 5]}\n'
                 'contact_time = {log_range = [0.001, 0.1, 3]}\nwall_factor = [20.0, 1.0]\n')
    spec = read_grid_file(f)
    assert spec.name == "g" and spec.seeds == (3, 4) and spec.base == {"n_grains": 30}
    assert spec.grid["alpha"] == [1.0, 1.25, 1.5, 1.75, 2.0]
    assert spec.grid["contact_time"] == pytest.approx([0.001, 0.01, 0.1])
    assert spec.dims == ["alpha", "contact_time", "wall_factor", "seed"]
    points = list(spec.points())
    assert len(points) == 5 * 3 * 2 * 2
    coords, cfg = points[-1]
    assert coords == {"alpha": 2.0, "contact_time": pytest.approx(0.1), "wall_factor": 1.0, "seed": 4}
    assert cfg.n_grains == 30 and cfg.alpha == 2.0 and cfg.wall_factor == 1.0 and cfg.seed == 4
    assert len({cfg.key() for _, cfg in points}) == len(points)  # one run directory per point


@pytest.mark.parametrize("grid,words", [
    ("alpha = {range = [1.0, 2.0]}", "alpha"), ("alpha = {range = [1.0, 2.0, 0]}", "alpha"),
    ("alpha = {steps = [1.0, 2.0, 3]}", "alpha"), ("alpha = []", "alpha"), ("bogus = [1]", "bogus"),
    ("seed = [1, 2]", "seed"),
])
def test_bad_grid_entries_name_the_field(tmp_path, grid, words):
    f = tmp_path / "g.toml"
    f.write_text(f"[grid]\n{grid}\n")
    with pytest.raises(ConfigError, match=words):
        read_grid_file(f)


@pytest.fixture(scope="module")
def cli_sweep(tmp_path_factory):
    """Run 2 of the 8 points first (an "interrupted" sweep), then the whole grid with ``vibrobed sweep``."""
    d = tmp_path_factory.mktemp("cli_sweep")
    grid = d / "grid.toml"
    grid.write_text(GRID)
    spec = read_grid_file(grid)
    out = d / "out"
    sub = SweepSpec(spec.name, spec.base, {"contact_time": [0.222], "alpha": [1.5]}, spec.seeds, figure=spec.figure)
    run_sweep(sub, out, progress=False, workers=2)
    first = {p.parent.name: p.stat().st_mtime_ns for p in (out / "runs").glob("*/result.nc")}
    from contextlib import redirect_stderr, redirect_stdout
    from io import StringIO

    stdout, stderr = StringIO(), StringIO()
    with redirect_stdout(stdout), redirect_stderr(stderr):
        rc = main(["sweep", str(grid), "--out", str(out), "--quiet", "--workers", "2"])
    return {"dir": d, "grid": grid, "spec": spec, "out": out, "first": first, "rc": rc, "stdout": stdout.getvalue(),
            "stderr": stderr.getvalue()}


def test_sweep_cli_runs_a_grid_file_and_reports_where_results_went(cli_sweep):
    out = cli_sweep["out"]
    assert cli_sweep["rc"] == 0
    assert f"wrote {out / 'sweep.nc'} and {out / 'sweep.csv'} (8 of 8 runs finished)" in cli_sweep["stdout"]
    assert "failed" not in cli_sweep["stdout"]
    assert json.loads((out / "sweep.json").read_text())["runs_dir"] == "runs"
    # the step budget of all 8 points, before the first run
    from vibrobed.config import step_budget

    steps = sum(step_budget(cfg)["total"] for _, cfg in cli_sweep["spec"].points())
    assert f"into {out}; up to {steps:.3g} steps, about " in cli_sweep["stderr"]
    assert "of CPU time (rough estimate)" in cli_sweep["stderr"]


def test_interrupted_sweep_recomputes_none_of_its_finished_points(cli_sweep):
    runs = cli_sweep["out"] / "runs"
    first = cli_sweep["first"]
    assert len(first) == 2
    now = {p.parent.name: p.stat().st_mtime_ns for p in runs.glob("*/result.nc")}
    assert len(now) == 8
    assert all(now[k] == t for k, t in first.items())  # the two earlier points were not rerun


def test_finished_sweep_run_again_recomputes_nothing(cli_sweep):
    computed = []
    before = {p.parent.name: p.stat().st_mtime_ns for p in (cli_sweep["out"] / "runs").glob("*/result.nc")}
    ds = run_sweep(cli_sweep["spec"], cli_sweep["out"], progress=False, on_point=lambda c, s: computed.append(c))
    assert computed == []
    after = {p.parent.name: p.stat().st_mtime_ns for p in (cli_sweep["out"] / "runs").glob("*/result.nc")}
    assert after == before and (ds["status"].values == "ok").all()


def test_gathered_dataset_dims_coords_and_csv(cli_sweep):
    out = cli_sweep["out"]
    ds = load_sweep(out)
    assert ds["J"].dims == ("contact_time", "alpha", "seed")
    assert ds["contact_time"].values.tolist() == [0.222, 0.1]
    assert ds["alpha"].values.tolist() == [1.5, 2.5] and ds["seed"].values.tolist() == [0, 1]
    assert np.isfinite(ds["J"].values).all() and np.isfinite(ds["sigma"].values).all()
    assert (ds["status"].values == "ok").all()
    one = ds.sel(contact_time=0.1, alpha=2.5, seed=1)
    summary = json.loads((out / "runs" / str(one["run_key"].values) / "summary.json").read_text())
    assert summary["t_c"] == pytest.approx(0.1) and summary["alpha"] == 2.5 and summary["seed"] == 1
    assert float(one["J"]) == pytest.approx(summary["J"])
    csv = (out / "sweep.csv").read_text().splitlines()
    assert len(csv) == 1 + 8 and csv[0].startswith("contact_time,alpha,seed,")
    # the cost: every run's wall time once, and its preparation part
    sums = [json.loads((out / "runs" / k / "summary.json").read_text()) for k in set(ds["run_key"].values.ravel())]
    wall = sum(s["wall_time_s"] for s in sums)
    assert ds.attrs["core_hours"] == pytest.approx(wall / 3600) and ds.attrs["runs_timed"] == 8
    assert ds.attrs["preparation_share"] == pytest.approx(sum(s["settle_wall_s"] for s in sums) / wall)
    assert 0 < ds.attrs["preparation_share"] < 1
    assert "core-hours over 8 runs" in cli_sweep["stdout"]


def test_plot_cli_writes_the_sweeps_figure(cli_sweep, capsys):
    out = cli_sweep["out"]
    assert main(["plot", str(out)]) == 0
    printed = capsys.readouterr().out
    assert f"wrote {out / 'fig1.png'}" in printed and f"wrote {out / 'fig1.pdf'}" in printed
    assert (out / "fig1.png").stat().st_size > 10_000


def test_sweep_cli_exit_1_and_lists_a_failed_point(tmp_path, capsys):
    grid = tmp_path / "bad.toml"
    base = "\n".join(f"{k} = {v}" for k, v in TINY.items())
    # an event engine allowed one event per period stops at its second event
    grid.write_text(f"seeds = [0]\n[base]\n{base}\ncontact_time = 0.1\nengine = \"event\"\n[grid]\nevent_cap_per_period = [1]\n")
    out = tmp_path / "out"
    assert main(["sweep", str(grid), "--out", str(out), "--quiet", "--workers", "1"]) == 1
    printed = capsys.readouterr().out
    assert "(0 of 1 runs finished)" in printed and "1 point(s) failed" in printed and "EventError" in printed
    assert load_sweep(out)["status"].values.ravel().tolist() == ["failed"]


@pytest.mark.xdist_group("tiny_paper")  # shares the tiny reproduction's directory (see tests/unit/test_report.py)
def test_reproduce_cli_on_tiny_specs(tmp_path_factory, monkeypatch, capsys):
    from vibrobed.reproduction import pipeline

    real = pipeline.reproduce

    def tiny(out, quick=False, scheduler=None, workers=None, progress=True, adaptive_seeds=False, max_seeds=12,
             beyond=False):
        assert quick is True and workers == 1 and scheduler is None and adaptive_seeds is False and beyond is False
        fig3 = pipeline.tiny_specs()["fig3"]  # one tiny sweep: the claims without data come out ambiguous
        return real(out, specs=[fig3], workers=workers, progress=progress, mode="tiny (test)")

    monkeypatch.setattr(pipeline, "reproduce", tiny)
    out = tmp_path_factory.getbasetemp() / "tiny_paper"  # shared with the unit tests: runs are reused
    assert main(["reproduce", "--out", str(out), "--quick", "--workers", "1", "--quiet"]) == 0
    printed = capsys.readouterr().out
    assert f"wrote {out / 'REPORT.md'}" in printed
    claims = [line.strip() for line in printed.splitlines() if line.strip().startswith("claim ")]
    assert [c.split(":")[0] for c in claims] == [f"claim {k}" for k in range(1, 7)]
    assert all(c.split(": ", 1)[1] in ("reproduced", "not reproduced", "ambiguous") for c in claims)
    assert (out / "REPORT.html").exists() and (out / "fig3" / "fig3.png").exists()


@pytest.mark.parametrize("argv,words", [
    (["sweep", "fig9", "--out", "{tmp}/o"], "unknown experiment"),
    (["sweep", "{tmp}/missing.toml", "--out", "{tmp}/o"], "no such grid file"),
    (["sweep", "{tmp}", "--out", "{tmp}/o"], "no such grid file"),
    (["sweep", "fig1"], "--out"),
    (["sweep", "fig1", "--out", "{tmp}/o", "--workers", "0"], "--workers"),
    (["sweep", "fig1", "--out", "{tmp}/o", "--workers", "two"], "--workers"),
    (["sweep", "{tmp}/g.toml", "--out", "{tmp}/o", "--quick"], "--quick"),
    (["sweep", "{tmp}/unknown.toml", "--out", "{tmp}/o"], "unknown sweep-file key"),
    (["sweep", "{tmp}/badfield.toml", "--out", "{tmp}/o"], "n_grainz"),
    (["plot", "{tmp}/nothing"], "no sweep"),
    (["plot"], "DIR"),
    (["reproduce", "--out", "{tmp}/o", "--workers", "-1"], "--workers"),
    # every point is checked before the first run: a period shorter than 20 steps, a run of too many steps
    (["sweep", "{tmp}/short.toml", "--out", "{tmp}/o"], "the vibration period"),
    (["sweep", "{tmp}/short.toml", "--out", "{tmp}/o"], "(sweep 'short', point {'alpha': 1e+300, 'seed': 0})"),
    (["sweep", "{tmp}/long.toml", "--out", "{tmp}/o"], "--max-steps (max_steps): the run needs up to 1.01e+14 steps"),
    (["sweep", "{tmp}/long.toml", "--out", "{tmp}/o"], "(sweep 'long', point {'contact_time': 1e-09, 'seed': 1})"),
])
def test_bad_input_exits_2_with_one_line_and_writes_nothing(tmp_path, capsys, argv, words):
    (tmp_path / "g.toml").write_text("[grid]\nalpha = [1.0]\n")
    (tmp_path / "short.toml").write_text("seeds = [0]\n[grid]\nalpha = [2.0, 1e300]\n")
    (tmp_path / "long.toml").write_text("seeds = [1]\n[grid]\ncontact_time = [0.01, 1e-9]\n")
    (tmp_path / "unknown.toml").write_text("grids = 1\n")
    (tmp_path / "badfield.toml").write_text("[grid]\nn_grainz = [1]\n")
    args = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    assert main(args) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and words in err and "Traceback" not in err
    assert not (tmp_path / "o").exists()
