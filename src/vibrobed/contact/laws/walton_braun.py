"""Walton–Braun hysteretic law (the paper's ref. [15]): plastic loading, elastic unloading.

With δ_max the largest overlap the contact has reached (its per-contact history)::

    loading  (δ ≥ δ_max):  F_n = K1 δ,                     δ_max ← δ
    unloading (δ < δ_max): F_n = max(0, K2 (δ − δ0)),     δ0 = δ_max (1 − K1/K2)

K2 = K1/ε², so a head-on impact rebounds with ε = sqrt(K1/K2) at any speed, and it lasts
t_c = (π/2)(sqrt(m/K1) + sqrt(m/K2)) (half a loading and half an unloading
oscillation). From (ε, t_c) of a d0 pair (m = m0/2): K1 = m (π (1 + ε) / (2 t_c))².
No normal dashpot, so the lateral-wall factor (which multiplies dashpots) leaves the
walls' normal law unchanged; walls use the same K1 and K2 with the grain's mass, so
their contact lasts sqrt(2) t_c. The viscous tangential dashpot is D_t m with
D_t = (D_t/D_n) · (−ln ε / t_c), the paper's D_t at the same (ε, t_c).
Per-contact history: δ_max [mm]. What a law module declares: :mod:`vibrobed.contact.law`;
see docs/contact-laws.md.
"""

from __future__ import annotations

import math

from vibrobed._jit import njit
from vibrobed.contact.law import Oscillator

DESCRIPTION = "Walton–Braun hysteretic (plastic loading, elastic unloading)"
PARAMETERS = ()
HISTORY = ("largest_overlap",)


def constants(restitution: float, contact_time: float, *, tangential_ratio: float, wall_factor: float) -> dict[str, float]:
    """Kernel constants from (ε, t_c [cs]) of a d0 pair: K1/m0 [cs⁻²], K2/K1 = 1/ε², D_t [cs⁻¹]; no normal dashpot."""
    k1 = 0.5 * (math.pi * (1.0 + restitution) / (2.0 * contact_time)) ** 2
    dt_rate = tangential_ratio * (-math.log(restitution) / contact_time)
    return {"kn": k1, "kn_wall": k1, "k2_ratio": 1.0 / restitution**2, "cn": 0.0, "cn_wall": 0.0,
            "ct": dt_rate, "ct_wall": dt_rate}


def derived(c: dict, side_factor: float, side_t_factor: float) -> dict[str, float]:
    """K1 and K2 (per m0), the tangential dashpot D_t of pairs and bottom and of the side walls."""
    return {"K1_over_m0": c["kn"], "K2_over_m0": c["kn"] * c["k2_ratio"], "D_t": c["ct"],
            "D_t_side_wall": side_t_factor * c["ct"]}


def _contact(k1, k2, m):
    return 0.5 * math.pi * (math.sqrt(m / k1) + math.sqrt(m / k2)), math.sqrt(k1 / k2)


def contacts(c: dict, side_factor: float, speed: float) -> dict[str, tuple[float, float]]:
    """(t_c, ε) of head-on contacts (independent of the speed; no dashpot, so the side walls are the bottom)."""
    k1, k2 = c["kn"], c["kn"] * c["k2_ratio"]
    return {"pair": _contact(k1, k2, 0.5), "bottom": _contact(k1, k2, 1.0), "side_wall": _contact(k1, k2, 1.0)}


def plastic_overlap(restitution: float) -> float:
    """δ0/δ_max = 1 − K1/K2 = 1 − ε² of a head-on contact: where its force ends."""
    return 1.0 - restitution**2


def oscillators(c: dict, side_factor: float, side_t_factor: float, speed: float) -> dict[str, Oscillator]:
    """The contacts as oscillators at their stiffest, unloading (K2 = K1/ε²), per reduced mass m0/2 (pair) or m0
    (walls); no normal dashpot; the overlap of the loading K1."""
    def osc(k1, ct):
        return Oscillator(k1 * c["k2_ratio"], 0.0, ct, k1, speed / math.sqrt(k1))

    return {"pair": osc(2.0 * c["kn"], 2.0 * c["ct"]), "bottom": osc(c["kn_wall"], c["ct_wall"]),
            "side_wall": osc(c["kn_wall"], side_t_factor * c["ct_wall"])}


@njit(cache=True, error_model="numpy", inline="always")
def pair_coefficients(p, m_eff, r_ratio):
    """(K1, no normal dashpot, γ_t = D_t · 2 m_eff) of a pair of reduced mass ``m_eff`` [m0]."""
    return p.kn, 0.0, p.ct * 2.0 * m_eff


@njit(cache=True, error_model="numpy", inline="always")
def wall_coefficients(p, m, r_ratio):
    """(K1, no normal dashpot, γ_t = D_t m) of a grain of mass ``m`` [m0] on a wall."""
    return p.kn_wall, 0.0, p.ct_wall * m


@njit(cache=True, error_model="numpy", inline="always")
def normal(p, delta, vn, k, cn, ct, hist):
    """Loading K1 δ beyond the largest overlap ``hist`` so far, else unloading K2 (δ − δ0) ≥ 0.
    Returns (F_n, γ_t, tangential spring base K1, new largest overlap)."""
    if delta >= hist:
        return k * delta, ct, k, delta
    k2 = k * p.k2_ratio
    f = k2 * (delta - hist * (1.0 - k / k2))
    return (f if f > 0.0 else 0.0), ct, k, hist
