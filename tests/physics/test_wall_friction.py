"""Coulomb walls in the soft engine: the side walls' and the bottom's tangential force capped at μ_w |F_n|.

Closed forms: a contact that slides throughout changes the centre's tangential velocity by
Δv_t = μ_w (1 + ε_w) v_n (Walton), ε_w the partner's own restitution, measured in the same impact. The
tests use the collide tool's conditions of the pair rule (tests/physics/test_laws.py): a tangential spring
without dashpot (tangential_ratio 0), clipped normal force and a fast slide (v_t = 3 v_n), and a stiff spring
(K_t = 50 K), so that the contact slides from its first step to its last; the tolerance is that test's 2e-3
for the flat contacts (the rule's only error is the step's O(dt) at the contact's ends, dt = t_c/1000). With
the default spring (K_t = 2/7 K) a side wall's impact falls short of the rule: the wall's normal dashpot
(20 D) makes F_n, and with it the cap, jump at first touch, and the spring takes about a tenth of the contact
to catch up (Δv_t 8 % below the rule at μ_w = 0.2; tested below). With rotation the force is
the same, and the grain spins up by Δω = R F_t/I = 2 μ_w (1 + ε_w) v_n / R for I = m R²/2.
"""

import math

import numpy as np
import pytest

from vibrobed import RunConfig, run
from vibrobed.config import ConfigError
from vibrobed.contact.model import ContactModel
from vibrobed.study.collide import collide

SLIDE = dict(contact_time=0.001, tangential_ratio=0.0, clip_normal=True, tangential_stiffness_ratio=50.0)
# every test here runs the kernels of the friction model (pairs of μ = 0.5, rotation, Coulomb walls), which the
# suite compiles anyway: one grain meets no other, so the pairs' law never enters. The viscous pairs with Coulomb
# walls are a kernel variant of their own (about 25 CPU-s of a cold suite): their run is marked slow
VARIANT = dict(friction=0.5, rotation=True)
VISCOUS_PAIRS = pytest.param(dict(rotation=True), marks=pytest.mark.slow, id="viscous-pairs")


@pytest.mark.parametrize("pairs", [VARIANT, VISCOUS_PAIRS])
@pytest.mark.parametrize("mu", [0.2, 0.5])
def test_a_sliding_side_wall_impact_follows_walton_with_the_walls_own_eps(mu, pairs):
    m = ContactModel(**SLIDE, **pairs, wall_friction=mu, bottom_friction=0.3)
    assert m.side_coulomb == (True, mu) and m.bottom_coulomb == (True, 0.3) and m.coulomb == ("friction" in pairs)
    out = collide(m, "side", speed=1.0, tangential=3.0)
    assert out["eps"] < 0.6  # the side wall's own ε_w (its dashpot 20 D), not the pair's 0.9
    assert out["dvt_over_vn"] == pytest.approx(mu * (1.0 + out["eps"]), rel=2e-3)
    # the default spring lags the jump of the cap: less than the rule, by about the tenth of the contact it needs
    soft = collide(ContactModel(**{**SLIDE, "tangential_stiffness_ratio": 2.0 / 7.0}, **pairs, wall_friction=mu,
                                bottom_friction=0.3), "side", speed=1.0, tangential=3.0)
    assert 0.8 * mu * (1.0 + soft["eps"]) < soft["dvt_over_vn"] < 0.99 * mu * (1.0 + soft["eps"])


def test_the_bottom_has_its_own_coefficient():
    m = ContactModel(**SLIDE, **VARIANT, wall_friction=0.5, bottom_friction=0.2)
    bottom = collide(m, "bottom", speed=1.0, tangential=3.0)
    assert bottom["dvt_over_vn"] == pytest.approx(0.2 * (1.0 + bottom["eps"]), rel=2e-3)


def test_with_rotation_the_grain_spins_up_by_the_same_impulse():
    m = ContactModel(**SLIDE, **VARIANT, wall_friction=0.5, bottom_friction=0.5)
    out = collide(m, "side", speed=1.0, tangential=3.0)  # slip 3 − 3 × 0.5 × 1.5 > 0: slides throughout
    dv = 0.5 * (1.0 + out["eps"])
    assert out["dvt_over_vn"] == pytest.approx(dv, rel=2e-3)
    assert abs(out["omega"][0]) == pytest.approx(2.0 * dv / 1.0, rel=2e-3)  # R = 1 mm


def test_a_frictionless_wall_exerts_no_tangential_force_and_the_paper_wall_is_unbounded():
    free = collide(ContactModel(contact_time=0.001, wall_friction=0.0, bottom_friction=0.0, **VARIANT), "side",
                   speed=1.0, tangential=1.0)
    assert free["dvt_over_vn"] == 0.0 and free["omega"] == [0.0]
    # the paper's wall (unset, or inf): the viscous dashpot 20 D_t, unbounded, over the wall's contact time
    # t_c,w: Δv_t = v_t (1 − exp(−20 D_t t_c,w)) = 0.966 v_t, where μ_w = 0.5 would take 0.59 v_n
    for mu in (None, math.inf):
        m = ContactModel(contact_time=0.001, wall_friction=mu)
        s = m.summary()
        paper = collide(m, "side", speed=1.0, tangential=1.0)
        closed = 1.0 - math.exp(-s["wall_factor"] * s["D_t"] * s["t_c_side_wall"])
        assert paper["sliding_limit"] is None and paper["dvt_over_vn"] == pytest.approx(closed, rel=1e-4)


