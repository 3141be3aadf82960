"""The event engine as vibrobed knows it (:class:`vibrobed.engines.base.EngineKind`).

Hard disks advanced collision by collision, with the rules the paper's linear contact
gives as t_c → 0, the TC model and resting contacts (docs/event-engine.md). Its settings
are the config's ``event_*`` fields (in a TOML file also as an ``[event]`` table). Its bed is
the soft engine's settled bed at :func:`prepare_contact_time`, made hard (overlaps pushed
apart, a small gap opened under every grain). Nothing at this module's top level imports
compiled code.
"""

from __future__ import annotations

import math
from pathlib import Path

NAME = "event"
DESCRIPTION = "hard disks, event-driven (the t_c -> 0 limit, TC model of duration contact_time)"
SETTINGS = ("event_samples_per_period", "event_cap_per_period", "event_prepare_contact_time", "event_preparation",
            "event_resting", "event_tc_time", "event_core_slack")
# event runs made before resting contacts existed ran the TC model alone: their keys must differ from the runs since
ALWAYS_KEYED = ("event_resting",)
TIME_STEPPED = False  # collisions are events; only its soft preparation steps, at its own contact time

# Rough wall time of one period per grain (benchmarks/speed/bench_event.py speed and scale, with resting contacts):
# 5e-5 to 1.3e-4 s at t_c = 0.001 cs (N = 100 to 10⁴, α 2 to 6); below, it grows by ×1.6 (N = 100) to ×18
# (N = 10⁴) over two decades of t_c: estimated as 1e-4 s × sqrt(0.001 cs / t_c)
SECONDS_PER_PERIOD_GRAIN = 1e-4
REFERENCE_TC = 1e-3
# The hard preparation costs about as much as this many periods of shaking (0.47 s at N = 100, 7.1 s at N = 1000:
# benchmarks/results/event_engine/hard_preparation*.txt)
HARD_PREPARATION_PERIODS = 70


def check(config) -> str | None:
    """The event engine runs the linear law's limit for equal, unclipped disks: the paper's viscous tangential
    dashpot, or rough disks (Coulomb μ at the pairs and walls, β0 from the tangential spring, rotation or not)."""
    bad = [(name, v) for name, v, ok in (
        ("contact_law", config.contact_law, config.contact_law == "linear"),
        ("diameter_spread", config.diameter_spread, config.diameter_spread == 0.0),
        ("clip_normal", config.clip_normal, not config.clip_normal),
    ) if not ok]
    if not bad:
        from vibrobed.engines.soft.kind import preparation_refusal

        return preparation_refusal(config, prepare_contact_time(config))
    name, v = bad[0]
    return (f"{name}: the event engine supports the linear law for equal, unclipped disks only (with the paper's "
            f"viscous or Coulomb friction), got {name} = {v!r}")


def rough_rules(config):
    """The :class:`~vibrobed.engines.event.simulation.RoughRules` of ``config``, or None where no partner has a
    Coulomb μ (the paper's viscous rules everywhere). The walls' μ follow the pairs when unset, and inf is the
    paper's viscous wall, as in the soft engine (:class:`~vibrobed.contact.model.ContactModel`)."""
    from vibrobed.engines.common import contact_model, contact_parameters
    from vibrobed.engines.event.simulation import RoughRules, sticking_restitutions

    m = contact_model(config)
    pair = m.friction if m.coulomb else None
    side = m.side_coulomb[1] if m.side_coulomb[0] else None
    bottom = m.bottom_coulomb[1] if m.bottom_coulomb[0] else None
    if pair is None and side is None and bottom is None:
        return None
    b_pair, b_bottom, b_side = sticking_restitutions(contact_parameters(config), config.tangential_stiffness_ratio)
    return RoughRules(pair, bottom, side, b_pair, b_bottom, b_side, bool(config.rotation))


def warnings(config) -> list[str]:
    """The event engine has no step to warn about (its soft preparation runs at its own contact time); with
    Coulomb friction between grains its resting rule holds grains that friction cannot (docs/event-engine.md,
    "Resting grains with friction")."""
    if config.event_resting and config.friction_coefficient is not None:
        return [f"event_resting with friction_coefficient = {config.friction_coefficient:g}: the resting rule holds "
                f"resting grains fixed whatever friction could hold (a quarter to three quarters of them where "
                f"mu = 0.5 cannot, docs/event-engine.md); --no-resting (event_resting = false) runs the TC model alone, "
                 f"--engine moreau holds them by friction (contact dynamics)"]
    return []


def likely_cause(config, error) -> str | None:
    """An event engine's error names its cause itself (event storm, overlap, root finding)."""
    return None


def prepare_contact_time(config) -> float:
    """max(t_c, event_prepare_contact_time) [cs]: the rest state of hard disks is the t_c → 0 limit of the
    soft one, and preparing it at the paper's smallest t_c would cost 1/t_c."""
    return max(config.contact_time, config.event_prepare_contact_time)


def steps_per_period(config, sampling: int) -> int:
    """The steps are only where the protocol looks (series and flux samples): the smallest multiple of
    ``sampling`` that is at least MIN_STEPS_PER_PERIOD, independent of t_c."""
    from vibrobed.config.budget import MIN_STEPS_PER_PERIOD

    return sampling * math.ceil(MIN_STEPS_PER_PERIOD / sampling)


def log_preparation_steps(config, log_soft_steps: float, log_steps_per_period: float) -> float:
    """The soft preparation's steps, or with ``event_preparation = "hard"`` HARD_PREPARATION_PERIODS periods of this
    engine's steps (where its protocol looks)."""
    if config.event_preparation == "hard":
        return math.log(HARD_PREPARATION_PERIODS) + log_steps_per_period
    return log_soft_steps


