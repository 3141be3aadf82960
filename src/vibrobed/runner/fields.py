"""Phase-resolved continuum fields: packing fraction, mean velocity, granular temperature, kinetic stress, ψ6.

At P phases of the period (``field_phases``, a divisor of ``series_per_period``; ``vibrobed run --fields``:
20, one per series sample), averaged over the measured periods, the grains are coarse-grained onto a grid in the container frame with a Gaussian kernel
(Goldhirsch, Granular Matter 12, 239, 2010; Weinhart et al., Granular Matter 14, 289, 2012)::

    G(r) = exp(−‖r‖²/2w²) / (2π w²),    w = d0/2 (full width at half maximum 1.18 d0)

on square cells of side d0/2. Per phase the sums over grains i of G(r − r_i) times a_i (area), m_i, m_i v_i,
m_i v_i v_i and ‖ψ6,i‖ are accumulated, and at the end

* packing fraction φ = ⟨Σ a_i G⟩, the area of grains per unit area;
* mean velocity u = ⟨Σ m_i v_i G⟩ / ⟨Σ m_i G⟩ (mass-weighted, the Favre average over periods);
* granular temperature T = ⟨‖v − u‖²⟩/2 = (⟨Σ m_i ‖v_i‖² G⟩ / ⟨Σ m_i G⟩ − ‖u‖²)/2 [mm²/cs²];
* kinetic stress σ_ab = ⟨Σ m_i v_a v_b G⟩ − ρ u_a u_b [m0/cs²] (ρ = ⟨Σ m_i G⟩, per mm² of the plane);
* hexatic order ψ6 = ⟨Σ ‖ψ6,i‖ G⟩ / ⟨Σ G⟩, with ψ6,i of each grain's neighbours within 1.2 d0 computed by
  freud (``freud.order.Hexatic``).

Walls: the kernel is reflected at the side walls and at the bottom (each grain has its mirror images across
them), so no grain's area leaks out of the box, and the packing fraction integrates over the grid to the
grains' total area, exactly up to the grid's top edge and the quadrature (``tests/unit/test_fields.py``).
The fields are sampled where the run's chunks of steps end anyway, so a run with fields is bit-identical to the
same run without (stops elsewhere would change the order of the integrator's passes, and with it the rounding).
The kernel is separable, so the sums are two small matrix products per sample (numpy; freud's own
``GaussianDensity`` assumes a periodic box and has no mirror walls, so it is not used here).
"""

from __future__ import annotations

import math

import numpy as np

NAMES = ("mass", "area", "px", "pz", "kxx", "kxz", "kzz", "psi6", "count")


def _kernel_1d(centres: np.ndarray, q: np.ndarray, w: float, walls: tuple[float, ...]) -> np.ndarray:
    """(n, len(centres)) Gaussian weights of points ``q`` on ``centres``, with mirror images across ``walls``."""
    d = centres[None, :] - q[:, None]
    out = np.exp(-0.5 * (d / w) ** 2)
    for wall in walls:
        out += np.exp(-0.5 * ((centres[None, :] - (2.0 * wall - q[:, None])) / w) ** 2)
    return out / (math.sqrt(2.0 * math.pi) * w)


def hexatic(positions: np.ndarray, diameter: float) -> np.ndarray:
    """‖ψ6‖ of each grain over its neighbours within 1.2 d0 (freud), 0 for a grain without neighbours."""
    import freud

    p = np.asarray(positions, dtype=np.float64)
    lo, hi = p.min(axis=0), p.max(axis=0)
    span = float(max(hi - lo)) + 10.0 * diameter
    box = freud.box.Box.square(2.0 * span)  # a box twice the bed's size: no neighbour across its periodic edges
    pts = np.zeros((p.shape[0], 3), dtype=np.float32)
    pts[:, :2] = p - 0.5 * (lo + hi)
    op = freud.order.Hexatic(k=6)
    op.compute((box, pts), neighbors={"r_max": 1.2 * diameter, "exclude_ii": True})
    psi = np.abs(np.asarray(op.particle_order))
    return np.nan_to_num(psi, nan=0.0)


class PhaseFields:
    """Accumulates the fields at ``phases`` phases of the period on a grid of cells of side d0/2 up to ``top`` [mm]."""

    def __init__(self, width: float, top: float, diameter: float, phases: int):
        self.width = float(width)
        self.diameter = float(diameter)
        self.phases = int(phases)
        self.h = 0.5 * self.diameter
        self.w = 0.5 * self.diameter
        self.nx = max(1, math.ceil(self.width / self.h - 1e-9))
        self.nz = max(1, math.ceil(top / self.h))
        self.x = (np.arange(self.nx) + 0.5) * (self.width / self.nx)
        self.z = (np.arange(self.nz) + 0.5) * self.h
        self.sums = np.zeros((len(NAMES), self.phases, self.nz, self.nx))
        self.samples = np.zeros(self.phases, dtype=np.int64)

    def update(self, phase: int, positions, velocities, diameters, masses) -> None:
        p = np.asarray(positions, dtype=np.float64)
        v = np.asarray(velocities, dtype=np.float64)
        m = np.asarray(masses, dtype=np.float64)
        a = 0.25 * math.pi * np.asarray(diameters, dtype=np.float64) ** 2
        gx = _kernel_1d(self.x, p[:, 0], self.w, (0.0, self.width))
        gz = _kernel_1d(self.z, p[:, 1], self.w, (0.0,))
        psi = hexatic(p, self.diameter)
        weights = np.stack([m, a, m * v[:, 0], m * v[:, 1], m * v[:, 0] ** 2, m * v[:, 0] * v[:, 1], m * v[:, 1] ** 2,
                            psi, np.ones_like(m)])
        self.sums[:, phase] += np.einsum("ki,iz,ix->kzx", weights, gz, gx)
        self.samples[phase] += 1

    def fields(self) -> dict[str, np.ndarray]:
        """The averaged fields (phase, z, x); velocity (phase, component, z, x), stress (phase, xx/xz/zz, z, x)."""
        n = np.maximum(self.samples, 1)[:, None, None]
        s = {k: self.sums[i] / n for i, k in enumerate(NAMES)}
        rho = s["mass"]
        with np.errstate(invalid="ignore", divide="ignore"):
            ux, uz = s["px"] / rho, s["pz"] / rho
            temperature = 0.5 * ((s["kxx"] + s["kzz"]) / rho - ux**2 - uz**2)
            psi6 = s["psi6"] / s["count"]
        stress = np.stack([s["kxx"] - rho * ux * ux, s["kxz"] - rho * ux * uz, s["kzz"] - rho * uz * uz], axis=1)
        return {"packing": s["area"], "density": rho, "velocity": np.stack([ux, uz], axis=1),
                "temperature": np.maximum(temperature, 0.0), "stress": stress, "psi6": psi6}

    def state(self) -> dict:
        return {"sums": self.sums.copy(), "samples": self.samples.copy()}

    def set_state(self, s: dict) -> None:
        self.sums = np.array(s["sums"], dtype=np.float64)
        self.samples = np.array(s["samples"], dtype=np.int64)
