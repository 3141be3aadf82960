"""The event engine's clock (docs/event-engine.md, "The clock"): the vibration's phase reduced exactly, so that
late in a run the flights carry no round-off of ω t, and the resting rule decides by the lift-off schedule.

The named overlap of a 1000-period run (α = 1.2, t_c = 0.001 cs, seed 1, at t = 3402 cs) came from the root
finders' step floor, which had been widened with the round-off of ω t: a woken grain sank by ½ |a| h² ≈ 3e-12 mm
into the resting grain below it each time it was woken, and the pair drifted to the overlap tolerance.
"""

from __future__ import annotations

import math
from decimal import Decimal, getcontext

import numpy as np
import pytest

from vibrobed.contact.params import ContactParameters
from vibrobed.container import Container
from vibrobed.engines.event import kernels as ev
from vibrobed.engines.event.clock import reduced_phase
from vibrobed.engines.event.kernels.layout import N_ST, PARAMS, ST_REST
from vibrobed.engines.event.simulation import EventSimulation, collision_rules

D = 2.0 * (1 - 1e-4)  # the event engine's hard core in the paper's box [mm]


def _two_pi_decimal(digits: int = 90) -> Decimal:
    """2π by Machin's formula, π = 16 atan(1/5) − 4 atan(1/239), in Decimal: independent of the clock's constant."""
    getcontext().prec = digits + 10

    def atan_inv(n: int) -> Decimal:
        x = Decimal(1) / n
        x2 = x * x
        term, total, k = x, x, 0
        while True:
            k += 1
            term *= -x2
            delta = term / (2 * k + 1)
            if abs(delta) < Decimal(10) ** (-(digits + 5)):
                return total
            total += delta

    return 2 * (16 * atan_inv(5) - 4 * atan_inv(239))


TWO_PI = _two_pi_decimal()


def _decimal_phase(omega: float, t: float) -> float:
    x = Decimal(omega) * Decimal(t)  # exact: binary floats convert exactly, the product has 106 bits
    k = (x / TWO_PI).to_integral_value(rounding="ROUND_FLOOR")
    return float(x - k * TWO_PI)


@pytest.mark.parametrize("omega", [1.044465935734187, 2 * math.pi, 0.3, 17.0])
def test_reduced_phase_is_the_exact_reduction(omega):
    """ω t mod 2π, correctly rounded, against the same reduction in 90-digit decimal arithmetic with 2π from
    Machin's formula; times up to 10⁷ cs (10⁶ periods), where ω t itself has lost 9 of its 16 digits."""
    rng = np.random.default_rng(7)
    for t in [0.0, 1e-9, 6.01569193615007, 834.4808649637641, 3396.0952149588584, *rng.uniform(0, 1e7, 40)]:
        got = reduced_phase(omega, float(t))
        assert 0.0 <= got < 2 * math.pi
        assert got == _decimal_phase(omega, float(t))


def test_reduced_phase_refuses_what_is_not_a_time():
    with pytest.raises(ValueError, match="finite"):
        reduced_phase(1.0, math.inf)


def _sim(alpha=1.2, width=26.0):
    return EventSimulation([[5.0, 5.0], [9.0, 5.0]], rules=collision_rules(ContactParameters.from_restitution(0.9, 0.001)),
                           container=Container.from_alpha(width, 1.1, alpha, 1.0), dt=1e-3, gravity=1.0, diameter=D)


def _params_at(sim, t_ref):
    P = np.empty(1, PARAMS)
    P[0] = sim.P
    P = P[0]
    P["t_ref"], P["phase_ref"] = t_ref, reduced_phase(float(P["omega"]), t_ref)
    return P


def test_the_kernels_phase_stays_accurate_late_in_a_run():
    """The kernels' phase ω (t − t_ref) + φ_ref over the period after t_ref = 5000 cs is the exact phase to a few
    ε · 2π (bound 1e-14 rad), where ω t has round-off up to ε ω t ≈ 1.2e-12 rad there."""
    P = _params_at(_sim(), 5000.0)
    w = float(P["omega"])
    for t in np.linspace(5000.0, 5000.0 + 2 * math.pi / w, 101):
        exact = _decimal_phase(w, float(t))
        err = (ev.phase(float(t), P) - exact + math.pi) % (2 * math.pi) - math.pi
        assert abs(err) < 1e-14


def _touching_pair(te, P, dx_over_d, gap, vz=0.0):
    """Grain 0 flying (at (xj, zj) + (d + gap) (dx, dz)/d, vertical speed vz at te), grain 1 resting at (xj, zj)."""
    xj, zj = 10.0, 9.659583
    dz_over_d = math.sqrt(1.0 - dx_over_d**2)
    st = np.zeros((2, N_ST))
    ph = ev.phase(te, P)
    st[0, :7] = [xj + (D + gap) * dx_over_d, zj + (D + gap) * dz_over_d, 0.0, vz, te, math.sin(ph), math.cos(ph)]
    st[1, :2] = [xj, zj]
    st[1, ST_REST] = 1.0
    return st, xj, zj


