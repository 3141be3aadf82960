"""Resting contacts of the event-driven engine: a grain comes to rest on the bottom or on a resting grain
when its contact is a lasting one, and the resting bed lifts off where a(t) turns positive. (A shaken run with
resting grains resumes bit-identically: tests/reliability/test_event_resume.py.)"""

from __future__ import annotations

import math

import numpy as np
import pytest

from vibrobed.contact.params import ContactParameters
from vibrobed.container import Container
from vibrobed.engines.event import kernels as ev
from vibrobed.engines.event.kernels.layout import N_ST, PARAMS, ST_REST
from vibrobed.engines.event.simulation import EventSimulation, collision_rules

TC = 0.01
PAPER = ContactParameters.from_restitution(0.9, TC, 20.0)
R = 1.0


def _still(pos, vel, **kw):
    return EventSimulation(pos, vel, rules=collision_rules(PAPER), container=Container(26.0), dt=0.05, gravity=1.0,
                           **kw)


def test_a_dropped_grain_bounces_the_predicted_number_of_times_then_rests():
    """Dropped from h0 at rest: impact speed u0 = sqrt(2 g h0), rebounds ε_b^k u0. It comes to rest at the first
    bounce whose rebound would return within t_c (2 ε_b^k u0/g < t_c); until then every return takes ≥ t_c, so
    the TC model never fires. Bounce count, time of rest and rest height follow in closed form (round-off of the
    event times: 1e-12 cs per bounce)."""
    h0 = 3.0
    sim = _still([[13.0, R + h0]], [[0.0, 0.0]])
    eb = sim.rules.bottom_normal
    u0 = math.sqrt(2.0 * h0)
    k_rest = math.ceil(math.log(TC / (2.0 * u0)) / math.log(eb))
    assert 2.0 * eb ** k_rest * u0 < TC <= 2.0 * eb ** (k_rest - 1) * u0
    t_rest = u0 + sum(2.0 * eb**k * u0 for k in range(1, k_rest))
    sim.advance(int(math.ceil((t_rest + 5.0) / sim.dt)))
    assert sim.totals[2] == k_rest and sim.rests == 1 and sim.resting_now == 1
    assert sim.tlast[0] == pytest.approx(t_rest, abs=1e-12 * k_rest)
    assert sim.positions[0, 1] == pytest.approx(R, abs=1e-12) and np.all(sim.velocities == 0.0)
    assert sim.totals[3] == 0  # no TC-elastic collision on the way


def test_the_tc_model_alone_keeps_bouncing():
    """resting=False: the same drop never rests; below the TC scale the bounces turn elastic and go on."""
    sim = _still([[13.0, R + 3.0]], [[0.0, 0.0]], resting=False)
    sim.advance(1600)  # 80 cs: the bounces of the resting run are over after 68 cs
    assert sim.rests == 0 and sim.resting_now == 0 and sim.totals[3] > 0


@pytest.mark.parametrize("alpha", [1.5, 2.0, 3.0])
def test_a_resting_grain_lifts_off_where_the_acceleration_turns_positive(alpha):
    """A grain resting on the shaken bottom stays there while a(t) = −g + A0 ω² sin ωt < 0 and leaves at rest
    at t_w = asin(g/(A0 ω²))/ω, then flies exactly (closed form of the flight from (d/2, 0) at t_w; round-off
    1e-12 mm)."""
    c = Container.from_alpha(26.0, 1.1, alpha, 1.0)
    sim = EventSimulation([[13.0, R]], [[0.0, 0.0]], rules=collision_rules(PAPER), container=c, dt=c.period / 400,
                          gravity=1.0)
    sim.st[0, ST_REST] = 1.0
    w = c.omega
    t_w = math.asin(1.0 / alpha) / w
    k_w = int(t_w / sim.dt)
    sim.advance(k_w)  # just before the lift-off: still at rest
    assert sim.resting_now == 1 and sim.positions[0, 1] == R
    for k in (k_w + 2, k_w + 20, k_w + 60):
        sim.advance(k - sim.step)
        t = sim.time
        tau = t - t_w
        z = R - 0.5 * tau**2 - c.amplitude * (math.sin(w * t) - math.sin(w * t_w) - w * tau * math.cos(w * t_w))
        assert sim.resting_now == 0 and sim.totals[2] == 0
        assert sim.positions[0, 1] == pytest.approx(z, abs=1e-12)


