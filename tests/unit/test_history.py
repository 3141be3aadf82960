"""The contacts' history (friction spring ξ, largest overlap) belongs to the contact: it follows
its grain pair through list rebuilds and checkpoints, bit for bit."""

import numpy as np
import pytest

from vibrobed import Container, Simulation
from vibrobed.contact.model import ContactModel
from vibrobed.engines.soft.kernels import new_lists
from vibrobed.engines.soft.kernels.generic import carry_history, save_history
from vibrobed.engines.soft.preparation import come_to_rest, place_grains

WIDTH = 26.0


def test_history_follows_the_pair_whatever_the_new_order():
    rng = np.random.default_rng(3)
    n, m = 50, 120
    pairs = set()
    while len(pairs) < m:
        i, j = rng.choice(n, 2, replace=False)
        pairs.add((int(min(i, j)), int(max(i, j))))
    pairs = sorted(pairs)
    old = new_lists(n, 400, 64)
    for q, (i, j) in enumerate(pairs):
        old.pi[q], old.pj[q] = (i, j) if q % 2 else (j, i)
        old.hist[0, q] = rng.normal() if q % 3 else 0.0  # some pairs without history
        old.hist[1, q] = abs(rng.normal()) if q % 3 else 0.0
    old.n_pairs[0] = m
    xi = {tuple(sorted((int(old.pi[q]), int(old.pj[q])))): (old.hist[0, q], old.hist[1, q]) for q in range(m)}
    k = save_history(old, n)
    # the rebuilt list: shuffled, orientations flipped at random, a few new pairs
    perm = rng.permutation(m)
    new_pairs = [pairs[p] for p in perm] + [(0, n - 1)]
    for q, (i, j) in enumerate(new_pairs):
        flip = rng.uniform() < 0.5
        old.pi[q], old.pj[q] = (j, i) if flip else (i, j)
    old.n_pairs[0] = len(new_pairs)
    carry_history(old, n, k)
    for q in range(len(new_pairs)):
        i, j = int(old.pi[q]), int(old.pj[q])
        want = xi.get((min(i, j), max(i, j)), (0.0, 0.0))
        # ξ is symmetric in the pair (v_t is the same seen from i or from j): never flipped
        assert old.hist[0, q] == want[0]
        assert old.hist[1, q] == want[1]


def _frictional_bed(integrator="gear5"):
    m = ContactModel(contact_time=0.01, friction=0.5, rotation=True, law="hertz")
    sim = Simulation(place_grains(60, WIDTH, 2.0, 1), contact=m, container=Container(WIDTH), dt=2e-4,
                     integrator=integrator)
    come_to_rest(sim, max_time=30)  # a resting bed: its contacts hold static friction in their springs
    return m, sim


def test_physics_does_not_depend_on_the_list_skin():
    # the skin decides only when the list is rebuilt and in which order it stores pairs; with the
    # history carried correctly two skins give the same motion to round-off (5e-12 mm over 400
    # steps: reassociated sums, amplified by the bed's chaos; a flipped spring gave 1e-2 mm)
    m = ContactModel(contact_time=0.1, friction=0.5, rotation=True)
    s = Simulation(place_grains(100, WIDTH, 2.0, 1), contact=m, container=Container(WIDTH), dt=0.002)
    come_to_rest(s, max_time=200)
    box = Container.from_alpha(WIDTH, 1.1, 2.0, 1.0)
    a, b = (Simulation(s.positions, contact=m, container=box, dt=0.002, skin=k) for k in (0.1, 0.2))
    rebuilds = 0
    for _ in range(400):
        rebuilds += a.advance(1).rebuilds + b.advance(1).rebuilds
    assert rebuilds > 2  # the lists were rebuilt, at different times
    assert np.abs(a.positions - b.positions).max() < 5e-12


def test_history_survives_rebuilds_and_state_bit_identically():
    m, sim = _frictional_bed()
    st = sim.get_state()
    assert np.count_nonzero(st["pair_hist"][0]) > 10  # sticking and sliding contacts hold a spring
    # a forced rebuild keeps every contact's spring (looked up by grain pair)
    before = {tuple(sorted(p)): h for p, h in zip(st["pairs"].T.tolist(), st["pair_hist"][0])}
    v, w = np.abs(sim.velocities).max(), np.abs(sim.angular_velocities).max()
    step_bound = 1.01 * (2 * np.sqrt(2) * v + 2 * w * 1.0) * sim.dt  # |v_t| <= |w_ij| + (|ω_i| + |ω_j|) R
    sim._invalidate_list()
    sim.advance(1)
    st1 = sim.get_state()
    moved = 0
    for p, h in zip(st1["pairs"].T.tolist(), st1["pair_hist"][0]):
        key = tuple(sorted(p))
        if h != 0.0:
            assert key in before and before[key] != 0.0  # no spring appears from nowhere in one step
            # one step changes a spring by |v_t| dt at most; a sign flip (the list storing the
            # pair the other way round) would change it by twice its length
            assert abs(h - before[key]) <= step_bound, key
            moved += 1 if abs(before[key]) > 10 * step_bound else 0
    assert moved > 10  # springs long enough that a flip would have shown
    # get_state/set_state: a twin continues bit-identically, through the shaking and its rebuilds
    sim.set_container(Container.from_alpha(WIDTH, 1.1, 2.0, 1.0))
    sim.advance(500)
    twin = Simulation(sim.positions, contact=m, container=sim.container, dt=sim.dt)
    twin.set_state(sim.get_state())
    sim.advance(2000)
    twin.advance(2000)
    np.testing.assert_array_equal(sim.g, twin.g)
    np.testing.assert_array_equal(sim.get_state()["pair_hist"], twin.get_state()["pair_hist"])


# the viscous pairs with Coulomb walls are a kernel variant of their own (about 25 CPU-s of a cold suite): slow
@pytest.mark.parametrize("pairs", [{"friction": 0.5}, pytest.param({}, marks=pytest.mark.slow, id="viscous")])
def test_coulomb_walls_keep_their_springs_through_state_bit_identically(pairs):
    # μ_w on the side walls and the bottom: the walls keep their springs per grain and wall, the pairs theirs
    # only when they have friction (the paper's viscous pairs keep none), and a twin made from get_state continues
    # bit-identically
    m = ContactModel(contact_time=0.01, wall_friction=0.5, bottom_friction=0.3, rotation=True, **pairs)
    assert m.wall_history and m.has_history == bool(pairs)
    sim = Simulation(place_grains(60, WIDTH, 2.0, 1), contact=m, container=Container(WIDTH), dt=2e-4)
    come_to_rest(sim, max_time=30)  # at rest: the grains on the bottom and at the side walls hold their springs
    sim.set_container(Container.from_alpha(WIDTH, 1.1, 2.0, 1.0))
    st = sim.get_state()
    assert np.count_nonzero(st["wall_hist"][0]) > 3 and (np.count_nonzero(st["pair_hist"]) > 0) == bool(pairs)
    twin = Simulation(sim.positions, contact=m, container=sim.container, dt=sim.dt)
    twin.set_state(st)
    sim.advance(2000)
    twin.advance(2000)
    np.testing.assert_array_equal(sim.g, twin.g)
    np.testing.assert_array_equal(sim.get_state()["wall_hist"], twin.get_state()["wall_hist"])
