"""The run protocol through the Python API: determinism, seeds, result contents, files."""

import json
import math

import numpy as np
import pytest

import vibrobed
from vibrobed import Result, RunConfig
from vibrobed.runner.protocol import steps_per_period

TINY = dict(n_grains=30, width=6.0, contact_time=0.1, periods=4, transient=1, series_per_period=4)


@pytest.fixture(scope="module")
def tiny_result():
    return vibrobed.run(RunConfig(**TINY))


def test_same_seed_identical_different_seed_differs(tiny_result):
    again = vibrobed.run(RunConfig(**TINY))
    a, b = tiny_result.summary, again.summary
    for k in ("J", "J_mm", "sigma", "sigma_cm", "h_cm", "h_cm0", "v0"):
        assert a[k] == b[k]
    assert np.array_equal(tiny_result.dataset["flux"].values, again.dataset["flux"].values)
    assert np.array_equal(tiny_result.dataset["series_h_cm"].values, again.dataset["series_h_cm"].values)
    other = vibrobed.run(RunConfig(**{**TINY, "seed": 1}))
    assert other["h_cm0"] != a["h_cm0"]
    assert other["h_cm"] != a["h_cm"]


def test_result_contents(tiny_result):
    s = tiny_result.summary
    cfg = RunConfig(**TINY)
    n = steps_per_period(cfg)
    assert n % cfg.series_per_period == 0
    assert s["dt"] * n == pytest.approx(2 * math.pi / cfg.omega, rel=1e-12)
    assert s["dt"] <= cfg.contact_time / cfg.dt_fraction
    assert s["steps"] == n * (cfg.periods + cfg.transient)
    assert s["flux_samples"] == cfg.periods
    assert s["sigma"] == pytest.approx(
        (s["h_cm"] - s["h_cm0"]) * cfg.box_width / (cfg.n_grains * cfg.diameter * s["v0"] * cfg.contact_time)
    )
    assert s["v0_cm"] <= s["v0"]
    ds = tiny_result.dataset
    assert ds["flux"].dims == ("component", "cell_x", "cell_z")
    assert ds.sizes["cell_x"] == 6  # 12 mm wide, 2 mm cells
    assert ds["map_start"].shape == (30, 2)
    assert ds.sizes["sample"] == (cfg.periods + cfg.transient) * cfg.series_per_period
    assert json.loads(ds.attrs["config"]) == cfg.to_dict()
    assert ds.attrs["version"] == vibrobed.__version__
    # J from the stored field agrees with the summary
    assert float(np.sqrt((ds["flux"] ** 2).sum())) == pytest.approx(s["J"])


def test_save_and_load_roundtrip(tiny_result, tmp_path):
    tiny_result.save(tmp_path)
    back = Result.load(tmp_path)
    assert back.summary == tiny_result.summary
    assert back.config == RunConfig(**TINY)
    assert np.array_equal(back.dataset["flux"].values, tiny_result.dataset["flux"].values)
    assert json.loads((tmp_path / "summary.json").read_text())["J"] == tiny_result["J"]
    assert not list(tmp_path.glob(".*tmp"))  # no temporary files left behind


def test_verlet_runs_and_differs_little(tiny_result):
    v = vibrobed.run(RunConfig(**{**TINY, "integrator": "verlet"}))
    # the packing differs (settling is chaotic) but the bed has the same depth to well within a layer
    assert v["h_cm0"] == pytest.approx(tiny_result["h_cm0"], abs=0.5)
    assert v["integrator"] == "verlet"


def test_prepared_bed_cache_is_bit_identical(tiny_result, tmp_path):
    cfg = RunConfig(**TINY)
    first = vibrobed.run(cfg, prepared_dir=tmp_path)  # settles and stores the bed
    assert len(list(tmp_path.glob("*.npz"))) == 1
    other_alpha = vibrobed.run(cfg.replace(alpha=1.5), prepared_dir=tmp_path)  # reuses it
    assert len(list(tmp_path.glob("*.npz"))) == 1
    fresh_other = vibrobed.run(cfg.replace(alpha=1.5))
    for k in ("J", "sigma", "h_cm", "h_cm0", "v0"):
        assert first[k] == tiny_result[k]
        assert other_alpha[k] == fresh_other[k]
    assert vibrobed.run(cfg.replace(seed=5), prepared_dir=tmp_path)["h_cm0"] != first["h_cm0"]
    assert len(list(tmp_path.glob("*.npz"))) == 2


def test_compaction_taps_densify_the_rest_state():
    # poured beds of 60 grains, 3 seeds: tapping then resettling lowers the mean rest height
    base = dict(n_grains=60, width=6.0, contact_time=0.05, periods=1, transient=0)
    poured = [vibrobed.run(RunConfig(**base, seed=s, compaction_taps=0)) for s in range(3)]
    tapped = [vibrobed.run(RunConfig(**base, seed=s)) for s in range(3)]
    assert all(r["settled"] for r in poured + tapped)
    assert np.mean([r["h_cm0"] for r in tapped]) < np.mean([r["h_cm0"] for r in poured])
    # the settling time reported includes the taps (20 periods at alpha = 2.5)
    period = 2 * math.pi / RunConfig(**base, alpha=2.5).omega
    assert all(t["settle_time"] >= 20 * period for t in tapped)


def test_a_run_of_the_first_J2_is_brought_up_to_date_from_its_block_fields(tmp_path):
    from vibrobed.runner import convection as cv
    from vibrobed.runner.results import refresh_unbiased

    r = vibrobed.run(RunConfig(**{**TINY, "periods": 12, "flux_blocks": 6}))
    r.save(tmp_path)
    today = json.loads((tmp_path / "summary.json").read_text())
    assert today["J2_u_gap"] == cv.GAP and not refresh_unbiased(tmp_path)  # current: left alone
    # the summary vibrobed 0.3.0 wrote: Ĵ² over all pairs, no J2_u_gap
    c = r.dataset["flux_block_samples"].values.astype(float)
    means, _ = cv.merge_pairs(r.dataset["flux_block"].values * c[:, None, None, None], c)
    old = {**today, "J2_u": cv.unbiased_J2(means, gap=1)}
    del old["J2_u_gap"]
    (tmp_path / "summary.json").write_text(json.dumps(old))
    assert refresh_unbiased(tmp_path)
    new = json.loads((tmp_path / "summary.json").read_text())
    assert new["unbiased_before"]["J2_u"] == old["J2_u"]
    assert {k: v for k, v in new.items() if k != "unbiased_before"} == today  # every key as a run of today's gives
    assert json.loads(Result.load(tmp_path).dataset.attrs["summary"]) == new
    assert not refresh_unbiased(tmp_path)