def _brute_pair_root(st, xj, zj, t0, t_max, P, n=400_001):
    ts = np.linspace(t0, t_max, n)
    w = P["omega"]
    tau = ts - st[0, 4]
    z = st[0, 1] + st[0, 3] * tau - 0.5 * P["grav"] * tau**2 - P["amp"] * (np.sin(w * ts) - st[0, 5] - w * tau * st[0, 6])
    x = st[0, 0] + st[0, 2] * tau
    gap = np.hypot(x - xj, z - zj) - P["diam"]
    below = np.nonzero(gap < 0.0)[0]
    return (ts[below[0]] if below.size else math.inf), ts[1] - ts[0]


def _pair_cases():
    rng = np.random.default_rng(11)
    cases = []
    for alpha in (2.0, 3.0, 20.0):
        for _ in range(10):  # a grain flying near a resting one, from all sides
            ang = rng.uniform(0.0, 2.0 * math.pi)
            dist = 2.0 + rng.uniform(0.0, 1.5)
            cases.append((alpha, dist * math.cos(ang), dist * math.sin(ang), rng.uniform(-1, 1), rng.uniform(-1, 1),
                          rng.uniform(0, 5)))
        cases.append((alpha, 2.0 + 1e-12, 0.0, 0.0, 0.3, 0.0))  # sliding up along its side
        cases.append((alpha, 2.0 + 1e-12, 0.0, 0.0, -0.3, 1.0))  # sliding down along its side
        cases.append((alpha, 0.3, 2.0 + 1e-9, 0.0, 0.0, 2.0))  # at rest on top of it, a hair above
    return cases


@pytest.mark.parametrize("alpha, dx, dz, vx, vz, t0", _pair_cases())
def test_pair_root_with_a_resting_grain_never_misses_a_contact(alpha, dx, dz, vx, vz, t0):
    """A flying grain accelerates towards a resting one, so their contact time is a root search: against a
    4·10⁵-point scan of the gap over one period it lies within one grid step of the scan's first point in
    contact (or both find none), for grains on every side, sliding along the side, resting on top."""
    c = Container.from_alpha(40.0, 1.1, alpha, 1.0)
    xj, zj = 20.0, 10.0
    sim = EventSimulation([[xj + dx, zj + dz]], [[vx, vz]], rules=collision_rules(PAPER), container=c, dt=0.1,
                          gravity=1.0)
    sim.st[0, 4], sim.st[0, 5], sim.st[0, 6] = t0, math.sin(c.omega * t0), math.cos(c.omega * t0)
    t_max = t0 + c.period
    root, stat = ev.pair_root(sim.st, 0, xj, zj, t0, t_max, sim.P)
    ref, h = _brute_pair_root(sim.st, xj, zj, t0, t_max, sim.P)
    assert stat == 0
    if math.isinf(ref):
        assert math.isinf(root)
    else:
        assert ref - h - 1e-9 <= root <= ref + 1e-12


def test_a_stack_comes_to_rest_touching_and_a_hard_impact_wakes_it():
    """Three grains dropped in a column come to rest on each other: exactly touching (1e-9 d0), no overlap. A
    grain falling on the resting column from 10 d0 wakes it; the column comes to rest again, in a few hundred
    events, not a storm."""
    d = 2.0
    sim = _still([[13.0, R + 0.5], [13.0, R + d + 1.0], [13.0, R + 2 * d + 1.5]], [[0.0, 0.0]] * 3)
    sim.advance(2000)  # 100 cs
    assert sim.resting_now == 3
    z = np.sort(sim.positions[:, 1])
    assert z[0] == pytest.approx(R, abs=1e-12)
    assert np.diff(z) == pytest.approx([d, d], abs=1e-9 * d)
    # a fourth grain from 10 d0 above the top one
    pos = np.vstack([sim.positions, [[13.0, z[-1] + 10 * d]]])
    sim2 = _still(pos, np.zeros((4, 2)))
    sim2.st[:3, ST_REST] = 1.0
    sim2.advance(2000)
    assert sim2.resting_now == 4 and sim2.totals[0] < 1000
    p = sim2.positions
    dist = np.sqrt(((p[:, None] - p[None]) ** 2).sum(-1)) + 10 * np.eye(4)
    assert dist.min() > d * (1 - 1e-9)