def log_seconds(config, log_prep_steps: float, log_shake_steps: float, log_step_seconds: float) -> float:
    """The preparation (the soft one's steps, or HARD_PREPARATION_PERIODS of events), plus the shaking at
    SECONDS_PER_PERIOD_GRAIN × N × max(1, 0.001 cs/t_c)^½ a period (it costs events, not steps)."""
    per_period = SECONDS_PER_PERIOD_GRAIN * config.n_grains * max(1.0, REFERENCE_TC / config.contact_time) ** 0.5
    from vibrobed.config.budget import logadd

    prep = (math.log(HARD_PREPARATION_PERIODS * SECONDS_PER_PERIOD_GRAIN * config.n_grains)
            if config.event_preparation == "hard" else log_prep_steps + log_step_seconds)
    return logadd(prep, math.log(config.transient + config.periods) + math.log(per_period))


def budget_extras(config, seconds: float) -> dict:
    """The estimate of the shaking's cost in events, and ``max_events``: the storm cap over the whole shaking."""
    return {"seconds": seconds, "max_events": (config.transient + config.periods) * config.event_cap_per_period}


def create(config, positions, container, dt: float):
    """An :class:`~vibrobed.engines.event.simulation.EventSimulation` of ``config`` at ``positions``."""
    from vibrobed.engines.common import contact_parameters
    from vibrobed.engines.event.simulation import EventSimulation

    return EventSimulation(
        positions, rules=contact_parameters(config), container=container, dt=dt,
        diameter=config.diameter * (1.0 - config.event_core_slack), gravity=config.gravity,
        tc_time=config.contact_time if config.event_tc_time is None else config.event_tc_time,
        samples_per_period=config.event_samples_per_period, max_events_per_period=config.event_cap_per_period,
        resting=config.event_resting, rough=rough_rules(config),
    )


def prepare(config, shaken, dt: float, prepared_dir: Path | None = None, progress=None):
    """The settled bed at :func:`prepare_contact_time`, made hard: its overlaps (≈ weight/K) are pushed apart and a
    gap of g t_c²/2 is opened under every grain (:func:`~vibrobed.engines.event.preparation.hard_rest_state`); the
    grains start at rest. ``event_preparation`` soft: the soft engine's bed (shared with the soft runs at that t_c);
    hard: the event engine's own (:func:`hard_preparation`)."""
    import numpy as np

    from vibrobed.engines.base import Prepared
    from vibrobed.engines.event.preparation import hard_rest_state
    from vibrobed.engines.soft import kind as soft

    if config.event_preparation == "hard":
        bed = hard_preparation(config, progress)
    else:
        bed = soft.soft_bed(config, prepare_contact_time(config), shaken, prepared_dir, progress)
    core = config.diameter * (1.0 - config.event_core_slack)
    pos = hard_rest_state(bed.rest_positions, core, config.box_width, 0.5 * config.gravity * config.contact_time**2)
    engine = create(config, pos, shaken, dt)
    engine.reset_averages()
    return Prepared(engine, float(np.mean(pos[:, 1])), pos, bed.settled, bed.settle_time, bed.settle_seconds)


def hard_preparation(config, progress=None, tc_alone: bool = True):
    """The bed of ``config`` prepared by the event engine itself, as the soft engine prepares it (docs/model.md,
    "The protocol of a run"): the same seeded placement falls in the still box, is tapped ``compaction_taps``
    periods at ``compaction_alpha`` and falls still again, all with the TC model alone at the preparation's
    contact time (:func:`prepare_contact_time`), so that grains slide and roll into
    place as soft ones do; then the resting rule brings the calm bed to rest (a kinetic energy below
    ``settle_tolerance`` · m0 g d0 N twice, 1 cs apart). The resting rule alone from the pour freezes grains where
    they land: a bed 0.7 mm higher and less ordered than the soft one (docs/event-engine.md, "Preparation").
    ``tc_alone`` False keeps the resting rule on from the pour (for that comparison). Returns a
    :class:`~vibrobed.engines.base.Prepared` whose engine is the resting bed in the still box."""
    import time

    from vibrobed.container import Container
    from vibrobed.engines.base import Prepared
    from vibrobed.engines.event.preparation import calm_down
    from vibrobed.engines.soft.preparation import come_to_rest, compact, place_grains

    c = config
    t0 = time.perf_counter()
    width = c.box_width
    tc = prepare_contact_time(c)
    still = Container(width)
    pos = place_grains(c.n_grains, width, c.diameter * (1.0 + c.diameter_spread), c.seed)
    sim = create(c.replace(contact_time=tc, event_tc_time=None, event_resting=not tc_alone), pos, still, 1.0)
    t_sim = calm_down(sim, c.settle_time, progress)
    if c.compaction_taps:
        tap = Container.from_alpha(width, c.amplitude, c.compaction_alpha, c.gravity)
        sim.set_dt(tap.period / 50.0)
        t_sim += compact(sim, tap, c.compaction_taps)
        sim.set_container(still, step=0)
        sim.set_dt(1.0)
        t_sim += calm_down(sim, c.settle_time, progress)
    rest = create(c.replace(contact_time=tc, event_tc_time=None, event_resting=True), sim.positions, still, 1.0)
    cb = None if progress is None else (lambda t, tmax: progress("settle", t, tmax))
    settled, t_rest = come_to_rest(rest, max_time=c.settle_time, tolerance=c.settle_tolerance, progress=cb)
    return Prepared(rest, rest.mean_height(), rest.positions, settled, t_sim + t_rest, time.perf_counter() - t0)
