"""The engine's fast paths against independent NumPy computations: wall candidates,
contact collection, flush-to-zero, and the pair list carried across chunks."""

import math
import platform

import numpy as np
import pytest

from vibrobed import ContactParameters, Container, Simulation
from vibrobed.engines.soft.kernels import fpenv
from vibrobed.engines.soft.kernels.forces import collect_contacts, wall_candidates, wall_forces
from vibrobed.engines.soft.preparation import come_to_rest, place_grains

P = ContactParameters.from_restitution(0.9, 0.01)
WIDTH = 26.0


def _shaken_bed(integrator="gear5", seed=1):
    sim = Simulation(place_grains(100, WIDTH, 2.0, seed), contact=P, container=Container(WIDTH), dt=2e-4,
                     integrator=integrator)
    come_to_rest(sim, max_time=100)
    sim.set_container(Container.from_alpha(WIDTH, 1.1, 2.0, 1.0))
    sim.advance(5000)
    return sim


def _numpy_wall_accel(pos, vel, sim):
    """Wall forces per unit mass on every grain, straight from the law (docs/model.md, "The contact law (Eqs. 1–3)")."""
    k, dn, dt_, fw = P.spring_per_mass, P.normal_dissipation, P.tangential_dissipation, P.wall_dissipation_factor
    r = sim.diameter / 2
    x, z = pos[:, 0], pos[:, 1]
    ux, uz = vel[:, 0], vel[:, 1]
    a = np.zeros_like(pos)
    left, right, bottom = r - x, x - (WIDTH - r), r - z
    a[:, 0] += np.where(left > 0, k * left - fw * dn * ux, 0.0)
    a[:, 1] += np.where(left > 0, -fw * dt_ * uz, 0.0)
    a[:, 0] -= np.where(right > 0, k * right + fw * dn * ux, 0.0)
    a[:, 1] += np.where(right > 0, -fw * dt_ * uz, 0.0)
    a[:, 1] += np.where(bottom > 0, k * bottom - dn * uz, 0.0)
    a[:, 0] += np.where(bottom > 0, -dt_ * ux, 0.0)
    return a, int((left > 0).sum() + (right > 0).sum() + (bottom > 0).sum())


def test_wall_candidates_give_every_wall_force():
    # Candidates are chosen at the reference positions; every grain then moves by up to
    # skin/2 in a random direction (the most the alarm allows before a rebuild). The
    # candidate-only wall pass must give exactly the forces of the law applied to all
    # grains. Tolerance 1e-12: same formula, rounding differs only in summation order.
    rng = np.random.default_rng(0)
    sim = _shaken_bed()
    skin = sim.skin
    ref = sim.positions.copy()
    # put some grains right at the walls so that all three walls are exercised
    ref[:5, 0] = 1.0 + rng.uniform(-0.05, 0.05, 5)
    ref[5:10, 0] = WIDTH - 1.0 + rng.uniform(-0.05, 0.05, 5)
    cand = np.zeros(3 * len(ref), dtype=np.int64)
    counts = np.zeros(3, dtype=np.int64)
    wall_candidates(ref[:, 0].copy(), ref[:, 1].copy(), np.array([sim.diameter / 2]), sim.skin, WIDTH, cand, counts)
    assert counts.sum() < len(ref) / 2  # it is a selection, not everything
    for _ in range(20):
        ang = rng.uniform(0, 2 * math.pi, len(ref))
        step = 0.5 * skin * np.sqrt(rng.uniform(0, 1, len(ref)))
        pos = ref + np.c_[np.cos(ang), np.sin(ang)] * step[:, None]
        vel = rng.normal(0, 5.0, pos.shape)
        ax = np.zeros(len(pos))
        az = np.zeros(len(pos))
        nw = wall_forces(pos[:, 0].copy(), pos[:, 1].copy(), vel[:, 0].copy(), vel[:, 1].copy(), 1.0, ax, az,
                         cand, counts, sim._params)
        expected, n_expected = _numpy_wall_accel(pos, vel, sim)
        np.testing.assert_allclose(np.c_[ax, az], expected, rtol=1e-12, atol=1e-12)
        assert nw == n_expected


