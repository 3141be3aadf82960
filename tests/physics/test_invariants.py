"""Physics invariants: energy without damping, momentum in pair collisions, a bed at rest."""

import numpy as np
import pytest

from vibrobed import ContactParameters, Container, Simulation
from vibrobed.engines.soft.preparation import come_to_rest, place_grains

ELASTIC = ContactParameters(spring_per_mass=ContactParameters.from_restitution(0.9, 0.01).spring_per_mass,
                            normal_dissipation=0.0, tangential_dissipation=0.0)


def total_energy(sim: Simulation) -> float:
    """KE + gravitational PE + spring energy, per unit grain mass, computed here in NumPy
    independently of the engine (all pairs, no neighbour list)."""
    p, v = sim.positions, sim.velocities
    k = sim.contact.spring_per_mass
    d0, r = sim.diameter, sim.diameter / 2
    e = 0.5 * np.sum(v * v) + sim.gravity * np.sum(p[:, 1])
    diff = p[:, None, :] - p[None, :, :]
    dist = np.sqrt(np.sum(diff**2, axis=-1))
    iu = np.triu_indices(len(p), 1)
    delta = np.maximum(d0 - dist[iu], 0.0)
    e += 0.5 * k * np.sum(delta**2)
    for w in (r - p[:, 0], p[:, 0] - (sim.container.width - r), r - p[:, 1]):
        e += 0.5 * k * np.sum(np.maximum(w, 0.0) ** 2)
    return float(e)


@pytest.mark.parametrize("integrator,bound", [("gear5", 1e-4), ("verlet", 1e-2)])
def test_energy_bounded_without_damping(integrator, bound):
    # 30 grains bouncing in a box under gravity, thousands of collisions, no dissipation.
    # Bound: Gear-5 at dt = t_c/50 errs by ~1e-6 of the energy per collision, with signs
    # that mostly cancel; 1e-4 over the run is a drift bound with margin. Verlet is
    # second order (symplectic without velocity forces): its energy error oscillates at
    # O((ω0 dt)²) ≈ 4e-3 during contacts; 1e-2.
    rng = np.random.default_rng(3)
    width = 26.0
    pos = place_grains(30, width, 2.0, seed=1)
    vel = rng.normal(0, 3.0, size=pos.shape)
    sim = Simulation(pos, vel, contact=ELASTIC, container=Container(width), dt=0.01 / 50, integrator=integrator)
    e0 = total_energy(sim)
    energies = []
    for _ in range(40):
        sim.advance(500)  # 40 x 0.1 cs = 4 cs
        energies.append(total_energy(sim))
    assert sim.last.contacts >= 0
    rel = np.abs(np.array(energies) - e0) / e0
    assert rel.max() < bound
    assert sim.mean_height() < 100.0  # the grains stayed in the box


def test_momentum_conserved_in_pair_collision():
    p = ContactParameters.from_restitution(0.9, 0.01)
    # off-centre collision, no gravity: normal and tangential forces act
    sim = Simulation([[40.0, 50.0], [42.1, 50.7]], [[1.3, 0.2], [-0.8, -0.4]], contact=p,
                     container=Container(100.0), dt=0.01 / 50, gravity=0.0)
    m0 = sim.velocities.sum(axis=0)
    sim.advance(600)
    v = sim.velocities
    assert np.allclose(v.sum(axis=0), m0, rtol=0, atol=1e-12)
    assert not np.allclose(v[0], [1.3, 0.2])  # they did collide
    # the tangential dashpot has reduced the relative tangential velocity
    assert np.hypot(*(v[0] - v[1])) < np.hypot(2.1, 0.6)


def test_still_bed_settles_and_stays_at_rest():
    p = ContactParameters.from_restitution(0.9, 0.05)
    width = 26.0
    sim = Simulation(place_grains(60, width, 2.0, seed=4), contact=p, container=Container(width), dt=0.05 / 50)
    settled, _ = come_to_rest(sim, max_time=300, tolerance=1e-8)
    assert settled
    h0 = sim.mean_height()
    ke_scale = sim.n * sim.gravity * sim.diameter  # m0 g d0 per grain
    heights = []
    for _ in range(10):
        sim.advance(2000)  # 10 x 2 cs
        assert sim.kinetic_energy() < 1e-8 * ke_scale
        heights.append(sim.mean_height())
    # "at rest" allows v_rms ~ 1e-4 mm/cs, which decays; the bed may creep by far less
    # than a 1e-4 d0 (shaking changes h_cm by ~0.1-1 mm), and the creep slows down
    assert np.max(np.abs(np.array(heights) - h0)) < 1e-4 * sim.diameter
    assert abs(heights[-1] - heights[-2]) <= abs(heights[1] - heights[0]) + 1e-12
    # the rest state is physical: grains are in the box, above the bottom by about r - overlap
    z = sim.positions[:, 1]
    assert z.min() > 1.0 - 0.05 and z.min() < 1.0
