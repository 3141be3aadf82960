"""Legal but dubious settings: one-line warnings before a run (``vibrobed run`` prints them)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from vibrobed.config.budget import WARN_SECONDS, WARN_STEPS, _budget, budget_text, contact_parameters_or_error
from vibrobed.container import max_grains_in_box
from vibrobed.engines.registry import engine_kind

if TYPE_CHECKING:  # for the annotations only
    from vibrobed.config.schema import RunConfig

TANGENTIAL_RESOLUTION = 0.05  # a run should resolve the fastest tangential relaxation: rate × dt below this


def tangential_rate(config: RunConfig) -> float | None:
    """Fastest relaxation rate [cs⁻¹] of the tangential slip at a side wall, with rotation, Coulomb
    friction or a wall_tangential_factor above the wall factor (None for the paper's model, whose rate
    wall_factor·D_t is resolved by its default dt, and for smaller factors).

    The slip u = v_t + ω R of a grain on a wall obeys m_t u'' + γ u' + K_t u = 0 (u' alone without
    the spring), γ = D̃_t·m (D̃_t = wall_factor·D_t unless wall_tangential_factor is set),
    K_t = tangential_stiffness_ratio·K·m, and m_t = m/3 with rotation (a disk: 1/m_t = 1/m + R²/I), m
    without. The fastest root of that equation is the rate. It uses the linear law's constants at the
    run's (ε, t_c), an estimate for the other laws.
    """
    if (config.friction_coefficient is None and not config.rotation
            and side_tangential_factor(config) <= config.wall_factor):
        return None
    p = contact_parameters_or_error(config.restitution, config.contact_time, config.wall_factor,
                                    config.tangential_ratio)
    m_t = 1.0 / 3.0 if config.rotation else 1.0
    a = 0.5 * side_tangential_factor(config) * p.tangential_dissipation / m_t
    w2 = config.tangential_stiffness_ratio * p.spring_per_mass / m_t if config.friction_coefficient is not None else 0.0
    return a + math.sqrt(a * a - w2) if a * a > w2 else math.sqrt(w2)


def _fast_slip_cause(config) -> str:
    causes = (["rotation"] if config.rotation else []) + (
        ["Coulomb friction"] if config.friction_coefficient is not None else []) + (
        [f"wall_tangential_factor = {config.wall_tangential_factor:g}"]
        if side_tangential_factor(config) > config.wall_factor else [])
    return " and ".join(causes)


def side_tangential_factor(config) -> float:
    """D̃_t/D_t of the lateral walls: ``wall_tangential_factor``, or ``wall_factor`` (the paper) when unset."""
    f = config.wall_tangential_factor
    return config.wall_factor if f is None else f


def warnings_for(config: RunConfig) -> list[str]:
    """Legal but dubious settings, each as a one-line warning."""
    out = []
    kind = engine_kind(config.engine)
    rate = tangential_rate(config) if kind.TIME_STEPPED else None  # the step's warnings: runs that step
    dt = config.contact_time / config.dt_fraction
    if rate is not None and rate * dt > TANGENTIAL_RESOLUTION:
        need = math.ceil(rate * config.contact_time / TANGENTIAL_RESOLUTION)
        out.append(
            f"dt_fraction = {config.dt_fraction:g}: with {_fast_slip_cause(config)} the tangential slip at the side "
            f"walls relaxes at about {rate:.3g} cs^-1, which dt = t_c/{config.dt_fraction:g} resolves in "
            f"{1.0 / (rate * dt):.2g} steps; use dt_fraction >= {need} (at t_c/50 Hertz with friction and rotation "
            f"gave J 25 % low against LAMMPS, at t_c/200 they agree)"
        )
    b = _budget(config)
    if b["log_total"] > math.log(WARN_STEPS) or b["log_seconds"] > math.log(WARN_SECONDS):
        out.append(f"{budget_text(config)}; max_steps = {config.max_steps:.3g}")
    if kind.TIME_STEPPED and config.dt_fraction < 20:
        out.append(f"dt_fraction = {config.dt_fraction:g} < 20: fewer than 20 steps per contact resolve it poorly")
    p = contact_parameters_or_error(config.restitution, config.contact_time)
    layers = config.n_grains / max(1, max_grains_in_box(config.box_width, config.diameter))
    overlap = layers * config.gravity / p.spring_per_mass
    if overlap > 0.1 * config.diameter:
        out.append(
            f"contact_time = {config.contact_time:g} cs is so long that the static overlap under the bed's weight "
            f"(about {overlap:.3g} mm) exceeds 10% of d0"
        )
    if config.periods < 20:
        out.append(f"periods = {config.periods} < 20: averages over so few periods are noisy")
    return out + kind.warnings(config)
