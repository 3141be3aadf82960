"""The rough hard-disk collision rule (ε, μ, β0, rotation) against its closed forms and conservation laws, and
β0 derived from the soft model's tangential spring against the soft engine's own collisions.

Tolerances: the rule is a handful of arithmetic operations, so the closed forms hold to round-off (1e-12
relative); the soft engine's β0 differs from the derivation by its first-order spring integration,
2.6/dt_fraction (docs/contact-laws.md), for a pair by its normal turning during the contact, and at
finite μ by the Coulomb cap, which binds where F_n → 0 at a contact's ends.
"""

import math

import numpy as np
import pytest

from vibrobed.contact.model import ContactModel
from vibrobed.contact.params import ContactParameters
from vibrobed.container import Container
from vibrobed.engines.common import contact_parameters
from vibrobed.engines.event import kernels as ev
from vibrobed.engines.event.kernels.rough import rough_pair, rough_wall
from vibrobed.engines.event.simulation import (
    CollisionRules,
    EventSimulation,
    RoughRules,
    collision_rules,
    sticking_restitutions,
)
from vibrobed.study.collide import collide

R, M = 0.5, 1.0
INERTIA = M * R * R / 2.0  # a solid disk


def energy(vx, vz, w):
    return 0.5 * M * (vx * vx + vz * vz) + 0.5 * INERTIA * w * w


def pair_slip(s, nx, nz):
    vxi, vzi, wi, vxj, vzj, wj = s
    return (vxj - vxi) * -nz + (vzj - vzi) * nx - R * (wi + wj)


def pair_vn(s, nx, nz):
    return (s[3] - s[0]) * nx + (s[4] - s[1]) * nz


@pytest.mark.parametrize("mu", [0.2, 0.5])
def test_a_sliding_wall_impact_changes_the_tangential_velocity_by_mu_one_plus_eps(mu):
    eps, vn, vt = 0.8, 1.0, 3.0  # slip 3 − 3 μ (1 + ε) > 0: slides throughout
    vx, vz, w = rough_wall(vt, -vn, 0.0, 0.0, -1.0, R, M, INERTIA, eps, mu, 0.7)
    assert vz == pytest.approx(eps * vn, rel=1e-12)
    assert vt - vx == pytest.approx(mu * (1.0 + eps) * vn, rel=1e-12)
    assert abs(w) == pytest.approx(M * R * mu * (1.0 + eps) * vn / INERTIA, rel=1e-12)  # Δω = R J_t / I


@pytest.mark.parametrize("beta0", [-0.5, 0.0, 0.7, 1.0])
def test_a_sticking_impact_reverses_the_slip_by_beta0(beta0):
    # slow slip, large μ: inside the cone; at a wall and between two grains alike
    vx, vz, w = 0.1, -1.0, 0.3
    after = rough_wall(vx, vz, w, 0.0, -1.0, R, M, INERTIA, 0.9, 10.0, beta0)
    slip = lambda v: -(v[0] * 1.0) - R * v[2]  # noqa: E731 (t = (1, 0) for n = (0, −1))
    assert slip(after) == pytest.approx(-beta0 * slip((vx, vz, w)), rel=1e-12)
    nx, nz = math.cos(0.3), math.sin(0.3)
    before = (0.2, 0.1, 0.4, -0.5, -0.3, -0.2)
    s = rough_pair(*before, nx, nz, R, M, INERTIA, 0.9, 10.0, beta0)
    assert pair_slip(s, nx, nz) == pytest.approx(-beta0 * pair_slip(before, nx, nz), rel=1e-12)
    assert pair_vn(s, nx, nz) == pytest.approx(-0.9 * pair_vn(before, nx, nz), rel=1e-12)


@pytest.mark.parametrize("vt", [0.3, -1.2])
def test_a_sticking_impact_without_tangential_restitution_leaves_a_disk_rolling_at_two_thirds(vt):
    # β0 = 0 ends the slip: a disk without spin leaves the bottom rolling (ω R = −v_t for t = (1, 0)) at 2/3 of its
    # tangential speed, the end state of a sliding disk (m_t = m/3 at a wall: Δv_t = −v_t/3), whatever ε and μ
    for eps, mu in ((0.9, 10.0), (0.5, 1.0)):
        vx, vz, w = rough_wall(vt, -1.0, 0.0, 0.0, -1.0, R, M, INERTIA, eps, mu, 0.0)
        assert vx == pytest.approx(2.0 / 3.0 * vt, rel=1e-12)
        assert w * R == pytest.approx(-vx, rel=1e-12)
        assert vz == pytest.approx(eps, rel=1e-12)


def contact_angular_momentum(s, nx, nz):
    """About the contact point: the spins plus each grain's orbital part (grain i at −R n, j at +R n)."""
    return INERTIA * (s[2] + s[5]) + M * R * (-(nx * s[1] - nz * s[0]) + (nx * s[4] - nz * s[3]))


