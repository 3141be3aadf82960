"""The engine contract: both engines behind one interface, built by one factory, restored from 0.2 files.

The checkpoints in ``tests/data/checkpoint_0.2_*.npz`` were written by vibrobed 0.2.0 (the
layout before the engine contract) after 3 of 5 periods of the configs below; restoring one
and finishing the run must give the very numbers of an uninterrupted run of this version.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from vibrobed import ENGINE_NAMES, ConfigError, Container, Engine, RunConfig, from_mapping, make_engine
from vibrobed.config import read_toml
from vibrobed.engines.registry import engine_kind
from vibrobed.runner.protocol import Runner
from vibrobed.runner.results import ENGINE_KEYS

DATA = Path(__file__).parent.parent / "data"
SMALL = dict(n_grains=20, width=6.0, periods=4, transient=1, settle_time=60.0, compaction_taps=2, seed=3)
CONFIGS_0_2 = {
    "soft": RunConfig(**SMALL, contact_time=0.05),
    "soft_friction": RunConfig(**SMALL, contact_time=0.05, friction_coefficient=0.5, rotation=True),
    "event": RunConfig(**SMALL, engine="event", contact_time=0.001, event_prepare_contact_time=0.05),
}


def _bed(engine_name: str):
    c = RunConfig(**SMALL, engine=engine_name, contact_time=0.05 if engine_name == "soft" else 0.001,
                  event_prepare_contact_time=0.05)
    r = Runner(c)
    r.prepare()
    return c, r


@pytest.mark.parametrize("name", ENGINE_NAMES)
def test_each_engine_meets_the_contract(name):
    c, r = _bed(name)
    assert isinstance(r.sim, Engine)
    kind = engine_kind(name)
    assert kind.NAME == name and set(kind.SETTINGS) <= set(RunConfig.__dataclass_fields__)
    assert set(r.sim.diagnostics()) <= set(ENGINE_KEYS)
    r.sim.advance(r.nper)
    assert r.sim.time == pytest.approx(r.shaken.period) and r.sim.positions.shape == (c.n_grains, 2)


@pytest.mark.parametrize("name", ENGINE_NAMES)
def test_state_round_trip_through_the_factory(name):
    """get_state of one engine, set_state into a fresh one from make_engine: the two go on identically."""
    c, r = _bed(name)
    a = r.sim
    a.advance(r.nper // 2)
    b = make_engine(c, r.rest_positions, r.shaken, r.dt)
    b.set_state(a.get_state())
    a.advance(r.nper)
    b.advance(r.nper)
    assert np.array_equal(a.positions, b.positions) and np.array_equal(a.velocities, b.velocities)
    assert a.averages() == b.averages() and a.diagnostics() == b.diagnostics()


@pytest.mark.parametrize("name", sorted(CONFIGS_0_2))
def test_a_0_2_checkpoint_restores_and_finishes_bit_identically(name):
    c = CONFIGS_0_2[name]
    whole = Runner(c)
    whole.prepare()
    while not whole.done():
        whole.advance_period()
    resumed = Runner(c)
    resumed.restore(DATA / f"checkpoint_0.2_{name}.npz")
    assert resumed.period == 3
    while not resumed.done():
        resumed.advance_period()
    a, b = whole.result().summary, resumed.result().summary
    for k in ("wall_time_s", "steps_per_s", "events_per_s", "settle_wall_s"):
        a.pop(k), b.pop(k)
    # a 0.2 checkpoint written during the measurement has no fine blocks: the unbiased J's keys stay undefined
    # (4 periods make 2 blocks, too few for Ĵ²'s pairs one block apart in the whole run too)
    unbiased = ("J2_u", "J_u", "J2_u_p", "J2_u_sem", "J2_u_2B", "roll", "roll_sem")
    assert a["roll"] is not None and all(b.pop(k) is None for k in unbiased)
    assert {k: v for k, v in a.items() if k not in unbiased} == b
    assert np.array_equal(whole.sim.positions, resumed.sim.positions)


def test_a_checkpoint_of_another_config_is_refused():
    with pytest.raises(ValueError, match="belongs to another config"):
        Runner(CONFIGS_0_2["soft"].replace(seed=4)).restore(DATA / "checkpoint_0.2_soft.npz")


def test_an_engine_table_in_toml_is_its_flat_settings(tmp_path):
    f = tmp_path / "c.toml"
    f.write_text('engine = "event"\ncontact_time = 0.001\n[event]\nresting = false\nsamples_per_period = 500\n')
    c = read_toml(f)
    assert c == RunConfig(engine="event", contact_time=0.001, event_resting=False, event_samples_per_period=500)
    assert c.key() == from_mapping({"engine": "event", "contact_time": 0.001, "event_resting": False,
                                    "event_samples_per_period": 500}).key()
    with pytest.raises(ConfigError, match=r"event\.rest: unknown setting of the event engine"):
        from_mapping({"event": {"rest": False}})
    with pytest.raises(ConfigError, match="given twice"):
        from_mapping({"event_resting": True, "event": {"resting": False}})


def test_the_event_engine_refuses_what_it_cannot_run():
    with pytest.raises(ConfigError, match="clip_normal: the event engine supports the linear law for equal, unclipped"):
        RunConfig(engine="event", clip_normal=True)
    assert RunConfig(engine="event", contact_time=0.001, friction_coefficient=0.5, rotation=True).rotation  # rough disks


def test_make_engine_builds_the_configured_engine():
    box = Container(26.0)
    pos = np.array([[5.0, 1.5], [9.0, 1.5]])
    soft = make_engine(RunConfig(), pos, box, 2e-4)
    event = make_engine(RunConfig(engine="event", contact_time=0.001), pos, box, 0.01)
    assert type(soft).__module__.startswith("vibrobed.engines.soft")
    assert type(event).__module__.startswith("vibrobed.engines.event")
    with pytest.raises(ValueError, match="unknown engine"):
        engine_kind("lattice")