def test_collected_contacts_are_the_touching_pairs():
    sim = _shaken_bed()
    n_pairs = int(sim._lists.n_pairs[0])
    pi, pj = sim._lists.pi[:n_pairs].copy(), sim._lists.pj[:n_pairs].copy()
    x, z = sim.positions[:, 0].copy(), sim.positions[:, 1].copy()
    touching = np.zeros(n_pairs, dtype=np.int64)
    mask = np.zeros(n_pairs, dtype=np.uint8)
    m = collect_contacts(x, z, pi, pj, n_pairs, 4.0, touching, mask)
    d2 = (x[pj] - x[pi]) ** 2 + (z[pj] - z[pi]) ** 2
    assert m > 10
    np.testing.assert_array_equal(touching[:m], np.nonzero(d2 < 4.0)[0])
    # and the list holds every touching pair of the bed (all-pairs check)
    pos = sim.positions
    dist = np.hypot(*(pos[:, None, :] - pos[None, :, :]).transpose(2, 0, 1))
    iu = np.triu_indices(len(pos), 1)
    all_touching = {(int(a), int(b)) for a, b, d in zip(*iu, dist[iu]) if d < 2.0}
    listed = {tuple(sorted((int(pi[p]), int(pj[p])))) for p in touching[:m]}
    assert listed == all_touching


@pytest.mark.skipif(not fpenv.HARDWARE_FTZ, reason="x86-64 only")
def test_flush_to_zero_inside_kernels_only():
    before = fpenv.mxcsr()
    sim = _shaken_bed()
    sim.advance(100)
    assert fpenv.mxcsr() & fpenv.FTZ_DAZ == before & fpenv.FTZ_DAZ  # restored for NumPy and Python
    # a bed at rest: without flushing, the decaying higher derivatives reach subnormals
    rest = Simulation(place_grains(30, 10.0, 2.0, 2), contact=P, container=Container(10.0), dt=2e-4)
    come_to_rest(rest, max_time=100)
    rest.advance(200_000)
    g = rest.g
    subnormal = (g != 0) & (np.abs(g) < np.finfo(np.float64).tiny)
    assert not subnormal.any()
    assert (g[3:] == 0).any()  # flushed values are exactly zero


@pytest.mark.parametrize("integrator", ["gear5", "verlet"])
def test_pair_list_carries_over_chunks_and_state(integrator):
    sim = _shaken_bed(integrator)
    sim.advance(1)
    rebuilds = 0
    for _ in range(200):  # 200 chunks of one step: not a rebuild per chunk
        rebuilds += sim.advance(1).rebuilds
    assert rebuilds < 20
    # get_state/set_state keeps the list, so a copy continues bit-identically
    state = sim.get_state()
    twin = Simulation(sim.positions, contact=P, container=sim.container, dt=sim.dt, integrator=integrator)
    twin.set_state(state)
    sim.advance(3000)
    twin.advance(3000)
    np.testing.assert_array_equal(sim.g, twin.g)
    # without the list it is rebuilt first: still valid, not necessarily the same bits
    fresh = Simulation(sim.positions, contact=P, container=sim.container, dt=sim.dt, integrator=integrator)
    st = {k: v for k, v in sim.get_state().items() if k in ("g", "step", "dt", "obs")}
    fresh.set_state(st)
    assert fresh.advance(1).rebuilds == 1


def test_invalid_pair_list_is_refused():
    sim = _shaken_bed()
    state = sim.get_state()
    state["pairs"] = state["pairs"].copy()
    state["pairs"][0, 0] = 10_000
    with pytest.raises(ValueError, match="pair list"):
        sim.set_state(state)


def test_platform_flag_matches_machine():
    assert fpenv.HARDWARE_FTZ == (platform.machine().lower() in ("x86_64", "amd64"))


@pytest.mark.parametrize("integrator", ["gear5", "verlet"])
def test_an_integrator_starts_from_the_laws_accelerations(integrator):
    # An integrator starts from one force evaluation at its initial state: its accelerations must be the
    # law's at the initial positions and velocities, here walls and gravity only (grains apart), against
    # NumPy; the step and the positions do not move. Tolerance 1e-12 as above.
    rng = np.random.default_rng(3)
    pos = np.array([[0.9, 4.0], [WIDTH - 0.95, 6.0], [5.0, 0.97], [9.0, 8.0]])  # left, right, bottom, free
    vel = rng.normal(0.0, 1.0, pos.shape)
    dt = 2e-4
    sim = Simulation(pos, vel, contact=P, container=Container(WIDTH), dt=dt, integrator=integrator)
    want, n_walls = _numpy_wall_accel(pos, vel, sim)
    want[:, 1] -= sim.gravity
    got = sim.g[2, :2].T / (0.5 * dt * dt if integrator == "gear5" else 1.0)
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)
    assert n_walls == 3 and sim.last.wall_contacts == 3 and sim.last.pair_contacts == 0
    assert sim.step == 0 and np.array_equal(sim.positions, pos)
