"""The soft engine as vibrobed knows it (:class:`vibrobed.engines.base.EngineKind`).

Time-stepped soft disks (Gear-5 or velocity Verlet) with any contact law of
:mod:`vibrobed.contact`: the paper's model. It has no settings of its own beyond the
config's contact and numerics fields. Nothing at this module's top level imports
compiled code.
"""

from __future__ import annotations

import math
from pathlib import Path

NAME = "soft"
DESCRIPTION = "time-stepped soft spheres (the paper)"
SETTINGS: tuple[str, ...] = ()
ALWAYS_KEYED: tuple[str, ...] = ()
TIME_STEPPED = True


def check(config) -> str | None:
    """Refuses a step beyond a contact's stability bound and an impact deeper than the engine allows
    (:func:`vibrobed.engines.soft.stability.refusal`)."""
    from vibrobed.engines.soft.stability import refusal

    return refusal(config)


def warnings(config) -> list[str]:
    """A step close to a stability bound, deep impacts, overdamped partners that hold grains
    (:func:`vibrobed.engines.soft.stability.warnings`)."""
    from vibrobed.engines.soft.stability import warnings as soft_warnings

    return soft_warnings(config)


def likely_cause(config, error) -> str | None:
    """What the pre-run checks tell about a blow-up (:func:`vibrobed.engines.soft.stability.likely_cause`)."""
    from vibrobed.engines.soft.stability import likely_cause as cause

    return cause(config, error)


def prepare_contact_time(config) -> float:
    """The bed is prepared at the run's own contact time [cs]."""
    return config.contact_time


def steps_per_period(config, sampling: int) -> int | None:
    """ceil(T / (t_c/dt_fraction)), rounded up to a multiple of ``sampling`` (None beyond the float range)."""
    omega = math.sqrt(config.alpha * config.gravity / config.amplitude)
    dt = config.contact_time / config.dt_fraction
    if not (0.0 < omega < math.inf and 0.0 < dt < math.inf and 1.0 <= 2.0 * math.pi / omega / dt < 1e300):
        return None
    base = math.ceil(2.0 * math.pi / omega / dt - 1e-9)
    return sampling * math.ceil(base / sampling)


def log_preparation_steps(config, log_soft_steps: float, log_steps_per_period: float) -> float:
    """The soft preparation's steps: the bed is prepared by this engine."""
    return log_soft_steps


def log_seconds(config, log_prep_steps: float, log_shake_steps: float, log_step_seconds: float) -> float:
    """Every step, preparation and shaking alike, costs ``exp(log_step_seconds)``."""
    from vibrobed.config.budget import logadd

    return logadd(log_prep_steps, log_shake_steps) + log_step_seconds


def preparation_refusal(config, contact_time: float) -> str | None:
    """Why this engine could not prepare the bed of ``config`` at ``contact_time`` [cs] (one line), or None: the check
    of :func:`check` at that t_c, for an engine that starts from the soft engine's bed."""
    from types import SimpleNamespace

    from vibrobed.engines.soft.stability import refusal

    why = refusal(SimpleNamespace(**{**config.to_dict(), "contact_time": contact_time}))
    return None if why is None else f"the bed's soft preparation (t_c = {contact_time:g} cs): {why}"


def soft_bed(config, contact_time: float, shaken, prepared_dir: Path | None = None, progress=None):
    """The soft engine's settled bed of ``config`` at ``contact_time`` [cs] (:func:`prepare` at its own step), for an
    engine that starts from it; shared through ``prepared_dir`` with the soft runs at that t_c."""
    from vibrobed.config.budget import steps_per_period as run_steps_per_period

    soft_config = config.replace(engine="soft", contact_time=contact_time)
    return prepare(soft_config, shaken, shaken.period / run_steps_per_period(soft_config), prepared_dir, progress)


def create(config, positions, container, dt: float):
    """A :class:`~vibrobed.engines.soft.simulation.Simulation` of ``config`` at rest at ``positions``."""
    from vibrobed.engines.soft.preparation import simulation_of

    return simulation_of(config, positions, container, dt)


def prepare(config, shaken, dt: float, prepared_dir: Path | None = None, progress=None):
    """Place, settle, tap and settle again (:func:`vibrobed.engines.soft.preparation.prepare_bed`)."""
    from vibrobed.engines.soft.preparation import prepare_bed

    return prepare_bed(config, shaken, dt, prepared_dir, progress)


def budget_extras(config, seconds: float) -> dict:
    """The soft engine's budget has nothing beyond its steps."""
    return {}
