"""The event-driven hard-disk engine (docs/event-engine.md): collision rules, TC model, free flight, the bottom
root finder, energy conservation, named failures, the parameter record."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vibrobed.contact.params import ContactParameters
from vibrobed.container import Container
from vibrobed.engines.event import kernels as ev
from vibrobed.engines.event.kernels.layout import Error
from vibrobed.engines.event.preparation import hard_rest_state
from vibrobed.engines.event.simulation import CollisionRules, EventError, EventSimulation, collision_rules

PAPER = ContactParameters.from_restitution(0.9, 0.01, 20.0)


def test_collision_rules_are_the_documented_limits():
    """docs/event-engine.md, "Collision rules", quotes the limits for ε = 0.9, wall factor 20 to 5 digits: they must
    come out of the contact parameters (tolerance: half a unit of the last quoted digit)."""
    r = collision_rules(PAPER)
    assert r.pair_normal == pytest.approx(0.9, abs=1e-12)
    assert r.pair_tangential == pytest.approx(0.81, abs=1e-12)  # ε^(2 D_t/D_n) = 0.9² exactly
    assert r.bottom_normal == pytest.approx(0.92823, abs=5e-6)
    assert r.bottom_tangential == pytest.approx(0.86160, abs=5e-6)
    assert r.side_normal == pytest.approx(0.18429, abs=5e-6)
    assert r.side_tangential == pytest.approx(0.03396, abs=5e-6)
    assert r.bottom_time / r.pair_time == pytest.approx(1.41382, abs=5e-6)
    assert r.side_time / r.pair_time == pytest.approx(1.60522, abs=5e-6)
    # free of t_c: the same rules at another contact time (to round-off)
    r2 = collision_rules(ContactParameters.from_restitution(0.9, 1e-5, 20.0))
    for a, b in ((r.bottom_normal, r2.bottom_normal), (r.side_tangential, r2.side_tangential)):
        assert a == pytest.approx(b, rel=1e-9)


def _sim(pos, vel, rules=None, gravity=0.0, width=100.0, tc=None, **kw):
    return EventSimulation(pos, vel, rules=rules or collision_rules(PAPER), container=Container(width, **kw),
                           dt=0.05, gravity=gravity, tc_time=tc)


def test_pair_collision_restitutions():
    """An oblique pair collision: relative normal velocity × (−ε), tangential × exp(−2 D_t t_c), momentum kept
    (round-off: 1e-12 on velocities of order 1)."""
    d = 2.0
    b = 0.7  # impact parameter [mm]
    sim = _sim([[40.0, 50.0], [44.0, 50.0 + b]], [[1.0, 0.3], [-1.0, -0.2]])
    v0 = sim.velocities
    sim.advance(40)  # 2 cs: one collision, no wall
    assert sim.totals[1] == 1 and sim.totals[2] == 0
    v1 = sim.velocities
    # recover the contact normal from the trajectory: at contact the centres are d apart
    dv0, dv1 = v0[1] - v0[0], v1[1] - v1[0]
    # relative motion is a straight line: solve |Δr0 + Δv0 t| = d
    dr0 = np.array([4.0, b])
    bb, cc, aa = dr0 @ dv0, dr0 @ dr0 - d * d, dv0 @ dv0
    t = (-bb - math.sqrt(bb * bb - aa * cc)) / aa
    n = (dr0 + dv0 * t) / d
    tang = np.array([-n[1], n[0]])
    assert dv1 @ n == pytest.approx(-0.9 * (dv0 @ n), abs=1e-12)
    assert dv1 @ tang == pytest.approx(0.81 * (dv0 @ tang), abs=1e-12)
    np.testing.assert_allclose(v1.sum(axis=0), v0.sum(axis=0), atol=1e-12)


@pytest.mark.parametrize("wall", ["bottom", "left", "right"])
def test_wall_collision_restitutions(wall):
    """Bottom: vz × (−ε_b), vx × 0.86160; side walls: vx × (−ε_w), vz × 0.03396 (docs/event-engine.md, "Collision
    rules"; round-off 1e-12)."""
    r = collision_rules(PAPER)
    start = {"bottom": ([50.0, 5.0], [0.4, -1.0]), "left": ([5.0, 50.0], [-1.0, 0.4]),
             "right": ([95.0, 50.0], [1.0, 0.4])}[wall]
    sim = _sim([start[0]], [start[1]])
    sim.advance(100)  # 5 cs: one wall collision
    assert sim.totals[2] == 1
    v = sim.velocities[0]
    if wall == "bottom":
        assert v[1] == pytest.approx(1.0 * r.bottom_normal, abs=1e-12)
        assert v[0] == pytest.approx(0.4 * r.bottom_tangential, abs=1e-12)
    else:
        assert v[0] == pytest.approx((1.0 if wall == "left" else -1.0) * r.side_normal, abs=1e-12)
        assert v[1] == pytest.approx(0.4 * r.side_tangential, abs=1e-12)


def test_tc_model_makes_the_second_collision_elastic():
    """Grain 1 hits grain 0 resting near the left wall; grain 0 then reaches the wall well within t_c, so that
    collision is elastic (TC model) and the elastic share is exactly 1/2; with TC off it is inelastic."""
    for tc, elastic in ((0.5, True), (0.0, False)):
        sim = EventSimulation([[1.01, 50.0], [5.0, 50.0]], [[0.0, 0.0], [-2.0, 0.0]], rules=collision_rules(PAPER),
                              container=Container(100.0), dt=1e-4, gravity=0.0, tc_time=tc)
        # the pair collides at t = 0.995, grain 0 reaches the wall 0.0053 cs later (and grain 1 again at 1.005)
        sim.advance(10030)
        v0 = sim.velocities[0]
        assert sim.totals[1] == 1 and sim.totals[2] == 1
        vin = 0.5 * (1.0 + 0.9) * 2.0  # grain 0's speed after the pair collision
        assert v0[0] == pytest.approx(vin if elastic else vin * collision_rules(PAPER).side_normal, rel=1e-12)
        assert sim.tc_elastic_fraction == (pytest.approx(0.5) if elastic else 0.0)


def test_energy_is_conserved_with_elastic_rules():
    """ε = 1 everywhere, still box under gravity: E = Σ (v²/2 + g z) is a constant of the exact event dynamics;
    round-off over ~10⁵ collisions stays below 1e-10 relative."""
    rng = np.random.default_rng(3)
    k = np.arange(60)
    pos = np.column_stack([2.0 + (k % 10) * 2.3, 2.0 + (k // 10) * 2.5]) + rng.uniform(-0.1, 0.1, (60, 2))
    vel = rng.normal(0.0, 1.0, (60, 2))
    sim = _sim(pos, vel, rules=CollisionRules.elastic(), gravity=1.0, width=26.0, tc=0.0)

    def energy(s):
        return s.kinetic_energy() + s.gravity * float(np.sum(s.positions[:, 1]))

    e0 = energy(sim)
    sim.advance(4000)  # 200 cs
    assert sim.collisions > 10_000
    assert energy(sim) == pytest.approx(e0, rel=1e-10)
    # and no grain overlaps another or a wall at the end
    p = sim.positions
    dist = np.sqrt(((p[:, None] - p[None]) ** 2).sum(-1)) + 10 * np.eye(60)
    assert dist.min() > 2.0 * (1 - 1e-9) and p[:, 1].min() > 1.0 - 1e-9 and 1.0 - 1e-9 < p[:, 0].min()


def test_free_flight_matches_a_fine_numerical_integration():
    """A grain high above the bottom of a box shaken at α = 2 flies by the closed form; a classical RK4 with
    h = 1e-3 cs of z'' = −g + A0ω² sin ωt (error ~h⁴ ≈ 1e-12 mm) agrees to 1e-9 mm."""
    c = Container.from_alpha(26.0, 1.1, 2.0, 1.0)
    sim = EventSimulation([[13.0, 40.0]], [[0.1, 0.5]], rules=collision_rules(PAPER), container=c,
                          dt=c.period / 40, gravity=1.0)
    sim.advance(20)  # half a period, no collision (the grain stays above 30 mm)
    t_end = sim.time
    a0w2, w = c.acceleration_amplitude, c.omega

    def acc(t):
        return -1.0 + a0w2 * math.sin(w * t)

    z, v, t, h = 40.0, 0.5, 0.0, 1e-3
    n = int(round(t_end / h))
    h = t_end / n
    for _ in range(n):
        k1z, k1v = v, acc(t)
        k2z, k2v = v + 0.5 * h * k1v, acc(t + 0.5 * h)
        k3z, k3v = v + 0.5 * h * k2v, acc(t + 0.5 * h)
        k4z, k4v = v + h * k3v, acc(t + h)
        z += h / 6 * (k1z + 2 * k2z + 2 * k3z + k4z)
        v += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
        t += h
    assert sim.totals[1] + sim.totals[2] == 0
    assert sim.positions[0, 1] == pytest.approx(z, abs=1e-9)
    assert sim.velocities[0, 1] == pytest.approx(v, abs=1e-9)
    assert sim.positions[0, 0] == pytest.approx(13.0 + 0.1 * t_end, abs=1e-12)


def _brute_first_root(st, level, t0, t_max, P, n=400_001):
    """First sign change of z(t) − level on a fine grid (the reference), or inf."""
    ts = np.linspace(t0, t_max, n)
    s = np.sin(P["omega"] * ts)
    tau = ts - st[0, 4]
    z = st[0, 1] + st[0, 3] * tau - 0.5 * P["grav"] * tau**2 - P["amp"] * (s - st[0, 5] - P["omega"] * tau * st[0, 6])
    below = np.nonzero(z - level <= 0.0)[0]
    below = below[below > 0]
    return (ts[below[0]] if below.size else math.inf), ts[1] - ts[0]


def _root_cases():
    rng = np.random.default_rng(7)
    cases = []
    for alpha in (0.5, 2.0, 3.0, 20.0, 200.0):
        for _ in range(12):  # generic flights from just above the bottom
            cases.append((alpha, 1.0 + rng.uniform(0, 3.0), rng.uniform(-2, 2), rng.uniform(0, 10)))
        for t0 in np.linspace(0, 4.6, 9):  # a grain at rest on the bottom (a hair above), at every phase
            cases.append((alpha, 1.0 + 1e-12, 0.0, t0))
    return cases


@pytest.mark.parametrize("alpha, z0, vz0, t0", _root_cases())
def test_bottom_root_finder_never_misses_a_root(alpha, z0, vz0, t0):
    """First root of z(t) = d/2 against a 4·10⁵-point scan over one period: the finder's root must lie within
    one grid step of the scan's first sign change (or both find none). Cases: generic flights, a grain at rest
    on the bottom at every phase (as the container turns over it lifts off, or stays), α from 0.5 to 200."""
    c = Container.from_alpha(26.0, 1.1, alpha, 1.0)
    sim = EventSimulation([[13.0, z0]], [[0.0, vz0]], rules=collision_rules(PAPER), container=c, dt=0.1,
                          gravity=1.0)
    sim.st[0, 4], sim.st[0, 5], sim.st[0, 6] = t0, math.sin(c.omega * t0), math.cos(c.omega * t0)
    t_max = t0 + c.period
    root, stat = ev.first_root(sim.st, 0, t0, 1.0, 1.0, t_max, sim.P)
    ref, h = _brute_first_root(sim.st, 1.0, t0, t_max, sim.P)
    assert stat == 0
    if math.isinf(ref):
        assert math.isinf(root)
    else:
        # the finder may stop up to FTOL early, i.e. at most a grid step before the scan's first point below
        assert ref - h - 1e-9 <= root <= ref + 1e-12


@pytest.mark.parametrize("depth", [1e-4, 1e-6, -1e-6, -1e-4])
def test_bottom_root_finder_grazing(depth):
    """Grazing: a flight whose lowest point is ``depth`` below (> 0: crosses, a root) or above (< 0: misses) the
    level. The finder sees a dip of 1e-6 mm (width ≈ 3e-3 cs) and never invents one."""
    c = Container.from_alpha(26.0, 1.1, 2.0, 1.0)
    sim = EventSimulation([[13.0, 5.0]], [[0.0, 1.0]], rules=collision_rules(PAPER), container=c, dt=0.1, gravity=1.0)
    # the lowest point of the flight after it turns down: find it on a fine grid, put the level at depth from it
    ts = np.linspace(0.0, 2 * c.period, 2_000_001)
    tau = ts
    z = 5.0 + tau - 0.5 * tau**2 - 1.1 * (np.sin(c.omega * ts) - c.omega * tau)
    k = np.argmax(z)  # the apex, then use the trajectory as a dome: a roof at apex - depth is a "ceiling" level
    level = z[k] - depth
    root, stat = ev.first_root(sim.st, 0, 0.0, level, -1.0, 2 * c.period, sim.P)  # f = level - z >= 0
    assert stat == 0
    if depth > 0:
        assert math.isfinite(root) and level - ev.flight(sim.st, 0, root, sim.P)[1] <= 1e-12
        assert root <= ts[k]
    else:
        assert math.isinf(root)


def test_overlap_and_storm_are_named_errors():
    """An approaching overlapping pair stops the run with the grains and time; the event cap stops a grain
    rattling in a narrow box (each an EventError, an EngineError: CLI exit 3)."""
    from vibrobed.engines.base import EngineError

    sim = _sim([[50.0, 50.0], [51.0, 50.0]], [[1.0, 0.0], [-1.0, 0.0]])
    with pytest.raises(EventError, match="overlap") as e:
        sim.advance(1)
    assert isinstance(e.value, EngineError) and {e.value.grain, e.value.other} == {0, 1}
    # a grain rattling elastically in a box 1e-3 mm wider than itself: ~10⁵ events in 100 cs, cap 5 per cs
    sim = _sim([[1.0005, 50.0]], [[1.0, 0.0]], rules=CollisionRules.elastic(), width=2.001)
    sim.max_events_per_period = 5
    with pytest.raises(EventError, match="storm"):
        sim.advance(2000)


def test_hard_rest_state_removes_overlaps_of_a_full_row():
    """A row of 13 soft disks squeezed into 13 d0 (overlaps 1e-4 mm) separates into a row of hard disks of
    d0 (1 − 1e-4) with the bottom gap opened (tolerance: the separation's 1e-10 d0)."""
    d = 2.0 * (1 - 1e-4)
    x = np.linspace(1.0, 25.0, 13)
    pos = np.column_stack([x * (1 - 1e-5) + 1e-5 * 13, np.full(13, 0.9999)])
    hard = hard_rest_state(pos, d, 26.0, 5e-7)
    dx = np.diff(hard[:, 0])
    assert dx.min() >= d * (1 - 1e-10)
    assert hard[:, 1].min() == pytest.approx(0.5 * d + 5e-7, rel=1e-12)
    assert hard[:, 0].min() >= 0.5 * d and hard[:, 0].max() <= 26.0 - 0.5 * d


def _separate_double_loop(pos, d, width, gap, tol, max_sweeps):
    """The separation written as the plain O(N²) double loop (the specification the cell version must meet)."""
    n, target = len(pos), d + gap
    lo, hi = 0.5 * target, width - 0.5 * target
    for _ in range(max_sweeps):
        moved = False
        for i in range(n):
            for k, bound, up in ((1, lo, True), (0, lo, True), (0, hi, False)):
                if (pos[i, k] < bound) if up else (pos[i, k] > bound):
                    pos[i, k] = bound
                    moved = True
        for i in range(n):
            for j in range(i + 1, n):
                dx, dz = pos[j, 0] - pos[i, 0], pos[j, 1] - pos[i, 1]
                r2 = dx * dx + dz * dz
                if r2 < (target - tol) * (target - tol):
                    r = math.sqrt(r2)
                    if r == 0.0:
                        dx, dz, r = 0.0, 1.0, 1.0
                    push = 0.5 * (target - r)
                    ux, uz = dx / r, dz / r
                    pos[i, 0] -= push * ux
                    pos[i, 1] -= push * uz
                    pos[j, 0] += push * ux
                    pos[j, 1] += push * uz
                    moved = True
        if not moved:
            return True
    return False


@pytest.mark.parametrize("case", ["settled", "random", "coincident", "far push"])
def test_separation_with_cells_is_the_double_loop(case):
    """The separation bins the grains into cells (O(N) per sweep, so that N = 10⁴ is quick) but must push the
    same pairs in the same order as the double loop: identical positions, to the bit. 'settled': a soft bed's
    overlaps (1e-4 d0, the cells hold); 'random': grains dropped anywhere, overlaps up to d0; 'coincident': two
    centres on one point; 'far push': grain 0 is pushed 1 mm, out of its cells' reach, onto grain 2 (the rest of
    that sweep then compares every pair, as the double loop does)."""
    from vibrobed.engines.event.kernels.separate import separate_kernel

    rng = np.random.default_rng(7)
    d, width = 2.0 * (1 - 1e-4), 16.0
    if case == "random":
        pos = np.column_stack([rng.uniform(0, width, 40), rng.uniform(0, 12, 40)])
    elif case == "far push":
        pos = np.array([[5.0, 5.0], [5.001, 5.0], [2.1, 5.0]])
    else:
        x, z = np.meshgrid(1.0 + 2.0 * np.arange(8), 1.0 + 1.7320508 * np.arange(5))
        pos = np.column_stack([x.ravel() + 1.0 * (np.arange(40) // 8 % 2), z.ravel()])
        pos[:, 0] = np.minimum(pos[:, 0], width - 1.0)
        pos += rng.normal(0, 2e-4, pos.shape)
        if case == "coincident":
            pos[5] = pos[6]
    a, b = pos.copy(), pos.copy()
    assert separate_kernel(a, d, width, 1e-4, 1e-10, 100_000) == _separate_double_loop(b, d, width, 1e-4, 1e-10,
                                                                                       100_000)
    assert np.array_equal(a, b)


def test_the_parameter_record_holds_the_set_up_by_name():
    """The kernels read one named record: its fields are the set-up's numbers, recomputed here from their
    definitions (docs/event-engine.md): M = g + A0 ω², cells of L/nx, the horizon one period, a sample every
    T/samples_per_period, the rules' restitutions. The report of a chunk reads back as Python numbers."""
    c = Container.from_alpha(26.0, 1.1, 2.0, 1.0)
    rules = collision_rules(PAPER)
    sim = EventSimulation([[5.0, 5.0], [9.0, 5.0]], rules=rules, container=c, dt=c.period / 20, gravity=1.0,
                          samples_per_period=400, max_events_per_period=1000.0)
    P = sim.P
    assert P.dtype == ev.PARAMS and P.dtype.isalignedstruct
    assert P["acc_bound"] == 1.0 + c.amplitude * c.omega**2 and P["omega"] == c.omega and P["amp"] == c.amplitude
    assert P["nx"] == sim.nx == 12 and P["cell_w"] == 26.0 / 12 == P["cell_h"] and P["width"] == 26.0
    assert P["horizon"] == c.period and P["sample_dt"] == c.period / 400
    assert (P["radius"], P["diam"], P["grav"], P["tc"]) == (1.0, 2.0, 1.0, rules.pair_time)
    assert (P["eps_pair"], P["tan_pair"], P["eps_bottom"], P["tan_bottom"], P["eps_side"], P["tan_side"]) == (
        rules.pair_normal, rules.pair_tangential, rules.bottom_normal, rules.bottom_tangential, rules.side_normal,
        rules.side_tangential)
    assert P["resting"] == 1 and P["root_tol"] == 1e-13 and P["overlap_tol"] == 2e-9
    sim.advance(40)  # two periods: both grains fall onto the bottom, 4 mm apart (they never meet)
    rep = ev.read_report(sim._report)
    assert rep.status == 0 and rep.events == sim.totals[0] and rep.pair == 0 and type(rep.wall) is int


def test_error_codes_are_disjoint_from_the_soft_engines_and_an_error_names_its_event():
    """The event engine's failures (101–105) share no value with the soft engine's codes (1–5; 0 is "no error" in
    both). An overlap found in the second chunk is raised with its code as the enum member, the event number of the
    run (every event popped before it, as ``totals[0]``) and the step the chunk started at."""
    from vibrobed.engines.soft.kernels.layout import Error as SoftError

    assert {int(e) for e in Error} & {int(e) for e in SoftError} == {0}
    assert all(int(e) >= 100 for e in Error if e != Error.NONE)
    sim = _sim([[50.0, 50.0], [53.0, 50.0], [10.0, 50.0]], [[0.0, 0.0], [0.0, 0.0], [-1.0, 0.0]])
    sim.advance(200)  # 10 cs: grain 2 meets the left wall at t = 9 cs (one event, then its next prediction)
    before = int(sim.totals[0])
    assert before >= 1 and sim.totals[2] == 1
    sim.st[1, 0] = 51.0  # grains 0 and 1 now overlap by 1 mm, and approach
    sim.st[1, 2] = -1.0
    with pytest.raises(EventError, match="overlap") as e:
        sim.advance(1)
    assert e.value.code is Error.OVERLAP and e.value.step == 200 and e.value.event == before
    assert {e.value.grain, e.value.other} == {0, 1} and "from step 200" in str(e.value)


def test_the_0_2_import_paths_still_serve_the_event_engine():
    """vibrobed 0.2's ``vibrobed.engine.event`` imports, with a DeprecationWarning, as the kernels package: its
    run_events, and its slot names as field names (``sim.P[P_TC]`` reads the TC duration, as in 0.2);
    ``vibrobed.event_engine`` still holds the preparation functions."""
    import importlib
    import sys
    import warnings

    for name in ("vibrobed.engine.event", "vibrobed.event_engine"):
        sys.modules.pop(name, None)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        importlib.import_module("vibrobed.engine")  # the parent (the soft kernels) warns on its own
    with pytest.warns(DeprecationWarning, match="vibrobed.engines.event.kernels"):
        old = importlib.import_module("vibrobed.engine.event")
    assert old is ev and old.run_events is ev.loop.run_events and old.REST == ev.ST_REST
    sim = _sim([[40.0, 50.0]], [[1.0, 0.0]], tc=0.004)
    assert sim.P[old.P_TC] == 0.004 and sim.P[old.P_TAN_W] == collision_rules(PAPER).side_tangential
    with pytest.warns(DeprecationWarning):
        old_sim = importlib.import_module("vibrobed.event_engine")
    assert old_sim.hard_rest_state is hard_rest_state and old_sim.EventSimulation is EventSimulation
