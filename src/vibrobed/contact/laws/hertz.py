"""Hertz contact with Tsuji-type damping (grains are spheres moving in a plane).

Normal force on a contact of overlap δ, approach rate v_n, reduced mass m_eff::

    F_n = K_H δ^{3/2} + c sqrt(m_eff K_H) δ^{1/4} v_n,     K_H = k_H sqrt(R_eff)

R_eff = R_i R_j/(R_i + R_j) for a pair and R for a flat wall, so a wall contact of equal
grains is sqrt(2) stiffer than a pair contact; c is the same everywhere (the lateral
walls multiply it by wall_factor). With this damping the restitution depends on c alone,
not on the impact speed v, and the contact time scales as t_c ∝ (m_eff/K_H)^{2/5} v^{-1/5}.
In the scaled variables x = L X, t = τ T (L = (m v²/K)^{2/5}, τ = L/v) a head-on impact obeys

    X'' + c X^{1/4} X' + X^{3/2} = 0,   X(0) = 0, X'(0) = 1,

whose first return to X = 0 gives T(c) and ε(c) = −X'(T). No closed form exists: it is
solved once (scipy DOP853, rtol 1e-12; T and ε agree to < 1e-9 with rtol 1e-10) and c is found
from ε by Brent's method, K_H of the d0 pair from t_c at the reference impact speed v_ref:
K = m (T / (t_c v_ref^{1/5}))^{5/2}, m = m0/2.
The viscous tangential dashpot is the normal one at that overlap times D_t/D_n; with
Coulomb friction the tangential spring is K_t = ratio · K_H δ^{1/2} (it grows with the
contact radius, as in Hertz–Mindlin). Per-contact history: none. Its parameter: the impact
speed v_ref [mm/cs] at which a pair has (ε, t_c). What a law module declares:
:mod:`vibrobed.contact.law`; see docs/contact-laws.md.
"""

from __future__ import annotations

import math
from functools import lru_cache

from vibrobed._jit import njit
from vibrobed.contact.law import Oscillator, Parameter

DESCRIPTION = "Hertz with Tsuji damping"
PARAMETERS = (Parameter("reference_velocity", "--v-ref", "impact speed [mm/cs] at which a Hertz contact has (eps, t_c)"),)
HISTORY = ()
RTOL = 1e-12
SPEEDS = (("quarter", 0.25), ("ref", 1.0), ("four", 4.0))  # the summary's impact speeds, × v_ref


@lru_cache(maxsize=256)
def scaled_impact(c: float) -> tuple[float, float]:
    """(T, ε) of the scaled head-on impact with damping constant ``c`` (ε = 0 if it never rebounds)."""
    import numpy as np
    from scipy.integrate import solve_ivp

    def rhs(_, y):
        x = max(y[0], 0.0)
        return [y[1], -c * x**0.25 * y[1] - x**1.5]

    def back(_, y):
        return y[0]

    back.terminal, back.direction = True, -1
    sol = solve_ivp(rhs, (0.0, 100.0), [0.0, 1.0], method="DOP853", rtol=RTOL, atol=1e-14, events=back,
                    first_step=1e-6)
    if not sol.t_events[0].size:
        return math.inf, 0.0
    return float(sol.t_events[0][0]), float(-np.asarray(sol.y_events[0])[0, 1])


@lru_cache(maxsize=64)
def damping_for(restitution: float) -> float:
    """The Tsuji constant c that gives ``restitution`` (Brent's method to 1e-13)."""
    from scipy.optimize import brentq

    if restitution >= 1.0:
        return 0.0
    hi = 0.1
    while scaled_impact(hi)[1] > restitution:
        hi *= 2.0
    return float(brentq(lambda c: scaled_impact(c)[1] - restitution, 0.0, hi, xtol=1e-14, rtol=1e-13))


def constants(restitution: float, contact_time: float, *, tangential_ratio: float, wall_factor: float,
              reference_velocity: float) -> dict[str, float]:
    """Kernel constants from (ε, t_c [cs]) of a d0 pair at v_ref [mm/cs]: k_H of the pair (per m0), Tsuji's c."""
    if not (reference_velocity is not None and math.isfinite(reference_velocity) and reference_velocity > 0):
        raise ValueError("reference_velocity: the Hertz law needs a finite impact speed v_ref > 0 [mm/cs]")
    c = damping_for(restitution)
    T, _ = scaled_impact(c)
    k_pair = 0.5 * (T / (contact_time * reference_velocity**0.2)) ** 2.5
    return {"kn": k_pair, "kn_wall": math.sqrt(2.0) * k_pair, "k2_ratio": 1.0, "cn": c, "cn_wall": c,
            "ct": tangential_ratio, "ct_wall": tangential_ratio}


