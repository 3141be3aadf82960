"""The contact-dynamics engine against closed forms: free flight and bounces, Coulomb sliding and the 2/3 rolling end
state, Walton's oblique impact, elastic collisions, and resting packings held or not as statics says.

Tolerances: a Moreau–Jean step flies a grain exactly under a constant acceleration (q⁺ = q + h v⁻ + h² a/2), and an
impact is taken at the first step whose midpoint is in contact, so a contact's time is known to one step h; a
lasting sliding contact decelerates by exactly μ g h a step. Each tolerance below says which of these it allows.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from vibrobed import ConfigError, RunConfig
from vibrobed.container import Container
from vibrobed.engines.moreau.simulation import ImpactRules, MoreauError, MoreauSimulation
from vibrobed.runner.checkpoint import write as write_checkpoint
from vibrobed.runner.protocol import Runner

BOX = Container(26.0)


def rough(eps=0.9, mu=0.5, b=0.0):
    return ImpactRules(eps, eps, eps, mu, mu, mu, b, b, b)


def test_a_bouncing_disk_meets_the_floor_when_free_flight_says():
    """Dropped from 5 mm above contact with ε = 0.8: impacts at t1 = √(2h0/g), then every 2 ε^k v1/g later."""
    h = 1e-3
    s = MoreauSimulation([[5.0, 6.0]], rules=ImpactRules.smooth(0.8), container=BOX, dt=h)
    ups, prev = [], 0.0
    for _ in range(16000):
        s.advance(1)
        if s.v[0, 1] > 0.0 >= prev:
            ups.append(s.time)
        prev = s.v[0, 1]
    t1 = math.sqrt(10.0)
    expected = [t1, t1 + 1.6 * t1, t1 + 1.6 * t1 + 1.28 * t1]
    assert np.allclose(ups[:3], expected, atol=2 * h)  # each impact within a step (two: start and end of its step)


def test_a_sliding_disk_stops_where_coulomb_says():
    """No rotation, μ = 0.3 at the bottom, v0 = 2 mm/cs: it decelerates at μ g and stops after v0²/(2 μ g)."""
    h = 1e-3
    s = MoreauSimulation([[3.0, 1.0]], [[2.0, 0.0]], rules=rough(mu=0.3), container=BOX, dt=h)
    s.advance(int(1.0 / h))
    assert s.v[0, 0] == pytest.approx(2.0 - 0.3, abs=1e-9)  # exactly μ g h a step
    s.advance(int(10.0 / h))
    assert abs(s.v[0, 0]) < 1e-12 and s.v[0, 1] == pytest.approx(0.0, abs=1e-9)  # stopped (to the solve's round-off)
    assert s.x[0, 0] - 3.0 == pytest.approx(4.0 / 0.6, abs=2.0 * h * 2.0)  # the stop within a step's travel
    assert abs(s.x[0, 1] - 1.0) < 1e-9  # it stays on the floor


def test_a_sliding_disk_that_can_rotate_ends_rolling_at_two_thirds_of_its_speed():
    """A disk (I = m R²/2) launched sliding, not spinning: friction slows it and spins it up until it rolls, at
    v0/3 μ g, with v = 2 v0/3 and ω R = −v; then it rolls on at that speed."""
    h = 1e-3
    s = MoreauSimulation([[3.0, 1.0]], [[1.5, 0.0]], rules=rough(mu=0.2), container=BOX, dt=h, rotation=True)
    s.advance(int(1.5 / (3 * 0.2) / h) + 200)
    assert s.v[0, 0] == pytest.approx(1.0, abs=1e-6)  # the rolling end state, reached exactly within a step
    assert s.w[0] * 1.0 == pytest.approx(-1.0, abs=1e-6)
    s.advance(2000)
    assert s.v[0, 0] == pytest.approx(1.0, abs=1e-6)  # rolling without slip costs nothing


@pytest.mark.parametrize("vt, sticks", [(0.2, True), (3.0, False)])
def test_an_oblique_impact_on_the_floor_follows_walton(vt, sticks):
    """A disk hits the floor at v_n = 1 mm/cs with slip; ε = 0.9, μ = 0.4, β0 = 0.5, rotation, no gravity.
    Sticking (small slip): the contact point's slip reverses to −β0 of itself. Sliding: the tangential velocity
    changes by μ (1 + ε) v_n and the spin by 2 μ (1 + ε) v_n / R (a disk, m R² / I = 2)."""
    s = MoreauSimulation([[10.0, 1.0 + 1e-4]], [[vt, -1.0]], rules=rough(eps=0.9, mu=0.4, b=0.5), container=BOX,
                         dt=1e-4, gravity=0.0, rotation=True)
    s.advance(10)
    assert s.v[0, 1] == pytest.approx(0.9, abs=1e-12)
    slip = s.v[0, 0] + s.w[0] * 1.0  # the contact point's velocity along x
    if sticks:
        assert slip == pytest.approx(-0.5 * vt, abs=1e-12)
        assert abs(vt - s.v[0, 0]) < 0.4 * 1.9  # inside the cone
    else:
        assert s.v[0, 0] == pytest.approx(vt - 0.4 * 1.9, abs=1e-12)
        assert s.w[0] == pytest.approx(-2.0 * 0.4 * 1.9, abs=1e-12)


def test_elastic_frictionless_collisions_keep_the_energy():
    """ε = 1, μ = 0, no gravity: a head-on and an oblique collision of two disks, and the walls; the kinetic energy
    is kept to round-off (a binary impact is solved exactly: u_n⁺ = −u_n⁻)."""
    pos = [[5.0, 10.0], [9.0, 10.7], [15.0, 4.0]]
    vel = [[1.0, 0.0], [-0.5, 0.1], [0.7, -0.9]]
    s = MoreauSimulation(pos, vel, rules=ImpactRules.smooth(1.0), container=BOX, dt=1e-3, gravity=0.0)
    e0 = s.kinetic_energy()
    s.advance(6000)
    assert s.kinetic_energy() == pytest.approx(e0, rel=1e-12)
    assert s.impacts >= 2  # the pair, and the third grain at the floor


def _pocket(mu, rotation):
    """Two touching disks on the floor and one on top of them, at rest."""
    pos = [[10.0, 1.0], [12.0, 1.0], [11.0, 1.0 + math.sqrt(3.0)]]
    return MoreauSimulation(pos, rules=rough(eps=0.9, mu=mu), container=BOX, dt=2e-3, rotation=rotation)


@pytest.mark.parametrize("mu, rotation", [(0.5, False), (0.5, True), (0.0, False), (0.1, True)])
def test_a_pocket_holds_exactly_where_statics_says_it_can(mu, rotation):
    """The engine holds the pocket at rest where an admissible set of contact forces exists, and lets it fall apart
    where none does, as the independent linear programme of :func:`vibrobed.analysis.statics.unbalanced_loads`
    says: held at μ = 0.5 with or without rotation, not when frictionless (the base slides apart) nor at μ = 0.1
    with rotation (the base disks roll apart)."""
    from vibrobed.analysis.statics import unbalanced_loads

    s = _pocket(mu, rotation)
    top = s.x[2, 1]
    statics = unbalanced_loads(s.positions, 1.0, 26.0, mu_pair=mu, mu_bottom=mu, mu_side=mu, rotation=rotation,
                               tol=1e-9)
    can_hold = bool(np.all(statics.unbalanced < 1e-9))
    s.advance(10000)
    if can_hold:
        # at rest: no speed above the solve's tolerance (its share of g h), the top where it was to 1e-8 mm
        assert np.abs(s.v).max() < s.tolerance * 1.0 * s.dt and abs(s.x[2, 1] - top) < 1e-8
    else:
        assert s.x[2, 1] < top - 0.2  # the top disk has come down
    assert can_hold == (mu == 0.5)  # the programme's answers, as worked out by hand for these cases


def test_a_deep_overlap_stops_the_run_and_names_the_pair():
    s = MoreauSimulation([[5.0, 5.0], [6.0, 5.0]], rules=rough(), container=BOX, dt=1e-3)
    with pytest.raises(MoreauError, match="grain 0 and grain 1"):
        s.advance(1)


def test_the_moreau_engine_refuses_viscous_friction_and_other_laws():
    with pytest.raises(ConfigError, match="needs Coulomb friction at every partner; the pairs"):
        RunConfig(engine="moreau")
    with pytest.raises(ConfigError, match="the side walls keep the paper's viscous friction"):
        RunConfig(engine="moreau", friction_coefficient=0.5, wall_friction=math.inf)
    with pytest.raises(ConfigError, match="constant restitution only"):
        RunConfig(engine="moreau", friction_coefficient=0.5, contact_law="hertz")
    assert RunConfig(engine="moreau", friction_coefficient=0.5, rotation=True).engine == "moreau"


SMALL = dict(engine="moreau", n_grains=20, width=6.0, periods=4, transient=1, settle_time=60.0, compaction_taps=2,
             seed=3, contact_time=0.001, moreau_prepare_contact_time=0.05, friction_coefficient=0.5, rotation=True,
             moreau_steps_per_period=400)


def _finish(runner) -> dict:
    while not runner.done():
        runner.advance_period()
    s = runner.result().summary
    return {k: v for k, v in s.items() if k not in ("wall_time_s", "steps_per_s", "settle_wall_s")}


def test_a_run_resumed_from_its_checkpoint_ends_bit_identically(tmp_path):
    """The checkpoint keeps the last step's contact impulses (the warm start), so the solves repeat bit for bit."""
    c = RunConfig(**SMALL)
    whole = Runner(c)
    whole.prepare()
    cut = Runner(c)
    cut.prepare()
    cut.advance_period()
    cut.advance_period()
    write_checkpoint(cut, tmp_path / "ckpt.npz")
    resumed = Runner(c)
    resumed.restore(tmp_path / "ckpt.npz")
    a, b = _finish(whole), _finish(resumed)
    assert a == b and np.array_equal(whole.sim.positions, resumed.sim.positions)
    assert np.array_equal(whole.sim.angular_velocities, resumed.sim.angular_velocities)
    assert math.isfinite(a["h_cm"]) and a["h_cm"] > a["h_cm0"]  # it was shaken (α = 2 lifts the bed)


