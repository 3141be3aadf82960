"""Contact time and restitution measured through the engine, against Eqs. 5–6.

Tolerances, and why (Gear-5, dt = t_c/50):

* Contact time: the overlap is sampled once per step and the start and end of the
  contact are found by linear interpolation, exact to O(μ dt²) ≈ 1e-5 t_c. We allow
  1e-3 relative; a wrong reduced mass would be off by √2.
* Restitution: when the contact ends inside a step, the (unclipped, hence slightly
  attractive) normal force D̃ v jumps to zero within that step, which a
  predictor–corrector built for smooth forces cannot resolve. The velocity error is
  at most the jump times one step: |Δε/ε| ≤ 2 μ dt (μ of the contact). That bound is
  first order in dt, so it is checked at several entry phases (initial gaps) and
  again at dt/8. It is 0.4% for pairs, 0.2% at the bottom and 4% at the side walls
  (μ = 20 D_n/2); a wrong μ (D_n instead of D_n/2) would change ε by 7%.
* Overlap history: compared with the analytic x(t) = v/ω e^{−μt} sin(ω t),
  ω² = ω0² − μ²; an error of 5e-3 of the amplitude corresponds to misplacing the
  contact start by 0.08 dt.
* Velocity Verlet feeds the dashpot an explicit velocity estimate, a first-order
  error of relative size μ dt per step accumulated over the contact: 2%.
"""

import math

import numpy as np
import pytest
from helpers import collide, zero_crossings

from vibrobed import ContactParameters

EPS, TC = 0.9, 0.01
DT = TC / 50
P = ContactParameters.from_restitution(EPS, TC)


def _gap_pair(sim):
    p = sim.positions
    return 2.0 - float(np.hypot(*(p[1] - p[0])))


@pytest.mark.parametrize("gap", [0.05, 0.0123, 0.0371])
@pytest.mark.parametrize("frac", [50, 400])
def test_pair_head_on_gear(gap, frac):
    dt = TC / frac
    v = 1.0  # each disk moves at ±1 mm/cs: approach speed 2
    mu = P.normal_dissipation
    sim, t, overlap = collide([[40.0, 50.0], [42.0 + gap, 50.0]], [[v, 0], [-v, 0]], P, dt,
                              int((gap / 2 + 1.5 * TC) / dt), measure=_gap_pair)
    start, end = zero_crossings(t, overlap)[:2]
    assert end - start == pytest.approx(TC, rel=1e-3)
    vel = sim.velocities
    restitution = (vel[1, 0] - vel[0, 0]) / (2 * v)
    assert restitution == pytest.approx(EPS, rel=2 * mu * dt)
    assert vel[:, 1] == pytest.approx([0, 0], abs=1e-12)  # head-on: nothing sideways
    w = math.sqrt(2 * P.spring_per_mass - mu * mu)
    inside = (t > start) & (t < end)
    tau = t[inside] - start
    analytic = 2 * v / w * np.exp(-mu * tau) * np.sin(w * tau)
    assert np.max(np.abs(overlap[inside] - analytic)) < 5e-3 * 2 * v / w


def test_pair_head_on_verlet():
    sim, t, overlap = collide([[40.0, 50.0], [42.05, 50.0]], [[1.0, 0], [-1.0, 0]], P, DT, 300,
                              integrator="verlet", measure=_gap_pair)
    start, end = zero_crossings(t, overlap)[:2]
    assert end - start == pytest.approx(TC, rel=2e-2)
    vel = sim.velocities
    assert (vel[1, 0] - vel[0, 0]) / 2 == pytest.approx(EPS, rel=2e-2)


def _gap_bottom(sim):
    return 1.0 - sim.positions[0, 1]


def _gap_left(sim):
    return 1.0 - sim.positions[0, 0]


@pytest.mark.parametrize("gap", [0.02, 0.0077])
@pytest.mark.parametrize("frac", [50, 400])
@pytest.mark.parametrize("wall", ["bottom", "side-wall"])
def test_wall_contacts(wall, gap, frac):
    dt = TC / frac
    if wall == "bottom":
        start, vel, measure = [50.0, 1.0 + gap], [0.0, -1.0], _gap_bottom
        (t_c, eps), mu = P.bottom_contact(), P.normal_dissipation / 2
    else:
        start, vel, measure = [1.0 + gap, 50.0], [-1.0, 0.0], _gap_left
        (t_c, eps), mu = P.side_wall_contact(), P.wall_dissipation_factor * P.normal_dissipation / 2
    sim, t, overlap = collide([start], [vel], P, dt, int((gap + 1.5 * t_c) / dt), measure=measure)
    t0, t1 = zero_crossings(t, overlap)[:2]
    assert t1 - t0 == pytest.approx(t_c, rel=1e-3)
    speed = float(np.hypot(*sim.velocities[0]))
    assert speed == pytest.approx(eps, rel=2 * mu * dt)


def test_wall_values_are_the_papers_reduced_masses():
    # independent arithmetic: bottom mu = D_n/2 and omega0^2 = K/m0; side walls mu = 20 D_n/2
    k, d = P.spring_per_mass, P.normal_dissipation
    tb = math.pi / math.sqrt(k - (d / 2) ** 2)
    ts = math.pi / math.sqrt(k - (10 * d) ** 2)
    assert P.bottom_contact() == pytest.approx((tb, math.exp(-d / 2 * tb)))
    assert P.side_wall_contact() == pytest.approx((ts, math.exp(-10 * d * ts)))


def test_tangential_dashpot_decays_sliding():
    # a disk pressed on the bottom with no gravity cannot stay pressed; instead slide it
    # along the bottom inside the overlap zone: the viscous force -D_t v_x decays v_x
    # at rate D_t while the normal oscillation runs (no Coulomb limit).
    sim, t, vx = collide([[50.0, 0.999]], [[1.0, 0.0]], P, DT, 5, measure=lambda s: s.velocities[0, 0])
    rate = -np.diff(np.log(vx)) / np.diff(t)
    assert rate[1:] == pytest.approx(P.tangential_dissipation, rel=1e-3)