def test_momentum_is_conserved_and_energy_where_the_rule_is_elastic():
    rng = np.random.default_rng(3)
    for _ in range(200):
        a = rng.uniform(0, 2 * math.pi)
        nx, nz = math.cos(a), math.sin(a)
        before = tuple(rng.normal(size=6))
        if pair_vn(before, nx, nz) >= 0:
            continue
        for eps, mu, beta0, elastic in ((1.0, 0.0, 0.3, True), (1.0, 1e9, 1.0, True), (0.9, 0.5, 0.4, False)):
            s = rough_pair(*before, nx, nz, R, M, INERTIA, eps, mu, beta0)
            np.testing.assert_allclose([s[0] + s[3], s[1] + s[4]], [before[0] + before[3], before[1] + before[4]],
                                       atol=1e-12)
            assert contact_angular_momentum(s, nx, nz) == pytest.approx(contact_angular_momentum(before, nx, nz), abs=1e-12)
            e0 = energy(*before[:3]) + energy(*before[3:])
            e1 = energy(*s[:3]) + energy(*s[3:])
            assert (e1 == pytest.approx(e0, rel=1e-12)) if elastic else e1 < e0


def test_a_receding_pair_or_grain_is_left_alone():
    assert rough_pair(1.0, 0.0, 0.2, -1.0, 0.0, 0.1, -1.0, 0.0, R, M, INERTIA, 0.9, 0.5, 0.4) == (
        1.0, 0.0, 0.2, -1.0, 0.0, 0.1)
    assert rough_wall(0.3, 1.0, 0.5, 0.0, -1.0, R, M, INERTIA, 0.9, 0.5, 0.4) == (0.3, 1.0, 0.5)


def test_the_rule_is_continuous_at_the_edge_of_the_friction_cone():
    # J_t on the sticking branch equals μ J_n at the slip where the two branches meet
    eps, mu, beta0 = 0.9, 0.5, 0.6
    edge = mu * (1.0 + eps) * 3.0 / (1.0 + beta0)  # 1/m_t = 3/m for a disk on a wall
    lo = rough_wall(-edge * (1 - 1e-9), -1.0, 0.0, 0.0, -1.0, R, M, INERTIA, eps, mu, beta0)
    hi = rough_wall(-edge * (1 + 1e-9), -1.0, 0.0, 0.0, -1.0, R, M, INERTIA, eps, mu, beta0)
    np.testing.assert_allclose(lo, hi, rtol=1e-8, atol=1e-8)


@pytest.mark.parametrize("tc", [0.01, 0.001])
def test_beta0_from_the_soft_spring_is_what_the_soft_engine_gives(tc):
    # the models experiment's friction model: μ = 0.5 pairs and walls, ε = 0.9, D_t, K_t = 2/7 K, rotation
    m = ContactModel(contact_time=tc, friction=0.5, rotation=True)
    pair, bottom, side = sticking_restitutions(contact_parameters(m), m.tangential_stiffness_ratio)
    assert pair == pytest.approx(0.7262, abs=1e-4) and bottom == pytest.approx(0.7914, abs=1e-4)
    stiff = ContactModel(contact_time=tc, friction=50.0, rotation=True)  # the cap never binds
    for partner, b0, tol in (("grain", pair, 3e-3), ("bottom", bottom, 1e-3), ("side", side, 1e-4)):
        soft = collide(stiff, partner, speed=1.0, tangential=0.05, dt_fraction=4000)["beta"]
        # 2.6/dt_fraction = 0.00065 of the spring's integration, and for a pair up to 0.002 more from its
        # normal turning during the contact (docs/contact-laws.md)
        assert soft == pytest.approx(b0, abs=tol), partner
        capped = collide(m, partner, speed=1.0, tangential=0.05)["beta"]
        assert capped == pytest.approx(b0, abs=1e-2)  # the cap binds near the contact's ends: within 0.006


# -- the rule in the event engine ------------------------------------------------------------------------------

PAPER = ContactParameters.from_restitution(0.9, 0.01, 20.0)
ROUGH = RoughRules(0.5, 0.4, 0.3, 0.7, 0.8, 0.05, True)
D = 2.0 * R  # the grains of the rule's tests above: R = 0.5 mm, I/m = R²/2 = d²/8


def _still(pos, vel, rough=ROUGH, rules=None, width=20.0, tc=0.0):
    # a still box without gravity: flights are straight lines, and no grain is pressed, so none comes to rest
    return EventSimulation(pos, vel, rules=rules or collision_rules(PAPER), container=Container(width), dt=0.01,
                           diameter=D, gravity=0.0, tc_time=tc, rough=rough)


