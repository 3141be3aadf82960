"""The event engine through the protocol: resume bit-identical, the CLI, the config switch."""

from __future__ import annotations

import json

import numpy as np
import pytest

from vibrobed.config import ConfigError, RunConfig, step_budget
from vibrobed.engines.event.kernels.layout import ST_REST
from vibrobed.engines.registry import make_engine
from vibrobed.runner.protocol import Runner, run

FAST = dict(engine="event", contact_time=0.001, n_grains=30, width=6.0, periods=3, transient=1, settle_time=50.0,
            compaction_taps=2)


def test_resume_is_bit_identical(tmp_path):
    """Checkpoint after 2 of 4 periods, restore into a fresh Runner and finish: every number of the result and
    the final state equal those of the uninterrupted run (the queue is rebuilt from the state at every chunk).
    Grains come to rest every period (resting contacts), so the checkpoint is taken while some rest, and the
    summary's rest share counts them."""
    c = RunConfig(**FAST)
    whole = Runner(c)
    whole.prepare(tmp_path / "prep")
    while not whole.done():
        whole.advance_period()
    assert whole.sim.rests > 30 and whole.sim.totals[5] >= 3  # comings to rest, lift-offs
    first = Runner(c)
    first.prepare(tmp_path / "prep")
    first.advance_period()
    first.advance_period()
    first.checkpoint(tmp_path / "ck.npz")
    assert (first.sim.st[:, ST_REST] != 0.0).any()
    # a checkpoint written before a later setting existed (no key for it) restores; one of a run made with the
    # TC model alone (no event_resting key: it predates resting contacts) is refused
    old = dict(np.load(tmp_path / "ck.npz"))
    cfg = json.loads(str(old["config"]))
    for drop, ok in (("wall_tangential_factor", True), ("event_resting", False)):
        np.savez(tmp_path / f"old-{drop}.npz", **(old | {"config": np.array(json.dumps(
            {k: v for k, v in cfg.items() if k != drop}))}))
        if ok:
            Runner(c).restore(tmp_path / f"old-{drop}.npz")
        else:
            with pytest.raises(ValueError, match="belongs to another config"):
                Runner(c).restore(tmp_path / f"old-{drop}.npz")
    second = Runner(c)
    second.restore(tmp_path / "ck.npz")
    while not second.done():
        second.advance_period()
    assert np.array_equal(whole.sim.st, second.sim.st)
    assert np.array_equal(whole.sim.tlast, second.sim.tlast)
    a = {k: v for k, v in whole.result().summary.items() if not k.endswith("_s")}
    b = {k: v for k, v in second.result().summary.items() if not k.endswith("_s")}
    assert a == b
    assert a["events"] > 0 and 0.0 <= a["tc_elastic_fraction"] <= 1.0 and a["engine"] == "event"
    assert a["rest_fraction"] == pytest.approx(whole.sim.rests / whole.sim.collisions)


def test_cli_event_run(tmp_path, capsys):
    """``vibrobed run --engine event --tc 0.001 --periods 5`` (smaller bed) writes a result with the event keys."""
    from vibrobed.cli.main import main

    out = tmp_path / "run"
    args = ["run", "--engine", "event", "--tc", "0.001", "--periods", "5", "--transient", "1", "--grains", "30",
            "--width", "6", "--out", str(out), "--json", "--quiet"]
    assert main(args) == 0
    s = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert s["engine"] == "event" and s["events"] > 0 and s["events_per_s"] > 0
    assert s["periods"] == 5 and np.isfinite(s["J"]) and s["h_cm"] > 0
    assert (out / "result.nc").exists()


def test_engine_switch_keeps_keys_and_refuses_other_models():
    """engine = soft is a later default: run keys of existing configs do not change; the event engine refuses
    models it does not implement; its steps per period do not depend on t_c."""
    base = RunConfig()
    assert "engine" not in json.dumps(base.key()) and base.key() == RunConfig(engine="soft").key()
    assert RunConfig(engine="event").key() != base.key()
    with pytest.raises(ConfigError, match="contact_law"):
        RunConfig(engine="event", contact_law="hertz")
    with pytest.raises(ConfigError, match="diameter_spread"):
        RunConfig(engine="event", diameter_spread=0.05)
    b1 = step_budget(RunConfig(engine="event", contact_time=1e-3))
    b2 = step_budget(RunConfig(engine="event", contact_time=1e-5))
    assert b1["steps_per_period"] == b2["steps_per_period"] == 20
    assert b1["max_events"] == 200 * 10**8
    assert step_budget(RunConfig(contact_time=1e-3))["steps_per_period"] > 10_000
    # the event engine's own preparation counts as HARD_PREPARATION_PERIODS periods of its steps, not the soft
    # preparation's steps at dt = 0.01 cs / 50 (millions)
    from vibrobed.engines.event.kind import HARD_PREPARATION_PERIODS

    hard = step_budget(RunConfig(engine="event", contact_time=1e-3, event_preparation="hard"))
    assert abs(hard["preparation"] - HARD_PREPARATION_PERIODS * 20) <= 1 and hard["preparation"] < b1["preparation"] / 1000  # ceil of exp(log)


def test_event_run_matches_soft_preparation(tmp_path):
    """The event run starts from the soft engine's bed at max(t_c, 0.01 cs): its rest height is that bed's to
    within the separation and the opened gap (≈ 1e-4 d0 per layer of a 5-layer bed: 1e-3 mm)."""
    ev = run(RunConfig(**FAST), prepared_dir=tmp_path)
    soft = run(RunConfig(**{**FAST, "engine": "soft", "contact_time": 0.01}), prepared_dir=tmp_path)
    assert ev["h_cm0"] == pytest.approx(soft["h_cm0"], abs=1e-3)


def test_tc_duration_setting():
    """event_tc_time sets the TC model's duration (the resting rule's t_c too); unset it is the run's t_c, and
    run keys do not change."""
    pos = [[5.0, 5.0], [9.0, 5.0]]
    for tc_time, expect in ((None, 0.001), (1e-5, 1e-5)):
        r = Runner(RunConfig(engine="event", contact_time=0.001, event_tc_time=tc_time))
        sim = make_engine(r.config, pos, r.shaken, 1e-3)
        assert sim.tc_time == expect and sim.P["tc"] == expect
    assert RunConfig(engine="event", event_tc_time=None).key() == RunConfig(engine="event").key()
    assert RunConfig(engine="event", event_tc_time=1e-5).key() != RunConfig(engine="event").key()
    with pytest.raises(ConfigError, match="^event_tc_time:"):
        RunConfig(engine="event", event_tc_time=-1.0)


def test_the_readme_event_run_finishes():
    """The README's `vibrobed run --engine event --tc 0.001` (the paper's bed, 20 + 180 periods, seed 0): it ran
    into a storm of 10⁸ bottom collisions at one instant in period 179, where the round-off of ω t outgrew the
    root tolerance (test_event_resting.py has the grain itself; the clock now reduces the phase exactly,
    test_event_clock.py). The whole run must finish, and collide: every grain lands at least once a period, so
    at least 100 × 200 collisions (seeds 0–9 have 3.5e4–2.8e5)."""
    s = run(RunConfig(engine="event", contact_time=0.001)).summary
    assert s["periods"] == 180 and s["engine"] == "event" and s["events"] > 100 * 200
    assert np.isfinite(s["J"]) and 0.5 < s["v0"] < 1.5 and s["h_cm"] > 7.0
