"""The contact-dynamics engine as vibrobed knows it (:class:`vibrobed.engines.base.EngineKind`).

Rigid disks stepped by Moreau–Jean's scheme, every contact's impulse solved at once with Newton's restitution
and Coulomb's cone (docs/moreau-engine.md). Its settings are the config's ``moreau_*`` fields (in a TOML file
also as a ``[moreau]`` table). Its bed is the soft engine's settled bed at :func:`prepare_contact_time`, its
overlaps pushed apart. Nothing at this module's top level imports compiled code.
"""

from __future__ import annotations

import math
from pathlib import Path

NAME = "moreau"
DESCRIPTION = "rigid disks, contact dynamics (Moreau-Jean steps, Coulomb friction held at lasting contacts)"
SETTINGS = ("moreau_steps_per_period", "moreau_tolerance", "moreau_sweeps", "moreau_prepare_contact_time")
ALWAYS_KEYED: tuple[str, ...] = ()
TIME_STEPPED = False  # its step is T / moreau_steps_per_period, not t_c / dt_fraction
# Rough wall time of one step per grain: 0.53 s a period at 1000 steps and 1.55 s at 2000, N = 100, α = 2, μ = 0.5 with
# rotation (benchmarks/results/moreau/step.txt, 2 cores shared): 5e-6 to 8e-6 s; 90 Gauss–Seidel sweeps a step
SECONDS_PER_STEP_GRAIN = 6e-6


def check(config) -> str | None:
    """Rigid disks have no contact law: only the linear law's restitution (constant ε) is meant, unclipped."""
    if config.contact_law != "linear":
        return (f"contact_law: the moreau engine's rigid disks take the linear law's constant restitution only, got "
                f"contact_law = {config.contact_law!r}")
    if config.clip_normal:
        return "clip_normal: the moreau engine's rigid disks take the linear law's constant restitution only, unclipped"
    viscous = _viscous_partners(config)
    if viscous:
        return (f"friction_coefficient: the moreau engine needs Coulomb friction at every partner; {', '.join(viscous)} "
                f"keep the paper's viscous friction, which locks every lasting contact of rigid disks (set "
                f"friction_coefficient, and wall_friction/bottom_friction finite; the event engine runs the viscous model)")
    from vibrobed.engines.soft.kind import preparation_refusal

    return preparation_refusal(config, prepare_contact_time(config))


def _viscous_partners(config) -> list[str]:
    """The partners (pairs, side walls, bottom) whose friction is the paper's unbounded viscous one."""
    from vibrobed.engines.common import contact_model

    m = contact_model(config)
    out = [] if m.coulomb else ["the pairs"]
    out += [] if m.side_coulomb[0] and math.isfinite(m.side_coulomb[1]) else ["the side walls"]
    out += [] if m.bottom_coulomb[0] and math.isfinite(m.bottom_coulomb[1]) else ["the bottom"]
    return out


def warnings(config) -> list[str]:
    """A coarse step: fewer than 200 steps a period resolve neither the flight nor the impacts' penetration."""
    if config.moreau_steps_per_period < 200:
        return [f"moreau_steps_per_period = {config.moreau_steps_per_period}: a step of T/{config.moreau_steps_per_period} "
                f"lets fast impacts overlap by up to h v/2 and coarsens the flight (docs/moreau-engine.md, The step)"]
    return []


def likely_cause(config, error) -> str | None:
    """A contact-dynamics error names its cause itself (overlap, contacts, non-finite)."""
    return None


def prepare_contact_time(config) -> float:
    """max(t_c, moreau_prepare_contact_time) [cs]: the soft bed it starts from is the rigid one's t_c → 0 limit."""
    return max(config.contact_time, config.moreau_prepare_contact_time)


def steps_per_period(config, sampling: int) -> int:
    """``moreau_steps_per_period`` rounded up to a multiple of ``sampling`` (independent of t_c)."""
    return sampling * math.ceil(config.moreau_steps_per_period / sampling)


def log_preparation_steps(config, log_soft_steps: float, log_steps_per_period: float) -> float:
    """The soft preparation's steps."""
    return log_soft_steps


def log_seconds(config, log_prep_steps: float, log_shake_steps: float, log_step_seconds: float) -> float:
    """The soft preparation's steps at the soft step's cost, plus the shaking at SECONDS_PER_STEP_GRAIN × N a step."""
    from vibrobed.config.budget import logadd

    shake = (math.log(config.transient + config.periods) + math.log(config.moreau_steps_per_period)
             + math.log(SECONDS_PER_STEP_GRAIN * config.n_grains))
    return logadd(log_prep_steps + log_step_seconds, shake)


def budget_extras(config, seconds: float) -> dict:
    """The estimate of the wall time, with the shaking at this engine's cost (:func:`log_seconds`)."""
    return {"seconds": seconds}


def impact_rules(config):
    """The :class:`~vibrobed.engines.moreau.simulation.ImpactRules` of ``config``: ε per partner
    (:func:`vibrobed.engines.event.simulation.collision_rules`), μ and β0 per partner as the event engine's rough disks
    (:func:`vibrobed.engines.event.kind.rough_rules`: β0 from the soft tangential spring)."""
    from vibrobed.engines.common import contact_parameters
    from vibrobed.engines.event.kind import rough_rules
    from vibrobed.engines.event.simulation import collision_rules
    from vibrobed.engines.moreau.simulation import ImpactRules

    r = collision_rules(contact_parameters(config))
    g = rough_rules(config)
    return ImpactRules(r.pair_normal, r.bottom_normal, r.side_normal, float(g.mu_pair), float(g.mu_bottom),
                       float(g.mu_side), float(g.beta_pair), float(g.beta_bottom), float(g.beta_side))


def create(config, positions, container, dt: float):
    """A :class:`~vibrobed.engines.moreau.simulation.MoreauSimulation` of ``config`` at rest at ``positions``."""
    from vibrobed.engines.common import grain_diameters
    from vibrobed.engines.moreau.simulation import MoreauSimulation

    d = grain_diameters(config)
    return MoreauSimulation(
        positions, rules=impact_rules(config), container=container, dt=dt,
        diameters=config.diameter if d is None else d, diameter=config.diameter, gravity=config.gravity,
        rotation=config.rotation, tolerance=config.moreau_tolerance, max_sweeps=config.moreau_sweeps,
    )


def prepare(config, shaken, dt: float, prepared_dir: Path | None = None, progress=None):
    """The soft engine's settled bed at :func:`prepare_contact_time` (shared with the soft runs at that t_c), its
    overlaps (≈ weight/K) pushed apart for equal disks (:func:`vibrobed.engines.event.preparation.separate`;
    a polydisperse bed keeps them, a few 10⁻⁴ d0); the grains start at rest."""
    import numpy as np

    from vibrobed.engines.base import Prepared
    from vibrobed.engines.event.preparation import separate
    from vibrobed.engines.soft import kind as soft

    bed = soft.soft_bed(config, prepare_contact_time(config), shaken, prepared_dir, progress)
    pos = bed.rest_positions
    if config.diameter_spread == 0.0:
        pos = separate(pos, config.diameter, config.box_width)
    engine = create(config, pos, shaken, dt)
    engine.reset_averages()
    return Prepared(engine, float(np.mean(pos[:, 1])), pos, bed.settled, bed.settle_time, bed.settle_seconds)
