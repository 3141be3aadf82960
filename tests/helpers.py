"""Small fixtures shared by the tests: one- and two-disk collisions through the engine."""

from __future__ import annotations

import numpy as np

from vibrobed import ContactParameters, Container, Simulation


def collide(positions, velocities, contact: ContactParameters, dt: float, steps: int, width: float = 100.0,
            integrator: str = "gear5", measure=None):
    """Step a tiny system one step at a time with no gravity; return times and ``measure(sim)`` per step."""
    sim = Simulation(positions, velocities, contact=contact, container=Container(width), dt=dt, gravity=0.0,
                     integrator=integrator)
    ts, values = [sim.time], [measure(sim)]
    for _ in range(steps):
        sim.advance(1)
        ts.append(sim.time)
        values.append(measure(sim))
    return sim, np.array(ts), np.array(values)


def zero_crossings(t: np.ndarray, f: np.ndarray) -> list[float]:
    """Times where f changes sign, by linear interpolation between samples."""
    out = []
    for i in np.nonzero(np.diff(np.sign(f)) != 0)[0]:
        out.append(t[i] - f[i] * (t[i + 1] - t[i]) / (f[i + 1] - f[i]))
    return out
