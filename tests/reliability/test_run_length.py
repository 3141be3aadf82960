"""Runs that cannot be integrated or would never end are refused before they start:
a vibration period shorter than 20 steps, a run of more than ``max_steps`` steps.
The step budget is known in advance and bounds what a run really does."""

import json
import math
from pathlib import Path

import pytest
import xarray as xr

import vibrobed
from vibrobed import ConfigError, RunConfig
from vibrobed.config import (
    MIN_STEPS_PER_PERIOD,
    WARN_SECONDS,
    WARN_STEPS,
    budget_text,
    step_budget,
    steps_per_period,
    warnings_for,
)
from vibrobed.runner.protocol import Runner
from vibrobed.study.sweep import SweepSpec, run_sweep

PERIOD_FIELDS = "alpha, amplitude, gravity, contact_time, dt_fraction:"
TINY = dict(n_grains=20, width=5.0, contact_time=0.1, periods=2, transient=1, series_per_period=4)


def _period(c: RunConfig) -> float:
    return 2 * math.pi * math.sqrt(c.amplitude / (c.alpha * c.gravity))


@pytest.mark.parametrize("changes,numbers", [
    (dict(alpha=1e300), "= 6.59e-150 cs (alpha = 1e+300, amplitude = 1.1 mm, gravity = 1 mm/cs^2) spans 3.29e-146 time steps"),
    (dict(amplitude=1e-300), "(alpha = 2, amplitude = 1e-300 mm, gravity = 1 mm/cs^2) spans 2.22e-146 time steps"),
    (dict(contact_time=1e300), "= 4.66 cs (alpha = 2, amplitude = 1.1 mm, gravity = 1 mm/cs^2) spans 2.33e-298 time steps "
                               "of t_c/dt_fraction = 1e+300 cs / 50 = 2e+298 cs"),
    (dict(dt_fraction=1e-300), "t_c/dt_fraction = 0.01 cs / 1e-300 = 1e+298 cs"),
    (dict(contact_time=1e300, dt_fraction=1e-300), "spans 4.66e-600 time steps of t_c/dt_fraction = 1e+300 cs / 1e-300 = 1e+600 cs"),
    (dict(gravity=1e300), "gravity = 1e+300 mm/cs^2"),
    (dict(alpha=1e200, gravity=1e200), "alpha = 1e+200, amplitude = 1.1 mm, gravity = 1e+200 mm/cs^2"),
])
def test_a_period_shorter_than_a_step_is_refused_naming_fields_and_numbers(changes, numbers):
    with pytest.raises(ConfigError) as info:
        RunConfig(**changes)
    msg = str(info.value)
    assert msg.startswith(PERIOD_FIELDS + " the vibration period 2π sqrt(A0/(α g)) =") and "\n" not in msg
    assert numbers in msg
    assert msg.endswith(f"it must span at least {MIN_STEPS_PER_PERIOD} (lower alpha or contact_time, or raise amplitude or dt_fraction)")


def test_the_period_rule_is_twenty_nominal_steps():
    # a short period (A0 = 0.05 mm) and a long t_c, so that 20 steps per period are also a stable step
    base = RunConfig(compaction_taps=0, contact_time=1.0, amplitude=0.05)
    dt_fraction = MIN_STEPS_PER_PERIOD * base.contact_time / _period(base)  # exactly 20 steps per period
    ok = base.replace(dt_fraction=dt_fraction * 1.01)
    assert 20 <= _period(ok) / ok.dt < 20.5
    assert steps_per_period(ok) >= MIN_STEPS_PER_PERIOD
    with pytest.raises(ConfigError, match="spans 19.8 time steps"):
        base.replace(dt_fraction=dt_fraction * 0.99)


def test_the_compaction_taps_have_their_period_checked_too():
    with pytest.raises(ConfigError, match="^compaction_alpha, amplitude, gravity, contact_time, dt_fraction: the period of the compaction taps"):
        RunConfig(compaction_alpha=1e300)
    assert RunConfig(compaction_alpha=1e300, compaction_taps=0).compaction_taps == 0  # no taps, nothing to check


