"""The onset ramp: its α sequence, the hysteresis rule on synthetic loops, and a tiny ramp from the CLI."""

import json

import numpy as np
import pytest
import xarray as xr

from vibrobed.analysis.hysteresis import hysteresis
from vibrobed.analysis.onsets import crossing
from vibrobed.study.ramp import ramp_alphas


def test_the_ramp_goes_up_and_back_down():
    a, b = ramp_alphas(1.0, 1.4, 0.1)
    assert np.allclose(a, [1.0, 1.1, 1.2, 1.3, 1.4, 1.3, 1.2, 1.1, 1.0])
    assert list(b) == [1, 1, 1, 1, 1, -1, -1, -1, -1]
    with pytest.raises(ValueError, match="alpha_min < alpha_max"):
        ramp_alphas(2.0, 1.0, 0.1)


def test_a_crossing_without_baseline_interpolates_and_says_when_there_is_none():
    alphas = np.array([1.0, 1.2, 1.4, 1.6])
    rows = np.array([[0.0, 0.0, 1.0, 2.0], [0.0, 0.0, 0.0, 0.0], [3.0, 3.0, 3.0, 3.0]])
    r = crossing(alphas, rows, np.full(3, 0.5), skip_baseline=False)
    assert r[0] == pytest.approx(1.3) and r[1] == np.inf and r[2] == 1.0


def _loop(up_onset, down_onset, seeds=8, noise=0.002, seed=0):
    """A synthetic ramp: Ĵ² = (α − onset)² × 4 above the onset of each branch (J_u = 2 (α − onset)), plus noise;
    R = J_u. The noise of Ĵ² (0.002) stays below the threshold once square-rooted (J_u ~ 0.02 against 0.05)."""
    alphas, branch = ramp_alphas(1.0, 2.0, 0.1)
    onset = np.where(branch > 0, up_onset, down_onset)
    ju = 2.0 * np.clip(alphas - onset, 0.0, None)
    rng = np.random.default_rng(seed)
    j2 = ju**2 + noise * rng.standard_normal((seeds, alphas.size))
    roll = ju + noise * rng.standard_normal((seeds, alphas.size))
    return xr.Dataset({"J2_u": (("seed", "step"), j2), "roll": (("seed", "step"), roll)},
                      coords={"seed": range(seeds), "alpha": (("step",), alphas), "branch": (("step",), branch)})


def test_a_hysteretic_loop_is_found_and_a_reversible_one_is_not():
    hy = hysteresis(_loop(1.5, 1.2))
    # threshold 5 % of J_u's top (2.0 × 0.5 = 1.0 at α = 2): 0.05; J_u = 2 (α − onset) crosses it at onset + 0.025
    assert hy["onset_up"] == pytest.approx(1.525, abs=0.03) and hy["onset_down"] == pytest.approx(1.225, abs=0.03)
    assert hy["hysteretic"] and "subcritical" in hy["verdict"]
    assert hy["roll"]["hysteretic"]
    same = hysteresis(_loop(1.5, 1.5))
    assert not same["hysteretic"] and "no hysteresis" in same["verdict"]
    lo, hi = same["onset_up_90"]
    assert lo <= same["onset_up"] <= hi


def test_a_tiny_ramp_from_the_cli(tmp_path, capsys):
    from vibrobed.cli.main import main

    out = tmp_path / "r"
    assert main(["ramp", "--tc", "0.1", "--alpha-min", "1.6", "--alpha-max", "2.0", "--step", "0.2", "--seeds", "0,1",
                 "--periods-per-step", "4", "--transient", "1", "--grains", "20", "--width", "5", "--workers", "1",
                 "--out", str(out), "--quiet"]) == 0
    printed = capsys.readouterr().out
    assert "onset up" in printed and "from the roll amplitude R" in printed
    ds = xr.open_dataset(out / "tc_0.1" / "ramp.nc")
    assert ds.sizes == {"seed": 2, "step": 5} and list(ds["alpha"].values) == pytest.approx([1.6, 1.8, 2.0, 1.8, 1.6])
    assert np.isfinite(ds["J"].values).all() and np.isfinite(ds["J2_u"].values).all()
    assert json.loads(ds.attrs["config"])["contact_time"] == 0.1
    assert (out / "ramp.png").exists() and json.loads((out / "tc_0.1" / "hysteresis.json").read_text())["seeds"] == 2
    # a rerun finds every seed done and recomputes nothing
    mtime = (out / "tc_0.1" / "seed_0.nc").stat().st_mtime
    assert main(["ramp", "--tc", "0.1", "--alpha-min", "1.6", "--alpha-max", "2.0", "--step", "0.2", "--seeds", "0,1",
                 "--periods-per-step", "4", "--transient", "1", "--grains", "20", "--width", "5", "--workers", "1",
                 "--out", str(out), "--quiet"]) == 0
    assert (out / "tc_0.1" / "seed_0.nc").stat().st_mtime == mtime


def test_bad_ramp_input_exits_2(capsys):
    from vibrobed.cli.main import main

    assert main(["ramp", "--tc", "0.1", "--alpha-min", "2", "--alpha-max", "1", "--out", "/nonexistent/x"]) == 2
    assert main(["ramp", "--tc", "x", "--out", "/nonexistent/x"]) == 2
    assert main(["ramp", "--seeds", "a-b", "--out", "/nonexistent/x"]) == 2
    err = capsys.readouterr().err
    assert "--tc" in err and "--seeds" in err and "\n\n" not in err


def test_a_ramp_without_convection_has_no_onset():
    ds = _loop(9.0, 9.0, noise=0.05)  # onsets beyond the ramp: noise only
    hy = hysteresis(ds)
    assert hy["onset_up"] is None and not hy["hysteretic"] and "no convection resolved" in hy["verdict"]
    assert "no convection resolved" in hy["roll"]["verdict"]