def test_an_event_pair_collision_is_the_rule():
    before = (0.3, 0.2, 0.0, -0.7, -0.1, 0.0)
    sim = _still([[5.0, 5.0], [6.2, 5.3]], [before[:2], before[3:5]])
    sim.advance(40)  # they meet at t ≈ 0.23 cs, and no grain reaches a wall by 0.4 cs
    assert sim.collisions == 1
    v = sim.velocities
    r = collision_rules(PAPER)
    # the pair's velocities and spins after the collision are those of the rule with the pair's ε, μ, β0 at the
    # contact normal, from the positions where the straight flights touch
    t_hit = _meet_time(np.array([5.0, 5.0]), np.array([6.2, 5.3]), np.array(before[:2]), np.array(before[3:5]))
    pi = np.array([5.0, 5.0]) + t_hit * np.array(before[:2])
    pj = np.array([6.2, 5.3]) + t_hit * np.array(before[3:5])
    n = (pj - pi) / np.linalg.norm(pj - pi)
    want = rough_pair(*before, n[0], n[1], R, 1.0, R * R / 2, r.pair_normal, ROUGH.mu_pair, ROUGH.beta_pair)
    np.testing.assert_allclose([*v[0], sim.angular_velocities[0], *v[1], sim.angular_velocities[1]],
                               [want[0], want[1], want[2], want[3], want[4], want[5]], rtol=1e-9, atol=1e-12)


def _meet_time(pi, pj, vi, vj):
    dp, dv = pj - pi, vj - vi
    a, b, c = dv @ dv, 2 * dp @ dv, dp @ dp - D * D
    return (-b - math.sqrt(b * b - 4 * a * c)) / (2 * a)


@pytest.mark.parametrize("wall", ["bottom", "left", "right"])
def test_an_event_wall_collision_is_the_rule_with_the_walls_own_mu_and_beta0(wall):
    r = collision_rules(PAPER)
    start = {"bottom": ([10.0, 1.5], [3.0, -1.0]), "left": ([1.5, 10.0], [-1.0, 3.0]), "right": ([18.5, 10.0], [1.0, 3.0])}
    pos, vel = start[wall]
    sim = _still([pos], [vel])
    sim.advance(200)  # one wall collision at t = 1 cs, then nothing until the opposite wall
    assert sim.collisions == 1
    n, eps, mu, beta = {"bottom": ((0.0, -1.0), r.bottom_normal, ROUGH.mu_bottom, ROUGH.beta_bottom),
                        "left": ((-1.0, 0.0), r.side_normal, ROUGH.mu_side, ROUGH.beta_side),
                        "right": ((1.0, 0.0), r.side_normal, ROUGH.mu_side, ROUGH.beta_side)}[wall]
    want = rough_wall(vel[0], vel[1], 0.0, *n, R, 1.0, R * R / 2, eps, mu, beta)
    np.testing.assert_allclose([*sim.velocities[0], sim.angular_velocities[0]], want, rtol=1e-12, atol=1e-14)
    assert sim.angular_velocities[0] != 0.0


def test_elastic_perfectly_rough_disks_keep_their_energy_over_many_collisions():
    # ε = 1 at every partner, β0 = 1 and μ unbounded: each collision conserves the kinetic energy of translation and
    # rotation, so the box's total stays at its start to round-off
    rules = CollisionRules.elastic()
    rough = RoughRules(1e12, 1e12, 1e12, 1.0, 1.0, 1.0, True)
    rng = np.random.default_rng(1)
    pos = np.array([[2.0 + 2.0 * (k % 8), 2.0 + 2.0 * (k // 8)] for k in range(32)])
    sim = _still(pos, rng.normal(scale=5.0, size=(32, 2)), rough=rough, rules=rules)
    e0 = sim.kinetic_energy() + sim.rotational_energy()
    sim.advance(20000)
    assert sim.collisions > 1000 and np.any(sim.angular_velocities != 0.0)
    assert sim.kinetic_energy() + sim.rotational_energy() == pytest.approx(e0, rel=1e-10)


def test_a_rough_bed_resumes_bit_identically_with_its_spins():
    c = Container.from_alpha(20.0, 1.0, 2.0, 1.0)
    pos = np.array([[1.5 + 2.0 * (k % 9), 1.5 + 2.0 * (k // 9)] for k in range(27)])
    vel = np.random.default_rng(2).normal(scale=0.5, size=pos.shape)  # off the columns: slips, so spins
    mk = lambda: EventSimulation(pos, vel, rules=collision_rules(PAPER), container=c, dt=c.period / 20, diameter=D,  # noqa: E731
                                 tc_time=0.001, rough=ROUGH)
    a = mk()
    a.advance(40)
    b = mk()
    b.set_state(a.get_state())
    a.advance(40)
    b.advance(40)
    assert np.any(a.angular_velocities != 0.0)
    np.testing.assert_array_equal(a.st, b.st)


def test_a_state_written_before_the_spins_restores_with_none():
    sim = _still([[5.0, 5.0]], [[1.0, 0.0]])
    st = sim.get_state()
    st["ev_st"] = st["ev_st"][:, :ev.N_ST - 1]  # vibrobed 0.3's rows: no spin column
    sim.set_state(st)
    assert sim.st.shape == (1, ev.N_ST) and sim.angular_velocities[0] == 0.0


def test_a_run_of_rough_disks_from_the_config():
    from vibrobed import RunConfig, run

    c = RunConfig(engine="event", n_grains=20, width=5.0, contact_time=0.001, periods=2, transient=1,
                  friction_coefficient=0.5, rotation=True, wall_friction=0.5, seed=1)
    s = run(c).summary
    assert s["engine"] == "event" and np.isfinite([s["J"], s["h_cm"], s["v0"]]).all() and s["events"] > 0