def derived(c: dict, side_factor: float, side_t_factor: float) -> dict[str, float]:
    """K_H of a d0 pair and of a d0 grain on a wall (per m0), Tsuji's c on the bottom and on the side walls."""
    return {"K_H_over_m0": c["kn"], "K_H_wall_over_m0": c["kn_wall"], "tsuji_c": c["cn"],
            "tsuji_c_side_wall": side_factor * c["cn"]}


def _contact(k, m, cc, v):
    T, eps = scaled_impact(cc)
    return T * (m / k) ** 0.4 * v**-0.2, eps


def contacts(c: dict, side_factor: float, speed: float) -> dict[str, tuple[float, float]]:
    """(t_c, ε) of head-on contacts at normal impact speed ``speed`` [mm/cs]."""
    return {"pair": _contact(c["kn"], 0.5, c["cn"], speed), "bottom": _contact(c["kn_wall"], 1.0, c["cn"], speed),
            "side_wall": _contact(c["kn_wall"], 1.0, side_factor * c["cn"], speed)}


def extra_summary(c: dict, side_factor: float, parameters: dict) -> dict[str, float]:
    """v_ref, and (t_c, ε) of every partner at v_ref/4, v_ref and 4 v_ref (t_c ∝ v^{-1/5}; ε does not change)."""
    v_ref = parameters["reference_velocity"]
    out = {"v_ref": v_ref}
    for tag, f in SPEEDS:
        for where, (t, e) in contacts(c, side_factor, f * v_ref).items():
            out[f"t_c_{where}_at_{tag}_v_ref"] = t
            out[f"eps_{where}_at_{tag}_v_ref"] = e
    return out


def oscillators(c: dict, side_factor: float, side_t_factor: float, speed: float) -> dict[str, Oscillator]:
    """The contacts linearised at the largest overlap δ of an undamped impact at ``speed``
    (½ m v² = (2/5) K_H δ^{5/2}), where Hertz is stiffest: k = (3/2) K_H δ^{1/2}/m, the dashpot
    c sqrt(m K_H) δ^{1/4}/m, the tangential spring base K_H δ^{1/2}/m (m = m0/2 for a pair, m0 on a wall)."""
    def osc(kh, m, nf=1.0, tf=1.0):  # nf, tf: the side walls' factors of the normal and tangential dashpots
        d = (1.25 * m * speed * speed / kh) ** 0.4
        g = c["cn"] * math.sqrt(m * kh) * d**0.25 / m
        return Oscillator(1.5 * kh * math.sqrt(d) / m, nf * g, tf * c["ct"] * g, kh * math.sqrt(d) / m, d)

    return {"pair": osc(c["kn"], 0.5), "bottom": osc(c["kn_wall"], 1.0),
            "side_wall": osc(c["kn_wall"], 1.0, side_factor, side_t_factor)}


@njit(cache=True, error_model="numpy", inline="always")
def pair_coefficients(p, m_eff, r_ratio):
    """(K_H, c sqrt(m_eff K_H), its tangential share) of a pair; r_ratio = R_eff/(d0/4)."""
    k = p.kn * math.sqrt(r_ratio)
    g = p.cn * math.sqrt(m_eff * k)
    return k, g, p.ct * g


@njit(cache=True, error_model="numpy", inline="always")
def wall_coefficients(p, m, r_ratio):
    """The same on a flat wall; r_ratio = R/(d0/2)."""
    k = p.kn_wall * math.sqrt(r_ratio)
    g = p.cn_wall * math.sqrt(m * k)
    return k, g, p.ct_wall * g


@njit(cache=True, error_model="numpy", inline="always")
def normal(p, delta, vn, k, cn, ct, hist):
    """F_n = K_H δ^{3/2} + c' δ^{1/4} v_n (c' = c sqrt(m_eff K_H)), at least ``p.floor``;
    returns (F_n, tangential dashpot at this overlap, tangential spring base K_H δ^{1/2}, hist)."""
    s = math.sqrt(delta)
    q = math.sqrt(s)
    f = k * delta * s + cn * q * vn
    return (p.floor if p.floor > f else f), ct * q, k * s, hist