def test_a_grain_held_within_the_gap_wakes_with_its_support():
    """A grain rests when it is held within |a| t_c² of a resting grain below it, not only at exact contact; when
    that support is knocked away it must wake with it, not hang in the air. Grain q rests 5e-5 mm (< g t_c² =
    1e-4 mm) above k; a grain at 5 mm/cs knocks k away: q falls and comes to rest on a support again, on b."""
    d = 2.0
    th = -0.2
    b = np.array([10.0, R])
    k = np.array([10.0, R + d])
    q = k + (d + 5e-5) * np.array([math.sin(th), math.cos(th)])
    pos = np.array([b, k, q, [7.0, R + d - 0.1]])
    sim = _still(pos, [[0.0, 0.0], [0.0, 0.0], [0.0, 0.0], [5.0, 0.0]])
    sim.st[:3, ST_REST] = 1.0
    sim.advance(2000)  # 100 cs
    p = sim.positions
    dist = np.sqrt(((p[:, None] - p[None]) ** 2).sum(-1)) + 10 * np.eye(4)
    assert dist.min() > d * (1 - 1e-9)
    # q is no longer where it hung: it fell, and rests on the bottom or on another grain
    assert p[2, 1] < q[1] - 0.1
    assert p[2, 1] == pytest.approx(R, abs=1e-9) or dist[2].min() < d * (1 + 1e-6) + 1e-4


def test_a_grain_wedged_between_resting_grains_comes_to_rest_not_a_storm():
    """A flying grain squeezed with zero gap between two resting grains (a row with no slack), moving up and
    sideways: each bounce off one neighbour meets the other at the same instant. It comes to rest there (a lasting
    contact on both sides) instead of an endless zero-time cascade; without that it was an event storm."""
    d = 2.0
    pos = [[10.0, 5.0], [10.0 + 2 * d, 5.0], [10.0 + d, 5.0]]
    sim = _still(pos, [[0.0, 0.0], [0.0, 0.0], [1e-5, 0.1]])
    sim.st[:2, ST_REST] = 1.0
    sim.max_events_per_period = 1000
    sim.advance(20)  # 1 cs
    assert sim.resting_now == 3 and sim.totals[0] < 100


def test_root_tolerance_covers_the_round_off_of_large_coordinates():
    """A box 1300 d0 wide (N = 10⁴ at the paper's depth): a flying grain at x ≈ 2363 mm slides up, separating,
    along the side of a resting grain. Positions there carry 4.5e-13 mm of round-off, so the gap dips to −1.3e-13
    a step later. With the fixed 1e-13 mm tolerance the root finder took that for a contact at the start, over and
    over (a storm of 10⁸ events at the same instant, found by bench_event.py scale); the tolerance is now 8 ulp of
    the box's size (4.6e-12 mm here), and the root finder sees no contact within the next cs."""
    from vibrobed.contact.params import ContactParameters
    from vibrobed.container import Container
    from vibrobed.engines.event.simulation import EventSimulation, collision_rules

    sim = EventSimulation([[5.0, 5.0], [9.0, 5.0]], rules=collision_rules(ContactParameters.from_restitution(0.9, 0.001)),
                          container=Container.from_alpha(2600.0, 1.1, 2.0, 1.0), dt=1e-3, gravity=1.0,
                          diameter=2.0 * (1 - 1e-4))
    st = np.zeros((2, N_ST))
    st[0, :7] = [2362.6948206479397, 7.948097901782753, 1.0887640588423675e-05, 0.04295413951734721,
                 8.509023283597859, -0.8879211375065033, 0.45999571038125714]
    st[1, :2] = [2360.6950207121768, 7.948604777235992]
    st[1, ST_REST] = 1.0
    te = 8.509023283597868
    gap, rate, _, _ = ev.resting_gap(st, 0, te, st[1, 0], st[1, 1], sim.P)
    assert abs(gap) < 1e-15 and rate > 0.0  # touching, separating
    t, status = ev.pair_root(st, 0, st[1, 0], st[1, 1], te, te + 1.0, sim.P)
    assert status == 0 and t == math.inf
    old = np.empty(1, PARAMS)
    old[0] = sim.P
    old = old[0]
    old["root_tol"] = 1e-13
    assert ev.pair_root(st, 0, st[1, 0], st[1, 1], te, te + 1.0, old)[0] == te  # the storm's cause


