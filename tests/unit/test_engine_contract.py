"""The engine contract: every engine behind one interface, built by one factory, restored from 0.2 files.

The checkpoints in ``tests/data/checkpoint_0.2_*.npz`` were written by vibrobed 0.2.0 (the
layout before the engine contract) after 3 of 5 periods of the configs below; restoring one gives the
file's state, and, on a machine whose arithmetic settles the bed 0.2 settled, finishing the run must give
the very numbers of an uninterrupted run of this version.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from vibrobed import ENGINE_NAMES, ConfigError, Container, Engine, RunConfig, from_mapping, make_engine
from vibrobed.config import read_toml
from vibrobed.engines.registry import engine_kind
from vibrobed.runner.checkpoint import write as write_checkpoint
from vibrobed.runner.protocol import Runner
from vibrobed.runner.results import ENGINE_KEYS

DATA = Path(__file__).parent.parent / "data"
SMALL = dict(n_grains=20, width=6.0, periods=4, transient=1, settle_time=60.0, compaction_taps=2, seed=3)
CONFIGS_0_2 = {
    "soft": RunConfig(**SMALL, contact_time=0.05),
    "soft_friction": RunConfig(**SMALL, contact_time=0.05, friction_coefficient=0.5, rotation=True),
    "event": RunConfig(**SMALL, engine="event", contact_time=0.001, event_prepare_contact_time=0.05),
}


# what an engine needs beyond the small bed: the moreau engine, Coulomb friction (it refuses the viscous law)
OWN = {"moreau": dict(friction_coefficient=0.5, rotation=True, moreau_prepare_contact_time=0.05,
                      moreau_steps_per_period=400)}


def _bed(engine_name: str):
    c = RunConfig(**SMALL, engine=engine_name, contact_time=0.05 if engine_name == "soft" else 0.001,
                  event_prepare_contact_time=0.05, **OWN.get(engine_name, {}))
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


TIMINGS = ("wall_time_s", "steps_per_s", "events_per_s", "settle_wall_s")
# a 0.2 checkpoint written during the measurement has no fine blocks: the unbiased J's keys stay undefined
# (4 periods make 2 blocks, too few for Ĵ²'s pairs one block apart in the whole run too)
UNBIASED = ("J2_u", "J_u", "J2_u_p", "J2_u_sem", "J2_u_2B", "roll", "roll_sem")


def _finish(runner) -> dict:
    while not runner.done():
        runner.advance_period()
    s = runner.result().summary
    return {k: v for k, v in s.items() if k not in TIMINGS}


@pytest.mark.parametrize("name", sorted(CONFIGS_0_2))
def test_a_0_2_checkpoint_restores_and_finishes_bit_identically(name, tmp_path):
    c = CONFIGS_0_2[name]
    path = DATA / f"checkpoint_0.2_{name}.npz"
    with np.load(path) as z:
        saved = {k: z[k] for k in z.files}
    resumed = Runner(c)
    resumed.restore(path)
    assert resumed.period == 3 and resumed.h_cm0 == saved["h_cm0"]
    assert np.array_equal(resumed.rest_positions, saved["rest_positions"])
    # the engine's state is the file's, array for array (the event engine's spin column, new in 0.3, is zero)
    for k, v in resumed.sim.get_state().items():
        v, w = np.asarray(v), saved[k]
        if k == "ev_st":
            assert not v[:, w.shape[1]:].any()
            v = v[:, :w.shape[1]]
        assert np.array_equal(v, w), k
    whole = Runner(c)
    whole.prepare()
    if np.array_equal(whole.rest_positions, saved["rest_positions"]):
        # this machine reproduces 0.2's arithmetic: the restored run must end where an uninterrupted one does
        a, b = _finish(whole), _finish(resumed)
        assert a["roll"] is not None and all(b.pop(k) is None for k in UNBIASED)
        assert {k: v for k, v in a.items() if k not in UNBIASED} == b
        assert np.array_equal(whole.sim.positions, resumed.sim.positions)
        return
    # the soft kernels' fast-math arithmetic is compiled for the CPU, so another CPU settles another bed than the
    # one 0.2 wrote (the event engine's bed is the soft one's); then the restored run must go on as any run of this
    # version does: a checkpoint written a period later resumes and finishes bit-identically to it
    resumed.advance_period()
    write_checkpoint(resumed, tmp_path / "ckpt.npz")
    again = Runner(c)
    again.restore(tmp_path / "ckpt.npz")
    a, b = _finish(resumed), _finish(again)
    assert {k: v for k, v in a.items() if k not in UNBIASED} == {k: v for k, v in b.items() if k not in UNBIASED}
    assert np.array_equal(resumed.sim.positions, again.sim.positions)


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
    moreau = make_engine(RunConfig(engine="moreau", contact_time=0.001, friction_coefficient=0.5), pos, box, 0.01)
    assert type(soft).__module__.startswith("vibrobed.engines.soft")
    assert type(event).__module__.startswith("vibrobed.engines.event")
    assert type(moreau).__module__.startswith("vibrobed.engines.moreau")
    with pytest.raises(ValueError, match="unknown engine"):
        engine_kind("lattice")
