"""The side walls' tangential dashpot as its own setting (``wall_tangential_factor``, D̃_t/D_t).

The paper multiplies both dashpots of the side walls by the wall factor; the setting changes the
tangential one alone. Checked: the soft engine's side-wall collision against the closed form of the
linear contact (tangential motion decouples from the normal one, so v_t decays as exp(−D̃_t t) for
the contact's duration t_c,w), the event engine's rule against the same closed form, and that an
unset factor is the paper's model (same rules, same run keys).
"""

from __future__ import annotations

import dataclasses
import math

import pytest

from vibrobed import ConfigError, RunConfig
from vibrobed.config import keyed
from vibrobed.contact.model import ContactModel
from vibrobed.contact.params import ContactParameters
from vibrobed.container import Container
from vibrobed.engines.event import kernels as ev
from vibrobed.engines.event.simulation import EventSimulation, collision_rules
from vibrobed.engines.registry import make_engine
from vibrobed.runner.protocol import Runner, preparation_key
from vibrobed.study.collide import collide


@pytest.mark.parametrize("factor", [0.0, 1.0, 5.0, None])
def test_soft_side_wall_collision_keeps_the_closed_form_tangential_factor(factor):
    """A grain hits a side wall at v_n = 1, v_t = 1 in the soft engine (``collide``, t_c,w resolved in about
    7000 steps): v_t leaves × exp(−f D_t t_c,w). The event engine's rule is that closed form. Tolerance:
    relative 5e-4, the decay of v_t over one step (f D_t dt = 5e-4 at f = 20), since the contact's end is
    found to within a step."""
    p = ContactParameters.from_restitution(0.9, 0.01, 20.0, wall_tangential_factor=factor)
    f = 20.0 if factor is None else factor
    out = collide(ContactModel(contact_time=0.01, wall_tangential_factor=factor), partner="side", speed=1.0,
                  tangential=1.0)
    t_w, _ = p.side_wall_contact()
    closed = math.exp(-f * p.tangential_dissipation * t_w)
    assert 1.0 - out["dvt_over_vn"] == pytest.approx(closed, rel=5e-4)
    assert collision_rules(p).side_tangential == pytest.approx(closed, rel=1e-12)
    # the normal restitution is the wall factor's, whatever the tangential factor
    assert out["eps"] == pytest.approx(collision_rules(p).side_normal, abs=1e-3)


def test_event_side_wall_without_tangential_dashpot_keeps_the_sliding_speed():
    """With f = 0 a grain's velocity along the wall is unchanged by the collision (exactly: × 1.0)."""
    rules = collision_rules(ContactParameters.from_restitution(0.9, 0.01, 20.0, wall_tangential_factor=0.0))
    sim = EventSimulation([[5.0, 50.0]], [[-1.0, 0.4]], rules=rules, container=Container(100.0), dt=0.05,
                          gravity=0.0)
    sim.advance(100)
    assert sim.totals[2] == 1
    assert sim.velocities[0, 1] == 0.4
    assert sim.velocities[0, 0] == pytest.approx(rules.side_normal, abs=1e-12)


def test_unset_factor_is_the_papers_model():
    """Unset, the factor is the wall factor: the same constants and rules, and no run or preparation key changes
    (runs made before the setting existed keep their directories)."""
    a = ContactParameters.from_restitution(0.9, 0.001, 20.0)
    b = ContactParameters.from_restitution(0.9, 0.001, 20.0, wall_tangential_factor=20.0)
    assert collision_rules(a) == collision_rules(b)
    sb = b.summary()
    assert sb.pop("wall_tangential_factor") == 20.0 and "wall_tangential_factor" not in a.summary()
    assert a.summary() == sb
    cfg = RunConfig()
    assert "wall_tangential_factor" not in keyed(cfg.to_dict())
    set0 = cfg.replace(wall_tangential_factor=0.0)
    assert set0.key() != cfg.key() and preparation_key(set0) != preparation_key(cfg)
    m = ContactModel(wall_tangential_factor=0.0).summary()
    assert m["D_t_side_wall"] == 0.0 and m["D_n_side_wall"] == ContactModel().summary()["D_n_side_wall"] > 0


@pytest.mark.parametrize("value", [-1.0, math.nan, math.inf, "x"])
def test_bad_factor_is_refused_naming_the_field(value):
    with pytest.raises(ConfigError, match="^wall_tangential_factor:"):
        RunConfig(wall_tangential_factor=value)
    if isinstance(value, float):
        with pytest.raises(ValueError, match="wall_tangential_factor"):
            dataclasses.replace(ContactModel(), wall_tangential_factor=value)


@pytest.mark.parametrize("factor", [0.0, 3.0])
def test_the_setting_reaches_both_engines_through_the_protocol(factor):
    """A RunConfig's factor is what the soft kernels and the event engine's side-wall rule get (a keyword dropped
    between the config and the engines would leave the paper's 20 there)."""
    p = ContactParameters.from_restitution(0.9, 0.001, 20.0)
    pos = [[5.0, 5.0], [9.0, 5.0]]
    soft = Runner(RunConfig(contact_time=0.001, wall_tangential_factor=factor))
    sim = make_engine(soft.config, pos, soft.shaken, 1e-5)
    assert sim._params.side_factor_t == factor and sim._params.side_factor == 20.0
    event = Runner(RunConfig(engine="event", contact_time=0.001, wall_tangential_factor=factor))
    esim = make_engine(event.config, pos, event.shaken, 1e-3)
    t_w, _ = p.side_wall_contact()
    assert esim.P[ev.P_TAN_W] == pytest.approx(math.exp(-factor * p.tangential_dissipation * t_w), rel=1e-12)
    assert esim.P[ev.P_EPS_W] == pytest.approx(p.side_wall_contact()[1], rel=1e-12)
