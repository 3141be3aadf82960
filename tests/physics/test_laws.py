"""Every contact law through the engine, against its known two-body results (docs/contact-laws.md).

Measured with :func:`vibrobed.study.collide.collide` (dt = t_c/1000, start and end of the
contact interpolated). Tolerances, and why:

* t_c and ε: 1e-3 relative, the precision ``collide`` promises. Interpolating the
  contact's ends is exact to O(dt²) ≈ 1e-6; the largest error left is the end of a
  linear contact, where the dashpot's force jumps to zero within one step (about
  2 μ dt, kept below 5e-4 by collide's choice of dt). A wrong reduced mass would be off
  by sqrt(2), the Hertz wall stiffness without its sqrt(2) by 7 % in t_c.
* Hertz t_c ∝ v^{-1/5}: the ratio over a factor 16 in speed, to 1e-3.
* Coulomb friction (Walton): a sliding impact changes the centres' relative tangential
  velocity by μ (1 + ε) v_n when the cap binds throughout. It does not bind during the
  first moments, while the tangential spring loads up to μ F_n (about μ D_n v_n / (K_t v_t)
  of the contact: 0.1 % on the bottom here), so the viscous tangential dashpot is off
  (it would hold F_t below the cap, by design of the Cundall–Strack rule) and the normal
  force clipped (so that ∫|F_n| = ∫F_n). Bottom: 0.2 %; a pair: 0.5 %, since its normal
  also turns by v_t t_c/d0 = 1.5e-3 rad during the contact.
* A disk sliding on the bottom without spin ends rolling at 2/3 of its speed, whatever
  μ: 1 %, for the small oscillation of the tangential spring left in the rolling state.
"""

import math

import numpy as np
import pytest

from vibrobed import Container, Simulation
from vibrobed.contact.model import ContactModel
from vibrobed.contact.registry import LAW_NAMES
from vibrobed.study.collide import collide

LAWS = list(LAW_NAMES)


@pytest.mark.parametrize("law", LAWS)
@pytest.mark.parametrize("partner", ["grain", "bottom", "side"])
def test_contact_time_and_restitution(law, partner):
    m = ContactModel(law=law, contact_time=0.01, restitution=0.9)
    out = collide(m, partner, speed=1.0)
    assert out["t_c"] == pytest.approx(out["t_c_expected"], rel=1e-3)
    assert out["eps"] == pytest.approx(out["eps_expected"], rel=1e-3)
    if partner == "grain":  # the pair is what (ε, t_c) were built from
        assert out["t_c_expected"] == pytest.approx(0.01, rel=1e-9)
        assert out["eps_expected"] == pytest.approx(0.9, rel=1e-9)


def test_linear_walls_are_the_papers():
    s = ContactModel(contact_time=0.01).summary()
    # docs/event-engine.md quotes these for ε = 0.9 and wall factor 20
    assert s["t_c_wall"] / s["t_c"] == pytest.approx(1.41382, rel=1e-5)
    assert s["eps_wall"] == pytest.approx(0.92823, rel=1e-5)
    assert s["t_c_side_wall"] / s["t_c"] == pytest.approx(1.60522, rel=1e-5)
    assert s["eps_side_wall"] == pytest.approx(0.18429, rel=1e-4)


def test_hertz_contact_time_scales_as_v_to_the_minus_one_fifth():
    m = ContactModel(law="hertz", contact_time=0.01, reference_velocity=1.0)
    slow, fast = collide(m, "grain", 0.25), collide(m, "grain", 4.0)
    assert slow["t_c"] / fast["t_c"] == pytest.approx(16 ** 0.2, rel=1e-3)
    assert slow["eps"] == pytest.approx(0.9, rel=1e-3) and fast["eps"] == pytest.approx(0.9, rel=1e-3)
    s = m.summary()
    assert s["t_c_pair_at_ref_v_ref"] == pytest.approx(0.01, rel=1e-9)
    # the wall is sqrt(2) stiffer and the grain's mass twice the pair's reduced mass: t_c × (2/sqrt 2)^{2/5}
    assert s["t_c_wall"] / s["t_c"] == pytest.approx(2 ** 0.2, rel=1e-9)


