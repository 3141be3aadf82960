"""One two-body collision in the real engine: what a parameter set does to an impact.

A grain hits another grain, the bottom or a side wall head-on at normal speed ``speed``
with a tangential relative speed ``tangential`` (no gravity, no shaking). Measured:

* the contact time, from the first zero of the overlap to the end of the force (the
  overlap's return to zero, or to the plastic overlap where the law says its force ends,
  e.g. Walton–Braun's δ0 = δ_max (1 − ε²)), each found by linear interpolation between
  steps (error O(dt²));
* the normal restitution ε = −v_n(after)/v_n(before) of the centres' relative velocity;
* ``dvt_over_vn`` = (v_t before − v_t after)/v_n of the centres' relative tangential
  velocity (> 0 when friction slows the sliding; a sliding impact gives μ (1 + ε), with the partner's own μ
  and ε: a side wall's μ_w (``wall_friction``) and ε_w, Walton's rule).
  Velocities are resolved on the axes of the impact (the initial normal and tangent),
  so an oblique pair impact, whose normal turns by about v_t t_c/d0 during the
  contact, is measured against a fixed frame;
* the grains' final angular velocities [rad/cs] (counter-clockwise in the x–z plane);
* ``beta``, the tangential restitution −g_t(after)/g_t(before) of the slip of the surfaces at the contact
  point, g_t = v_t + (ω_i R_i + ω_j R_j) (the engine's tangent, docs/contact-laws.md): 1 for a perfectly
  rough elastic contact, −1 for no tangential force, between where friction acts (None without slip);
* ``attractive_share``: the normal impulse that pulls (a dashpot at the end of a contact,
  where F_n = K δ + γ v_n < 0) over the one that pushes, summed step by step from the
  changes of the normal approach rate while the grains overlap (0 with ``clip_normal``,
  LAMMPS's ``limit_damping``).

With dt = t_c/1000 (``dt_fraction``), and dt ≤ 2.5e-4/μ for a contact of damping rate μ
when the law's force jumps to zero at the end of the contact (a linear dashpot: it costs
the integrator an error of about 2 μ dt in ε), all are good to about 0.1 % (see the tests).
What a law declares for this (its head-on (t_c, ε), where its force ends, whether it ends
with a jump): :mod:`vibrobed.contact.law`.
"""

from __future__ import annotations

import math

import numpy as np

from vibrobed.contact.model import ContactModel
from vibrobed.container import Container
from vibrobed.engines.soft.simulation import Simulation

PARTNERS = ("grain", "bottom", "side")
_WHERE = {"grain": "pair", "bottom": "bottom", "side": "side_wall"}


def expected(model: ContactModel, partner: str, speed: float) -> tuple[float, float]:
    """(t_c, ε) of a head-on impact at ``speed`` from the model's own formulas."""
    return model.law_spec.contacts(model.constants(), model.wall_factor, speed)[_WHERE[partner]]