def test_the_reduced_clock_removes_the_round_off_of_a_late_clock():
    """At t = 834.48 cs (period 179 of the README's `vibrobed run --engine event --tc 0.001`), a grain is left on
    the bottom at the lift-off (z − d/2 = 4e-15 mm, vz = 1.4e-14 mm/cs, a = +2e-8). With the phase taken as ω t,
    the flight's A0 sin(ω t) term carries round-off of ε ω t (ω t ≈ 1125 rad): 5e-8 cs later the grain reads
    1.3e-13 mm below the bottom, and with the fixed 1e-13 mm tolerance that dip was a sign change, bisected back
    to the start: 10⁸ bottom collisions at one instant. The clock now reduces the phase exactly (t_ref and
    φ_ref = ω t_ref mod 2π): the same flight reads within 1e-14 mm of its Taylor series (exact to 1e-28 mm over
    5e-8 cs), and the grain leaves the bottom with the fixed tolerance."""
    from vibrobed.contact.params import ContactParameters
    from vibrobed.container import Container
    from vibrobed.engines.event.clock import reduced_phase
    from vibrobed.engines.event.simulation import EventSimulation, collision_rules

    sim = EventSimulation([[5.0, 5.0], [9.0, 5.0]], rules=collision_rules(ContactParameters.from_restitution(0.9, 0.001)),
                          container=Container.from_alpha(26.0, 1.1, 2.0, 1.0), dt=1e-3, gravity=1.0,
                          diameter=2.0 * (1 - 1e-4))
    P = np.empty(1, PARAMS)
    P[0] = sim.P
    P = P[0]
    assert P["root_tol"] == 1e-13
    te = 834.4808649637641
    tb = te + 5.0164788425306676e-08
    w, amp = P["omega"], P["amp"]
    z0, vz0 = 0.9999000000000038, 1.4211325591137162e-14
    st = np.zeros((1, N_ST))
    st[0, :5] = [16.079177333602548, z0, -2.2797170664688818e-14, vz0, te]
    # the phase as ω t (t_ref = 0): the round-off dip
    P["t_ref"], P["phase_ref"] = 0.0, 0.0
    st[0, 5:7] = math.sin(w * te), math.cos(w * te)
    z_late, _ = ev.flight_z(st, 0, tb, math.sin(w * tb), math.cos(w * tb), P)
    assert z_late - P["radius"] < -1e-13
    # the reduced clock, referenced at te as the chunk that holds it would be
    ph = reduced_phase(w, te)
    assert 0.0 <= ph < 2 * math.pi and abs(math.sin(ph) - math.sin(w * te)) < 1e-12  # the same phase, mod 2π
    P["t_ref"], P["phase_ref"] = te, ph
    st[0, 5:7] = math.sin(ph), math.cos(ph)
    assert -1.0 + amp * w * w * math.sin(ph) > 0.0  # just past the lift-off (a = −g + A0 ω² sin ω t)
    tau = tb - te
    s0, c0 = math.sin(ph), math.cos(ph)
    # z(t0 + τ) − z0 = vz τ − g τ²/2 − A0 [sin(φ + ωτ) − sin φ − ωτ cos φ], the bracket's series to (ωτ)⁴
    x = w * tau
    bracket = -s0 * x * x / 2 - c0 * x**3 / 6 + s0 * x**4 / 24
    z_ref = z0 + vz0 * tau - 0.5 * tau * tau - amp * bracket
    pb = w * (tb - te) + ph
    z_new, _ = ev.flight_z(st, 0, tb, math.sin(pb), math.cos(pb), P)
    assert abs(z_new - z_ref) < 1e-14
    assert z_new - P["radius"] > -1e-14
    t, status = ev.first_root(st, 0, te, P["radius"], 1.0, te + 1.0, P)
    assert status == 0 and t > te + 1e-3  # no collision at the start
