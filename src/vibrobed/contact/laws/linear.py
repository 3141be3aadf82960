"""The paper's law: linear spring–dashpot (Eqs. 1–2; the default).

Normal force on a contact of overlap δ and normal approach rate v_n (> 0 when the
surfaces approach)::

    F_n = K δ + γ_n v_n,       γ_n = D_n m,   raised to ``floor`` (0 clips the attraction)

with m the mass of the paper's Eq. 2: m0 for equal grains; for a polydisperse pair
2 m_eff (the harmonic mean of the two masses), for a grain on a wall its own mass.
The viscous tangential dashpot is γ_t = D_t m. From (ε, t_c) for a pair of diameter
d0 (reduced mass m0/2), Eqs. 5–6 invert exactly: μ = −ln ε / t_c,
ω0² = (π/t_c)² + μ², K/m0 = ω0²/2, D_n = μ. Walls use the same K; the bottom has
μ = D_n/2 (reduced mass m0), the lateral walls μ = D̃_n/2 = wall_factor·D_n/2.
Per-contact history: none. The normal force jumps to zero as a contact ends (the dashpot still
pulls at the separation speed). What a law module declares: :mod:`vibrobed.contact.law`;
see docs/model.md, "The contact law (Eqs. 1–3)".
"""

from __future__ import annotations

import math

from vibrobed._jit import njit
from vibrobed.contact.law import Oscillator
from vibrobed.contact.params import oscillator_contact

DESCRIPTION = "linear spring–dashpot (the paper, Eqs. 1–2)"
PARAMETERS = ()
HISTORY = ()
ABRUPT_END = True


def constants(restitution: float, contact_time: float, *, tangential_ratio: float, wall_factor: float) -> dict[str, float]:
    """Kernel constants (per unit grain mass m0) from (ε, t_c [cs]) of a d0 pair: K/m0 [cs⁻²], D_n, D_t [cs⁻¹]."""
    mu = -math.log(restitution) / contact_time  # Eqs. 5–6 inverted (ContactParameters.from_restitution)
    k = 0.5 * ((math.pi / contact_time) ** 2 + mu * mu)
    return {"kn": k, "kn_wall": k, "k2_ratio": 1.0, "cn": mu, "cn_wall": mu, "ct": tangential_ratio * mu,
            "ct_wall": tangential_ratio * mu}


def derived(c: dict, side_factor: float, side_t_factor: float) -> dict[str, float]:
    """Constants a user reads (``vibrobed params``, results), with the paper's names."""
    return {"K_over_m0": c["kn"], "D_n": c["cn"], "D_t": c["ct"],
            "D_n_side_wall": side_factor * c["cn"], "D_t_side_wall": side_t_factor * c["ct"]}


def contacts(c: dict, side_factor: float, speed: float) -> dict[str, tuple[float, float]]:
    """(t_c, ε) of a head-on pair, bottom and side-wall contact (independent of the speed)."""
    tp, ep = oscillator_contact(2.0 * c["kn"], c["cn"])
    tb, eb = oscillator_contact(c["kn_wall"], 0.5 * c["cn_wall"])
    ts, es = oscillator_contact(c["kn_wall"], 0.5 * side_factor * c["cn_wall"])
    return {"pair": (tp, ep), "bottom": (tb, eb), "side_wall": (ts, es)}


def oscillators(c: dict, side_factor: float, side_t_factor: float, speed: float) -> dict[str, Oscillator]:
    """The contacts as oscillators (exact: the law is linear): per reduced mass m0/2 (pair) or m0 (walls)."""
    def osc(k, cn, ct):
        return Oscillator(k, cn, ct, k, speed / math.sqrt(k))

    return {"pair": osc(2.0 * c["kn"], 2.0 * c["cn"], 2.0 * c["ct"]), "bottom": osc(c["kn_wall"], c["cn_wall"], c["ct_wall"]),
            "side_wall": osc(c["kn_wall"], side_factor * c["cn_wall"], side_t_factor * c["ct_wall"])}


@njit(cache=True, error_model="numpy", inline="always")
def pair_coefficients(p, m_eff, r_ratio):
    """(K, γ_n, γ_t) of a pair of reduced mass ``m_eff`` [m0] (r_ratio unused: K does not depend on size)."""
    m = 2.0 * m_eff
    return p.kn, p.cn * m, p.ct * m


@njit(cache=True, error_model="numpy", inline="always")
def wall_coefficients(p, m, r_ratio):
    """(K, γ_n, γ_t) of a grain of mass ``m`` [m0] on the bottom (the side walls multiply both dashpots)."""
    return p.kn_wall, p.cn_wall * m, p.ct_wall * m


@njit(cache=True, error_model="numpy", inline="always")
def normal_force(k, cn, delta, vn, floor):
    """F_n = K δ + γ_n v_n (Eqs. 1–2), raised to at least ``floor`` (0 clips the attraction
    at the end of a contact, −inf leaves it). A select, not a branch (NaN passes through),
    so loops calling it vectorise."""
    f = k * delta + cn * vn
    return floor if floor > f else f


@njit(cache=True, error_model="numpy", inline="always")
def normal(p, delta, vn, k, cn, ct, hist):
    """The law for the generic passes: (F_n, γ_t, tangential spring base K, history unchanged)."""
    return normal_force(k, cn, delta, vn, p.floor), ct, k, hist