def test_the_impulses_never_raise_the_kinetic_energy():
    """A dense gas of rough disks (ε = 0.9, μ = 0.5, rotation) without gravity in a closed box: the energy changes only
    at contacts, and every step's impulses must lower it or keep it. Newton's law at simultaneous impacts alone can
    raise it (it did, in shaken beds); the engine then solves that step's impacts plastic."""
    rng = np.random.default_rng(4)
    gap = 2.001  # a hexagonal packing 0.001 mm apart: many contacts meet at once
    xs, zs = np.meshgrid(np.arange(1.001, 25.0, gap), np.arange(1.001, 16.0, gap * math.sqrt(3.0) / 2.0))
    xs = xs + (np.arange(xs.shape[0])[:, None] % 2) * gap / 2.0
    pos = np.column_stack([xs.ravel(), zs.ravel()])
    pos = pos[pos[:, 0] < 25.0 - 1e-3]
    s = MoreauSimulation(pos, rng.normal(0.0, 1.0, pos.shape), rules=rough(eps=0.9, mu=0.5, b=0.7), container=BOX,
                         dt=2e-3, gravity=0.0, rotation=True)
    e = s.kinetic_energy() + s.rotational_energy()
    for _ in range(1500):
        s.advance(1)
        e1 = s.kinetic_energy() + s.rotational_energy()
        assert e1 <= e * (1.0 + 1e-12)
        e = e1
    assert s.impacts > 500 and s.plastic_steps >= 1  # it collided, and Newton's law would have made energy once


def test_a_polydisperse_bed_runs_with_masses_by_area():
    """w = 0.1: the engine takes the seeded diameters, masses ∝ d² and I = m d²/8, and shakes the bed."""
    c = RunConfig(**{**SMALL, "diameter_spread": 0.1, "periods": 2, "transient": 0})
    r = Runner(c)
    r.prepare()
    d = 2.0 * r.sim.radii
    assert d.min() < 1.95 and d.max() > 2.05 and np.allclose(r.sim.masses, (d / 2.0) ** 2)
    assert np.allclose(r.sim.invi, 8.0 / (r.sim.masses * d * d))
    s = _finish(r)
    assert math.isfinite(s["h_cm"]) and s["h_cm"] > s["h_cm0"]