# with rotation the rule is the same while the contact slides throughout (the slip changes by 3 Δv_t for a disk,
# at most 3 × 0.5 × 1.9 < 3 here); without rotation the friction model is a kernel variant that the rest of the
# default suite does not compile (about 20 CPU-s of a cold suite), so that run is marked slow
@pytest.mark.parametrize("rotation", [True, pytest.param(False, marks=pytest.mark.slow)])
@pytest.mark.parametrize("partner,tol", [("bottom", 2e-3), ("grain", 5e-3)])
@pytest.mark.parametrize("mu", [0.2, 0.5])
def test_sliding_impact_changes_tangential_velocity_by_mu_one_plus_eps(partner, tol, mu, rotation):
    m = ContactModel(contact_time=0.001, friction=mu, tangential_ratio=0.0, clip_normal=True, rotation=rotation)
    out = collide(m, partner, speed=1.0, tangential=3.0)
    assert out["dvt_over_vn"] == pytest.approx(mu * (1.0 + out["eps"]), rel=tol)
    # without the cap (μ large) the contact sticks: the change is then set by the spring, not μ
    stuck = collide(ContactModel(contact_time=0.001, friction=50.0, tangential_ratio=0.0, clip_normal=True,
                                 rotation=rotation), partner, speed=1.0, tangential=3.0)
    assert stuck["dvt_over_vn"] < 50.0 * (1.0 + stuck["eps"]) / 10


@pytest.mark.parametrize("mu", [0.2, 0.6])
def test_sliding_disk_ends_rolling_at_two_thirds(mu):
    m = ContactModel(contact_time=0.01, friction=mu, rotation=True)
    v0 = 2.0
    # resting on the bottom (static overlap g/K), sliding without spin, under gravity
    k = m.constants()["kn_wall"]
    sim = Simulation([[5.0, 1.0 - 1.0 / k]], [[v0, 0.0]], contact=m, container=Container(400.0), dt=0.01 / 50,
                     gravity=1.0)
    t_slide = v0 / (3 * mu * 1.0)  # sliding lasts v0 / (3 μ g) for a solid disk
    sim.advance(int(3 * t_slide / sim.dt))
    vx = sim.velocities[0, 0]
    w = sim.angular_velocities[0]
    assert vx == pytest.approx(2 * v0 / 3, rel=1e-2)
    assert w * 1.0 == pytest.approx(-vx, rel=1e-2)  # rolling: ω R = −v


def _gas(law):
    rng = np.random.default_rng(4)
    n = 16
    pos = np.c_[np.linspace(3, 37, n), rng.uniform(3, 37, n)]
    vel = rng.normal(0, 1.0, (n, 2))
    m = ContactModel(law=law, contact_time=0.01, restitution=1.0)
    return Simulation(pos, vel, contact=m, container=Container(40.0), dt=0.01 / 50, gravity=0.0)


@pytest.mark.parametrize("law", LAWS)
def test_energy_is_conserved_without_dissipation(law):
    # ε = 1: no dashpot, Walton–Braun unloads along its loading line. Gear-5 at dt = t_c/50
    # conserves the energy of a contact to ~1e-5; 1e-3 over some 100 contacts.
    sim = _gas(law)
    e0 = sim.kinetic_energy()
    hits = 0
    for _ in range(300):
        st = sim.advance(200)
        hits += st.rebuilds
    if sim.last.contacts == 0:
        assert sim.kinetic_energy() == pytest.approx(e0, rel=1e-3)
    assert hits > 10  # grains moved and met


def test_hertz_needs_a_usable_reference_velocity():
    with pytest.raises(ValueError, match="reference_velocity"):
        ContactModel(law="hertz", reference_velocity=0.0).constants()
    assert math.isfinite(ContactModel(law="hertz", reference_velocity=3.0).constants()["kn"])