@pytest.mark.parametrize("changes", [dict(contact_time=1e-9), dict(periods=10**12), dict(alpha=1e-300),
                                     dict(amplitude=1e300, compaction_taps=0), dict(dt_fraction=1e300),
                                     dict(settle_time=1e300), dict(series_per_period=10**12),
                                     dict(contact_time=1e-300, dt_fraction=1e300)])
def test_a_run_above_max_steps_is_refused_with_its_count_estimate_and_the_cap(changes):
    with pytest.raises(ConfigError) as info:
        RunConfig(**changes)
    msg = str(info.value)
    assert msg.startswith("max_steps: the run needs up to ") and "\n" not in msg
    assert "rough estimate" in msg and "more than max_steps = 1e+10" in msg and "--max-steps" in msg


def test_the_refusal_quotes_the_same_numbers_as_step_budget():
    c = RunConfig(contact_time=1e-9, max_steps=10**15)  # a raised cap lets it through
    b = step_budget(c)
    assert b["steps_per_period"] == steps_per_period(c) and b["measurement"] == c.periods * b["steps_per_period"]
    assert b["total"] == b["preparation"] + b["transient"] + b["measurement"] < 10**15
    with pytest.raises(ConfigError) as info:
        c.replace(max_steps=10**10)
    msg = str(info.value)
    assert f"up to {b['total']:.3g} steps" in msg and f"shaking {b['shaking']:.3g}" in msg
    assert f"preparation at most {b['preparation']:.3g}" in msg
    assert "7.51 years" in msg  # 1.01e14 steps × 2.35 µs
    assert b["seconds"] == pytest.approx(b["total"] * 2.35e-6)


def test_default_budget_matches_the_protocol():
    c = RunConfig()
    b = step_budget(c)
    # the paper's run: 200 periods of 23 300 steps; settling twice up to 500 cs and 20 taps at alpha = 2.5
    assert b["steps_per_period"] == 23300 and b["shaking"] == 200 * 23300
    taps = 20 * 2 * math.pi * math.sqrt(1.1 / 2.5) / c.dt
    assert b["preparation"] == pytest.approx(2 * 500 / c.dt + taps, rel=2e-3)
    assert warnings_for(c) == []


def test_large_budgets_warn_before_the_run():
    c = RunConfig(contact_time=1e-4)  # 1.01e9 steps, about 40 minutes
    assert step_budget(c)["total"] > WARN_STEPS
    (w,) = [x for x in warnings_for(c) if "steps" in x]
    assert w == budget_text(c) + "; max_steps = 1e+10"
    assert "1.01e+09 steps" in w and "39.5 min of wall time" in w
    # few steps, but a million grains: the estimated wall time warns
    big = RunConfig(n_grains=10**6, width=10**5)
    assert step_budget(big)["total"] < WARN_STEPS and step_budget(big)["seconds"] > WARN_SECONDS
    assert any("37.8 h of wall time (rough estimate at N = 1000000)" in x for x in warnings_for(big))


def test_max_steps_does_not_change_run_keys_or_results():
    assert RunConfig().key() == RunConfig(max_steps=10**17).key()
    assert RunConfig(contact_time=0.1).key() != RunConfig().key()
    # the stored reproduction was computed before max_steps existed: its run keys still match
    from vibrobed.study.experiments import experiment

    paper = Path(__file__).parents[2] / "docs" / "paper" / "fig4" / "sweep.nc"
    if not paper.exists():
        pytest.skip("no stored reproduction")
    with xr.open_dataset(paper) as ds:
        for coords, cfg in experiment("fig4").points():
            assert str(ds["run_key"].sel(**coords).values) == cfg.key()


def test_huge_boxes_and_flux_grids_are_refused_not_allocated():
    for changes, name in [(dict(width=1e300), "width"), (dict(n_grains=10**12, width=1e5), "n_grains"),
                          (dict(cell_size=1e-300), "cell_size")]:
        with pytest.raises(ConfigError, match=f"^{name}:"):
            RunConfig(**changes)


