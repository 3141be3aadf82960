"""Notebook views: Result's HTML summary, and the statistics helpers (scipy.stats) the views and report use."""

import math

import numpy as np
import pytest
from scipy import stats as sps

import vibrobed
from vibrobed.analysis import stats
from vibrobed.config import RunConfig

TINY = dict(n_grains=20, width=5.0, contact_time=0.1, periods=3, transient=1, displacement_periods=3)


@pytest.fixture(scope="module")
def result():
    return vibrobed.run(RunConfig(**TINY))


def test_result_html_shows_the_main_values_and_the_changed_settings(result):
    html = result._repr_html_()
    s = result.summary
    assert html.startswith("<div") and html.count("<tr>") == 11
    assert f"{s['J']:.4g} ± {s['J_block_sem']:.2g} cells/sample" in html
    assert f"{s['sigma']:.4g}" in html and f"{s['h_cm0']:.4g} mm" in html
    assert f"ε = {s['eps_side_wall']:.4g}" in html
    changed = html.split("differ from the defaults</th>")[1]
    assert "n_grains = 20" in changed and "contact_time = 0.1" in changed and "alpha" not in changed
    assert repr(result).startswith("<vibrobed.Result: N = 20, alpha = 2, t_c = 0.1 cs")


def test_stat_of_is_scipy_sem_and_spearman_scipy_spearmanr():
    rng = np.random.default_rng(3)
    for _ in range(20):
        v = rng.normal(size=rng.integers(2, 9))
        s = stats.stat_of(np.append(v, np.nan))
        assert s.n == len(v) and s.mean == pytest.approx(v.mean())
        assert s.se == pytest.approx(np.std(v, ddof=1) / math.sqrt(len(v)), rel=1e-12)
        x, y = rng.integers(0, 4, 8), rng.integers(0, 4, 8)  # ties: average ranks
        if np.ptp(x) and np.ptp(y):
            assert stats.spearman(x, y) == pytest.approx(sps.spearmanr(x, y).statistic, abs=1e-15)
    assert math.isnan(stats.spearman([1, 2], [2, 1])) and math.isnan(stats.spearman([1, 1, 1], [1, 2, 3]))