def test_unset_walls_follow_the_pairs_and_inf_is_the_viscous_wall():
    pairs = ContactModel(friction=0.5)
    assert pairs.side_coulomb == (True, 0.5) and pairs.bottom_coulomb == (True, 0.5) and pairs.wall_modes == 3
    viscous_walls = ContactModel(friction=0.5, wall_friction=math.inf, bottom_friction=math.inf)
    assert viscous_walls.wall_modes == 0 and viscous_walls.has_history
    assert ContactModel().wall_modes == 0 and not ContactModel().wall_history
    assert ContactModel(wall_friction=0.3).wall_history and not ContactModel(wall_friction=0.3).has_history


@pytest.mark.parametrize("bad", [-0.1, math.nan])
def test_a_bad_coefficient_is_refused_naming_the_field(bad):
    with pytest.raises(ConfigError, match="wall_friction"):
        RunConfig(wall_friction=bad)
    assert RunConfig(wall_friction=math.inf).wall_friction == math.inf
    assert RunConfig().key() == RunConfig(wall_friction=None, bottom_friction=None).key()  # old runs keep their keys


def test_a_bed_with_coulomb_walls_equals_one_whose_walls_repeat_the_pairs_coefficient():
    # unset wall coefficients follow the pairs: the same kernel and arithmetic as naming μ for them
    base = dict(n_grains=30, width=6.0, contact_time=0.05, periods=3, transient=1, friction_coefficient=0.5,
                rotation=True)
    a = run(RunConfig(**base)).summary
    b = run(RunConfig(**base, wall_friction=0.5, bottom_friction=0.5)).summary
    for k in ("J", "sigma", "h_cm", "h_cm0", "v0"):
        assert a[k] == b[k], k


@pytest.mark.slow
def test_coulomb_walls_hold_a_bed_less_than_the_papers_walls():
    # slow: the paper's walls with rotating grains are a kernel variant of their own (35 s of a cold suite)
    # at t_c = 0.01 cs the paper's side walls (20 D_t, unbounded) clamp the bed; walls of μ_w = 0.5 let it move:
    # v0 = 1.30 against 0.74 mm/cs (seeded; the test asks for 20 % where the difference is 76 %)
    base = dict(n_grains=60, width=8.0, contact_time=0.01, periods=4, transient=1, seed=2, rotation=True)
    paper = run(RunConfig(**base, wall_friction=math.inf, bottom_friction=math.inf)).summary
    coulomb = run(RunConfig(**base, wall_friction=0.5, bottom_friction=0.5)).summary
    assert coulomb["contact"]["wall_friction"] == 0.5 and paper["contact"]["wall_friction"] == "inf"
    assert coulomb["v0"] > 1.2 * paper["v0"]
    assert np.isfinite([coulomb["J"], coulomb["sigma"]]).all()


def test_a_sticking_impact_has_the_closed_form_tangential_restitution_at_every_tc():
    # elastic (ε = 1), no tangential dashpot, μ large: the slip g_t = v_t + ωR oscillates on the spring at
    # ω_t = sqrt(K_t/m_t) while the contact lasts t_c = π/ω_n, so β = −g_t'/g_t = −cos(π sqrt(K_t m_n/(K m_t))),
    # and for a disk on a flat partner m_n/m_t = 1 + mR²/I = 3: β = −cos(π sqrt(6/7)) = 0.97297. The spring is
    # integrated to first order in dt (error 2.6/dt_fraction, measured), so at t_c/4000 the tolerance is 1e-3.
    # The linear law has no scale but t_c: β is the same at every t_c (to round-off), as the hard-disk limit needs
    kw = dict(restitution=1.0, tangential_ratio=0.0, friction=50.0, rotation=True, wall_factor=1.0)
    closed = -math.cos(math.pi * math.sqrt(3 * 2 / 7))
    fine = collide(ContactModel(contact_time=0.01, **kw), "bottom", speed=1.0, tangential=0.1, dt_fraction=4000)
    assert fine["beta"] == pytest.approx(closed, abs=1e-3)
    b = [collide(ContactModel(contact_time=tc, **kw), "bottom", speed=1.0, tangential=0.1)["beta"] for tc in (0.01, 1e-4)]
    assert b[0] == pytest.approx(b[1], abs=1e-6)
    assert collide(ContactModel(contact_time=0.01, **kw), "bottom", speed=1.0)["beta"] is None  # no slip, no β