def collide(model: ContactModel, partner: str = "grain", speed: float = 1.0, tangential: float = 0.0,
            dt_fraction: float = 1000.0, diameter: float = 2.0, integrator: str = "gear5") -> dict:
    """Run one collision; return the measured and expected figures (see the module docstring)."""
    if partner not in PARTNERS:
        raise ValueError(f"partner must be one of {', '.join(PARTNERS)}, got {partner!r}")
    if not (math.isfinite(speed) and speed > 0):
        raise ValueError("speed: the normal impact speed must be finite and > 0 [mm/cs]")
    if not math.isfinite(tangential):
        raise ValueError("tangential: must be finite [mm/cs]")
    t_exp, eps_exp = expected(model, partner, speed)
    coulomb, mu_t = {"grain": (model.coulomb, model.friction or 0.0), "bottom": model.bottom_coulomb,
                     "side": model.side_coulomb}[partner]
    if not math.isfinite(t_exp):
        raise ValueError("this contact is overdamped: it never rebounds")
    mu = -math.log(eps_exp) / t_exp if eps_exp > 0 else 0.0
    dt = t_exp / dt_fraction
    law = model.law_spec
    if law.abrupt_end and mu > 0:
        dt = min(dt, 2.5e-4 / mu)
    d0 = diameter
    rad = 0.5 * d0
    gap = 5.0 * speed * dt  # the contact starts about 5 steps in
    width = 20.0 * d0
    if partner == "grain":
        pos = [[9.0 * d0, 5.0 * d0], [9.0 * d0 + d0 + gap, 5.0 * d0]]
        vel = [[0.5 * speed, 0.5 * tangential], [-0.5 * speed, -0.5 * tangential]]
    elif partner == "bottom":
        pos, vel = [[10.0 * d0, rad + gap]], [[tangential, -speed]]
    else:
        pos, vel = [[rad + gap, 10.0 * d0]], [[-speed, tangential]]
    sim = Simulation(pos, vel, contact=model, container=Container(width), dt=dt, diameter=d0, gravity=0.0,
                     integrator=integrator, skin=0.1 * d0)

    def overlap_and_rates(s: Simulation):
        p, v = s.positions, s.velocities
        if partner == "grain":
            d = p[1] - p[0]
            w = v[0] - v[1]
            return d0 - float(np.hypot(*d)), float(w[0]), float(w[1])
        if partner == "bottom":
            return rad - p[0, 1], -v[0, 1], v[0, 0]
        return rad - p[0, 0], -v[0, 0], v[0, 1]

    plastic = law.plastic_overlap(eps_exp)  # δ0/δ_max where the force ends
    t_prev, d_prev, vn_prev, _ = sim.time, *overlap_and_rates(sim)
    push = pull = 0.0  # the normal impulse per reduced mass: the approach rate's fall (push) and rise (pull)
    start = end = math.nan
    d_max = 0.0
    limit = int(50 * t_exp / dt)
    for _ in range(limit):
        sim.advance(1)
        d, vn, _ = overlap_and_rates(sim)
        t = sim.time
        if d > 0.0 or d_prev > 0.0:
            push += max(vn_prev - vn, 0.0)
            pull += max(vn - vn_prev, 0.0)
        vn_prev = vn
        if math.isnan(start):
            if d_prev <= 0.0 < d:
                start = t_prev + (t - t_prev) * (-d_prev) / (d - d_prev)
        else:
            d_max = max(d_max, d)
            f_prev, f = d_prev - plastic * d_max, d - plastic * d_max
            if f_prev > 0.0 >= f:
                end = t_prev + (t - t_prev) * f_prev / (f_prev - f)
                break
        t_prev, d_prev = t, d
    if math.isnan(end):
        raise RuntimeError("the grains did not separate within 50 expected contact times")
    # free flight: a few steps let Gear's higher derivatives relax, then the velocities stay put
    sim.advance(20)
    _, vn_after, vt_after = overlap_and_rates(sim)
    w = sim.angular_velocities
    spin = (float(w.sum()) * rad) if w.size else 0.0  # (ω_i + ω_j) R of the pair, ω R of a grain on a wall
    sign = -1.0 if partner == "side" else 1.0  # the left wall's tangent is −z
    slip0, slip1 = sign * tangential, sign * vt_after + spin
    return {
        "partner": partner, "law": model.law, "speed": speed, "tangential": tangential, "dt": dt,
        "t_c": end - start, "eps": -vn_after / speed, "dvt_over_vn": (tangential - vt_after) / speed,
        "omega": [float(w) for w in sim.angular_velocities], "beta": -slip1 / slip0 if slip0 != 0.0 else None,
        "t_c_expected": t_exp, "eps_expected": eps_exp, "attractive_share": pull / push if push > 0 else math.nan,
        "sliding_limit": mu_t * (1.0 + eps_exp) if coulomb else None,
    }