def test_the_engine_arithmetic_stays_in_range_when_the_cap_is_raised():
    # alpha g overflows although the period (from logarithms) is fine
    with pytest.raises(ConfigError, match=r"^alpha, amplitude, gravity: ω = sqrt\(α g / A0\) = inf"):
        RunConfig(alpha=1e300, gravity=1e10, amplitude=1e300, contact_time=1e-6, compaction_taps=0, max_steps=10**18)
    # (π/t_c)² overflows: the step, 10^160 contact times long, passes the period check
    with pytest.raises(ConfigError, match="^contact_time: t_c = 1e-160 cs puts the spring constant"):
        RunConfig(contact_time=1e-160, dt_fraction=1e-160, alpha=0.1, compaction_taps=0)


def test_runs_stay_within_their_budget(tmp_path):
    # settling never comes to rest (tolerance 1e-300), so preparation reaches its upper bound
    c = RunConfig(**TINY, settle_time=5.0, settle_tolerance=1e-300, compaction_taps=2)
    b = step_budget(c)
    r = vibrobed.run(c)
    assert r["steps"] == b["shaking"]
    prep = r["settle_time"] / c.dt
    assert 0.85 * b["preparation"] <= prep <= b["preparation"]


def test_a_checkpoint_resumes_under_another_max_steps(tmp_path):
    c = RunConfig(**TINY)
    runner = Runner(c)
    runner.prepare()
    runner.advance_period()
    runner.checkpoint(tmp_path / "c.npz")
    again = Runner(c.replace(max_steps=10**12))
    again.restore(tmp_path / "c.npz")
    assert again.period == 1
    with pytest.raises(ValueError, match="another config"):
        Runner(c.replace(seed=5)).restore(tmp_path / "c.npz")


def test_a_sweep_checks_every_point_before_writing_anything(tmp_path):
    spec = SweepSpec("bad", TINY, {"alpha": [2.0, 1e300]}, (0,))
    with pytest.raises(ConfigError) as info:
        run_sweep(spec, tmp_path / "out", workers=1, progress=False)
    msg = str(info.value)
    assert msg.startswith(PERIOD_FIELDS) and "sweep 'bad', point {'alpha': 1e+300, 'seed': 0}" in msg
    assert not (tmp_path / "out").exists()


def test_reproduce_checks_every_point_before_writing_anything(tmp_path):
    from vibrobed.reproduction import reproduce

    good = SweepSpec("fig3", TINY, {"contact_time": [0.1]}, (0,))
    long = SweepSpec("fig4", TINY, {"contact_time": [0.1, 1e-9]}, (0,))
    with pytest.raises(ConfigError, match=r"^max_steps: .*point \{'contact_time': 1e-09"):
        reproduce(tmp_path / "paper", specs=[good, long], workers=1, progress=False)
    assert not (tmp_path / "paper").exists()


def test_a_stored_config_without_max_steps_reads_back(tmp_path):
    c = RunConfig(**TINY)
    d = {k: v for k, v in c.to_dict().items() if k != "max_steps"}  # as vibrobed 0.2 wrote it
    (tmp_path / "c.json").write_text(json.dumps(d))
    back = vibrobed.from_mapping(json.loads((tmp_path / "c.json").read_text()))
    assert back == c and back.max_steps == 10**10


@pytest.mark.parametrize("engine, extra", [("event", {}), ("moreau", {"friction_coefficient": 0.5})])
def test_an_engine_with_its_own_steps_says_which_steps_are_the_soft_preparations(engine, extra):
    """Only the soft preparation steps by t_c/dt_fraction (at the preparation's contact time); the shaking counts the
    engine's own steps."""
    c = RunConfig(engine=engine, contact_time=0.001, max_steps=10**12, **extra)
    b = step_budget(c)
    with pytest.raises(ConfigError) as info:
        c.replace(max_steps=1000)
    msg = str(info.value)
    assert f"preparation at most {b['preparation']:.3g}, of the soft step t_c/dt_fraction = 0.0002 cs at t_c = 0.01 cs" in msg
    assert f"steps of the {engine} engine" in msg and "steps of dt = " not in msg
