"""Onsets with bootstrap intervals on synthetic beds of known onset."""

import math

import numpy as np
import pytest

from vibrobed.analysis.onsets import bisection_alpha, crossing, onset_of

ALPHAS = np.array([0.5, 1.0, 1.5, 2.0, 2.5, 3.0])


def _beds(alpha_c, n_seeds, noise, rng, slope=2.0, base=0.1):
    """J = base + slope·max(0, α − α_c) + Gaussian noise per seed (each seed one bed at every α)."""
    clean = base + slope * np.maximum(0.0, ALPHAS - alpha_c)
    return clean[:, None] + rng.normal(0.0, noise, (len(ALPHAS), n_seeds))


def test_crossing_interpolates_linearly_and_reports_none_as_inf():
    means = np.array([[0.0, 0.0, 1.0, 2.0, 3.0, 4.0], [0.0] * 6])
    a = crossing(ALPHAS, means, np.array([0.5, 0.5]))
    assert a[0] == pytest.approx(1.25)  # halfway from 1.0 (J = 0) to 1.5 (J = 1)
    assert math.isinf(a[1])


def test_noise_free_onset_is_the_grid_interpolated_crossing():
    # J = 0.1 (α ≤ 1.3), rising with slope 2 after: the threshold 0.3 lies between J(1.0) = 0.1 and
    # J(1.5) = 0.5, so the interpolated onset is 1.25 (the true crossing, 1.4, needs a finer grid)
    j = _beds(1.3, 5, 0.0, np.random.default_rng(0))
    o = onset_of(ALPHAS, j, 0.2)
    assert o.value == pytest.approx(1.25)
    assert o.lo == pytest.approx(1.25) and o.hi == pytest.approx(1.25)
    fine = np.linspace(0.5, 3.0, 51)
    clean = 0.1 + 2.0 * np.maximum(0.0, fine - 1.3)
    assert crossing(fine, clean[None, :], np.array([0.3]))[0] == pytest.approx(1.4)  # refined: the truth


def test_interval_covers_the_truth_about_as_often_as_it_says():
    # 200 synthetic studies of 8 seeds: the 90 % percentile interval should cover the true
    # crossing in roughly 90 % of them. Percentile bootstraps undercover with few seeds, so
    # the test asks for 75–98 % (a coverage of 50 % or 100 % would fail it).
    rng = np.random.default_rng(1)
    clean = 0.1 + 2.0 * np.maximum(0.0, ALPHAS - 1.7)
    truth = crossing(ALPHAS, clean[None, :], np.array([0.1 + 0.25]))[0]  # what the estimator estimates
    hits = 0
    for _ in range(200):
        o = onset_of(ALPHAS, _beds(1.7, 8, 0.15, rng), 0.25, n_boot=500)
        hits += o.lo <= truth <= o.hi
    assert 0.75 <= hits / 200 <= 0.98


def test_no_onset_in_the_grid_is_said_so():
    j = np.full((len(ALPHAS), 4), 0.1) + np.random.default_rng(2).normal(0, 0.01, (len(ALPHAS), 4))
    o = onset_of(ALPHAS, j, 0.5)
    assert o.value is None and math.isinf(o.hi) and o.no_onset_fraction > 0.9
    assert "none in the grid" in o.text()


def test_missing_runs_drop_that_seed_and_bisection_halves_the_bracket():
    j = _beds(1.2, 4, 0.0, np.random.default_rng(3))
    j[2, 1] = np.nan
    o = onset_of(ALPHAS, j, 0.2)
    assert o.n_seeds == 3
    assert bisection_alpha(ALPHAS, o) == pytest.approx(1.25)  # α_c = 1.3 lies in (1.0, 1.5]


def test_report_section_from_the_committed_fig1_sweep(tmp_path):
    # the committed reproduction's Fig. 1 sweep: every onset lies inside its grid bracket
    import shutil
    from pathlib import Path

    from vibrobed.reproduction.sections import onset_blocks

    src = Path(__file__).resolve().parents[2] / "docs" / "paper" / "fig1"
    (tmp_path / "fig1").mkdir()
    for f in ("sweep.nc", "sweep.json"):
        shutil.copy(src / f, tmp_path / "fig1" / f)
    import xarray as xr

    n_tc = xr.open_dataset(src / "sweep.nc").sizes["contact_time"]
    blocks = onset_blocks(tmp_path, 0.09)
    table = next(b for b in blocks if b[0] == "table")
    assert len(table[2]) == n_tc  # a row per t_c of Fig. 1
    with_onset = [row for row in table[2] if row[1] != "none in the grid"]
    assert len(with_onset) >= 3  # the paper's large and middle t_c convect within the grid
    for row in with_onset:
        a = float(row[1])
        lo, hi = (float(x) for x in row[3].strip("(]").split(","))
        assert lo < a <= hi
    assert (tmp_path / "fig1" / "onsets.png").stat().st_size > 1000


def test_a_row_without_data_has_no_onset():
    o = onset_of(np.array([]), np.empty((0, 3)), 0.1)
    assert o.value is None and o.n_seeds == 0


def test_an_absolute_threshold_needs_no_baseline_and_may_cross_at_the_first_alpha():
    # Ĵ² = 0 below α_c = 1.3, rising with slope 2 after: the absolute threshold 0.2 is crossed halfway from
    # Ĵ²(1.0) = 0 to Ĵ²(1.5) = 0.4; a row already above it at the smallest α has its onset there
    j = 2.0 * np.maximum(0.0, ALPHAS - 1.3)[:, None] * np.ones((1, 4))
    o = onset_of(ALPHAS, j, 0.2, absolute=True)
    assert o.value == pytest.approx(1.0 + 0.5 * 0.2 / 0.4) and o.lo == o.hi == pytest.approx(o.value)
    baseline = onset_of(ALPHAS, j + 0.3, 0.2)  # the relative rule on the same rise over a floor of 0.3: the same
    assert baseline.value == pytest.approx(o.value)
    assert onset_of(ALPHAS, j + 0.3, 0.2, absolute=True).value == pytest.approx(ALPHAS[0])  # the floor is above it
