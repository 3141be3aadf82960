"""What every engine builds from a config: the contact model, its linear constants, the grains' diameters."""

from __future__ import annotations

import numpy as np

from vibrobed.contact.model import ContactModel
from vibrobed.contact.params import ContactParameters


def contact_parameters(config) -> ContactParameters:
    """The paper's linear constants of ``config`` (whatever its law: the reference (K, D_n) at its (ε, t_c))."""
    return ContactParameters.from_restitution(
        config.restitution, config.contact_time, config.wall_factor, config.tangential_ratio,
        wall_tangential_factor=config.wall_tangential_factor,
    )


def contact_model(config) -> ContactModel:
    """The contact law and options of ``config``."""
    return ContactModel(
        law=config.contact_law, restitution=config.restitution, contact_time=config.contact_time,
        wall_factor=config.wall_factor, tangential_ratio=config.tangential_ratio,
        wall_tangential_factor=config.wall_tangential_factor, reference_velocity=config.reference_velocity,
        friction=config.friction_coefficient,
        wall_friction=config.wall_friction, bottom_friction=config.bottom_friction,
        tangential_stiffness_ratio=config.tangential_stiffness_ratio,
        rotation=config.rotation, diameter_spread=config.diameter_spread, clip_normal=config.clip_normal,
    )


def grain_diameters(config) -> np.ndarray | None:
    """Seeded diameters d0 (1 ± w) [mm] of a polydisperse bed (None for equal grains).

    Drawn from their own stream of the seed, so the placement of a bed does not depend on w."""
    w = config.diameter_spread
    if w == 0.0:
        return None
    rng = np.random.default_rng([config.seed, 1])
    return config.diameter * rng.uniform(1.0 - w, 1.0 + w, config.n_grains)