@pytest.mark.parametrize("te", [10.093683841251, 3396.0952149588584])
def test_a_woken_grain_does_not_sink_into_the_grain_below(te):
    """The named overlap's mechanism: a grain woken at rest on top of a resting one (their centres 60° apart,
    already 1.99e-9 mm closer than d, within the overlap tolerance), pulled down by a(t) ≈ −1.29 mm/cs². The pair
    search finds the contact within 1e-8 cs: in contact but not yet approaching, its step lets the gap fall by at
    most 1e-16 mm (1e-3 of the root tolerance; the gap's own round-off at coordinates of 10 mm is ≈ 4e-15 mm), not
    the 3.3e-12 mm of the step floor that had been widened to 2.5e-6 cs at t = 3396 cs by the round-off of ω t."""
    sim = _sim()
    P = _params_at(sim, te)
    assert ev.accel(te, P) < -1.2
    st, xj, zj = _touching_pair(te, P, 0.5, -1.99e-9)
    g0 = ev.resting_gap(st, 0, te, xj, zj, P)[0]
    t, status = ev.pair_root(st, 0, xj, zj, te, te + 1.0, P)
    assert status == 0 and te <= t < te + 1e-8
    assert ev.resting_gap(st, 0, t, xj, zj, P)[0] > g0 - 1e-16 - 4e-15


@pytest.mark.parametrize("te", [10.269089715119, 4226.269089715119])
def test_a_grain_sliding_down_past_a_resting_one_steps_out(te):
    """A grain beside a resting one at the same height (Δz = 2e-9 mm, the gap −1.3e-15 mm: touching within
    round-off), falling at 3e-6 mm/cs: it slides past without approaching beyond round-off. With a gap below zero
    the safe step was 0 and the search crawled at the 1e-10 cs floor past its iteration cap (at t = 4226 cs of the
    same 1000-period run, once the widened floor was gone). In contact but not approaching, the step now keeps the
    gap above min(gap, 0) − 1e-16 mm and grows geometrically."""
    sim = _sim()
    P = _params_at(sim, te)
    dz = 1.97e-9
    st, xj, zj = _touching_pair(te, P, math.sqrt(1.0 - (dz / D) ** 2), -1.3e-15, vz=-3e-6)
    g0 = ev.resting_gap(st, 0, te, xj, zj, P)[0]
    assert -1e-14 < g0 < 0.0
    t, status = ev.pair_root(st, 0, xj, zj, te, te + 0.01, P)
    assert status == 0
    if math.isfinite(t):  # an approach beyond the round-off of the rate, found while still in contact
        assert ev.resting_gap(st, 0, t, xj, zj, P)[0] > min(g0, 0.0) - 2e-16 - 4e-15


@pytest.mark.parametrize("alpha", [1.05, 1.2, 2.0, 6.0])
@pytest.mark.parametrize("t_ref", [0.0, 834.48, 12152.0])
def test_the_pressed_schedule_is_where_a_is_negative(alpha, t_ref):
    """The resting rule holds a grain on [pressed_from(t_wake), t_wake): there a(t) < 0 up to the round-off of
    a(t) (1e-14 of its bound M), and on the flight between t_wake and the next pressed interval a(t) > 0 likewise;
    at the ends, a(t) is zero within the jerk A0 ω³ times the time's own round-off."""
    sim = _sim(alpha)
    P = _params_at(sim, t_ref)
    M = float(P["acc_bound"])
    k, t_wake = ev.first_lift_off(t_ref, P)
    assert t_wake > t_ref
    start = ev.pressed_from(t_wake, P)
    jerk = float(P["amp"]) * float(P["omega"]) ** 3
    ulp = math.ulp(t_wake)
    for t in np.linspace(start, t_wake, 2001)[1:-1]:
        assert ev.accel(float(t), P) < 1e-14 * M
    t_next = ev.lift_off(k + 1, P)
    for t in np.linspace(t_wake, ev.pressed_from(t_next, P), 2001)[1:-1]:
        assert ev.accel(float(t), P) > -1e-14 * M
    for edge in (start, t_wake):
        assert abs(ev.accel(edge, P)) < jerk * 4 * ulp + 1e-14 * M


def test_a_still_box_is_always_pressed():
    sim = EventSimulation([[5.0, 5.0]], rules=collision_rules(ContactParameters.from_restitution(0.9, 0.001)),
                          container=Container(26.0), dt=1e-3, gravity=1.0, diameter=D)
    assert ev.pressed_from(math.inf, sim.P) == -math.inf
    assert ev.first_lift_off(3.0, sim.P)[1] == math.inf


@pytest.mark.slow
def test_the_run_of_the_named_overlap_finishes():
    """The run that stopped with the named overlap (α = 1.2, t_c = 0.001 cs, seed 1, 20 + 1000 periods, t = 3402
    cs) finishes, and its deepest overlap stays at the round-off of its coordinates (the tolerance is 2e-9 mm)."""
    from scipy.spatial.distance import pdist

    from vibrobed.config import RunConfig
    from vibrobed.runner.protocol import Runner

    r = Runner(RunConfig(engine="event", contact_time=0.001, alpha=1.2, seed=1, periods=1000, transient=20))
    r.prepare()
    worst = 0.0
    while not r.done():
        r.advance_period()
        if r.period % 100 == 0:
            worst = min(worst, float((pdist(r.sim.positions) - r.sim.diameter).min()))
    assert -worst < 1e-11
