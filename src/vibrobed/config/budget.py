"""The step budget of a run: how many steps it needs, a rough wall time, and the refusals.

Computed with logarithms, so that no combination of finite inputs overflows, underflows
or divides by zero before it is refused. What an engine's shaking costs, how many steps
its period has and at which contact time its bed is prepared come from its kind
(:mod:`vibrobed.engines.registry`).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

from vibrobed.config.errors import ConfigError
from vibrobed.contact.params import ContactParameters
from vibrobed.engines.registry import engine_kind

if TYPE_CHECKING:  # for the annotations only
    from vibrobed.config.schema import RunConfig

# The step budget (see step_budget)
MIN_STEPS_PER_PERIOD = 20  # a vibration period spans at least this many steps of t_c/dt_fraction
DEFAULT_MAX_STEPS = 10**10  # a run of more steps is refused (max_steps, --max-steps)
MAX_STEPS_LIMIT = 10**18  # the engine counts steps in 64-bit integers
WARN_STEPS = 10**9  # a run of more steps warns ...
WARN_SECONDS = 86_400.0  # ... and so does one estimated to take more than a day
# Rough wall time of one step: SECONDS_PER_STEP + SECONDS_PER_GRAIN_STEP × N, fitted to the
# Gear-5 benchmark of README "Performance" on this project's machine (2.2 µs at N = 100,
# 13.5 µs at N = 10³, 135 µs at N = 10⁴); Verlet is about 30 % faster.
SECONDS_PER_STEP = 1.0e-6
SECONDS_PER_GRAIN_STEP = 1.35e-8
# -- periods and the step budget -------------------------------------------------------
# Computed with logarithms, so that no combination of finite inputs overflows, underflows
# or divides by zero before it is refused.
_LN10 = math.log(10.0)


def _log_period(amplitude: float, alpha: float, gravity: float) -> float:
    """ln of the vibration period 2π sqrt(A0 / (α g)) [cs]."""
    return math.log(2.0 * math.pi) + 0.5 * (math.log(amplitude) - math.log(alpha) - math.log(gravity))


def _log_dt(c) -> float:
    """ln of the nominal step t_c / dt_fraction [cs] (of the preparation, for the event engine)."""
    return math.log(prepare_contact_time(c)) - math.log(c.dt_fraction)


def logadd(a: float, b: float) -> float:
    """ln(e^a + e^b)."""
    hi, lo = max(a, b), min(a, b)
    return hi if lo == -math.inf else hi + math.log1p(math.exp(lo - hi))


def _value(log_x: float) -> float:
    return math.exp(log_x) if log_x < 709.0 else math.inf


def _count(log_x: float) -> str:
    """A positive number given by its logarithm, as text (also beyond the float range)."""
    if -700.0 < log_x < 709.0:
        return f"{math.exp(log_x):.3g}"
    e = math.floor(log_x / _LN10)
    m = float(f"{10 ** (log_x / _LN10 - e):.3g}")
    if m >= 10.0:
        m, e = m / 10.0, e + 1
    return f"{m:.3g}e{e:+d}"


def _duration(log_seconds: float) -> str:
    """A wall time given by the logarithm of its seconds, as text."""
    s = _value(log_seconds)
    for unit, size in (("years", 3.156e7), ("days", 86_400.0), ("h", 3600.0), ("min", 60.0)):
        if s >= 2 * size * (1 - 1e-9):
            return f"{_count(log_seconds - math.log(size))} {unit}"
    return f"{s:.3g} s"


def duration_text(seconds: float) -> str:
    """A wall time [s] as text in s, min, h, days or years."""
    return _duration(math.log(seconds)) if seconds > 0 else "0 s"


def _sampling(c) -> int:
    return math.lcm(c.series_per_period, c.flux_samples_per_period)


def _budget(c) -> dict[str, float]:
    """The step budget of a config whose fields are in range, as logarithms (never raises)."""
    ld = _log_dt(c)
    log_per = _log_period(c.amplitude, c.alpha, c.gravity) - ld  # nominal steps per period
    # settle(): chunks of round(1 cs / dt) (at least 1) steps until settle_time has passed
    log_settle = logadd(logadd(math.log(c.settle_time) - ld, -ld), 0.0)
    log_prep = log_settle
    if c.compaction_taps:
        log_prep = math.log(2.0) + log_settle
        log_taps = math.log(c.compaction_taps) + _log_period(c.amplitude, c.compaction_alpha, c.gravity) - ld
        log_prep = logadd(log_prep, logadd(log_taps, 0.0))  # compact(): round(taps T / dt) steps
    spp = engine_kind(c.engine).steps_per_period(c, _sampling(c))
    # rounded up to a multiple of the samplings: exactly as the run does, or (out of the float range) a bound
    log_spp = math.log(spp) if spp is not None else logadd(log_per, math.log(_sampling(c)))
    log_prep = engine_kind(c.engine).log_preparation_steps(c, log_prep, log_spp)
    log_shake = math.log(c.transient + c.periods) + log_spp
    log_total = logadd(log_prep, log_shake)
    rate = SECONDS_PER_STEP + SECONDS_PER_GRAIN_STEP * c.n_grains
    secs = engine_kind(c.engine).log_seconds(c, log_prep, log_shake, math.log(rate))
    return {"log_prep": log_prep, "log_spp": log_spp, "log_shake": log_shake, "log_total": log_total, "log_seconds": secs}


def _budget_parts(c, b) -> str:
    shaking = (f"shaking {_count(b['log_shake'])} = {_count(b['log_shake'] - b['log_spp'])} periods of "
               f"{_count(b['log_spp'])} steps")
    if engine_kind(c.engine).TIME_STEPPED:
        return (f"{_count(b['log_total'])} steps of dt = t_c/dt_fraction = {_count(_log_dt(c))} cs (preparation at most "
                f"{_count(b['log_prep'])}, {shaking})")
    # an engine with its own steps: only a soft preparation steps by t_c/dt_fraction, at its own contact time
    return (f"{_count(b['log_total'])} steps (preparation at most {_count(b['log_prep'])}, of the soft step "
            f"t_c/dt_fraction = {_count(_log_dt(c))} cs at t_c = {prepare_contact_time(c):g} cs; {shaking} of the "
            f"{c.engine} engine)")


def prepare_contact_time(c) -> float:
    """The contact time [cs] at which the bed of ``c`` is prepared by the soft engine: the run's own t_c, or
    what its engine's kind says (the event engine: max(t_c, event_prepare_contact_time): the rest state of
    hard disks is the t_c -> 0 limit, and preparing it at the paper's smallest t_c would cost 1/t_c)."""
    return engine_kind(c.engine).prepare_contact_time(c)


def _check_periods(c) -> None:
    """Refuse a vibration (or tapping) period shorter than MIN_STEPS_PER_PERIOD nominal steps."""
    ld = _log_dt(c)
    step = (f"t_c/dt_fraction = {c.contact_time:g} cs / {c.dt_fraction:g} = {_count(ld)} cs; "
            f"it must span at least {MIN_STEPS_PER_PERIOD}")
    log_t = _log_period(c.amplitude, c.alpha, c.gravity)
    if log_t - ld < math.log(MIN_STEPS_PER_PERIOD):
        raise ConfigError(
            f"alpha, amplitude, gravity, contact_time, dt_fraction: the vibration period 2π sqrt(A0/(α g)) = "
            f"{_count(log_t)} cs (alpha = {c.alpha:g}, amplitude = {c.amplitude:g} mm, gravity = {c.gravity:g} mm/cs^2) "
            f"spans {_count(log_t - ld)} time steps of {step} (lower alpha or contact_time, or raise amplitude or dt_fraction)"
        )
    if c.compaction_taps:
        log_t = _log_period(c.amplitude, c.compaction_alpha, c.gravity)
        if log_t - ld < math.log(MIN_STEPS_PER_PERIOD):
            raise ConfigError(
                f"compaction_alpha, amplitude, gravity, contact_time, dt_fraction: the period of the compaction taps "
                f"2π sqrt(A0/(α g)) = {_count(log_t)} cs (compaction_alpha = {c.compaction_alpha:g}, amplitude = "
                f"{c.amplitude:g} mm, gravity = {c.gravity:g} mm/cs^2) spans {_count(log_t - ld)} time steps of {step} "
                f"(lower compaction_alpha or contact_time, raise dt_fraction, or set compaction_taps = 0)"
            )


def _check_numbers(c) -> None:
    """The engine's own arithmetic (ω, the spring constant) must stay in the float range.

    Reached only by extreme combinations that pass the period check and the step
    budget, such as t_c = 1e-160 cs with dt_fraction = 1e-160 (a step of 10¹⁶⁰ contacts).
    """
    for name, alpha in (("alpha", c.alpha), ("compaction_alpha", c.compaction_alpha)):
        omega = math.sqrt(alpha * c.gravity / c.amplitude)
        if not 0.0 < omega < math.inf:
            raise ConfigError(f"{name}, amplitude, gravity: ω = sqrt(α g / A0) = {omega:g} cs^-1 is out of the float range "
                              f"({name} = {alpha:g}, amplitude = {c.amplitude:g} mm, gravity = {c.gravity:g} mm/cs^2)")
    contact_parameters_or_error(c.restitution, c.contact_time, c.wall_factor, c.tangential_ratio)


def contact_parameters_or_error(restitution: float, contact_time: float, wall_factor: float = 20.0,
                                tangential_ratio: float = 1.0):
    """The contact parameters of (ε, t_c), or a ConfigError when the spring constant leaves the float range."""
    try:
        p = ContactParameters.from_restitution(restitution, contact_time, wall_factor, tangential_ratio)
    except OverflowError:
        p = None
    if p is None or not 0.0 < p.spring_per_mass < math.inf or not math.isfinite(p.normal_dissipation):
        raise ConfigError(f"contact_time: t_c = {contact_time:g} cs puts the spring constant K/m0 = ((π/t_c)² + μ²)/2 "
                          f"out of the float range")
    return p


def step_budget(config: RunConfig) -> dict[str, Any]:
    """How many steps a run of ``config`` needs, and a rough estimate of its wall time.

    Keys: ``dt`` (the nominal step t_c/dt_fraction [cs]), ``steps_per_period``,
    ``preparation`` (settling up to ``settle_time`` at dt, twice when
    ``compaction_taps`` > 0, plus the taps: an *upper bound*, settling stops once the
    bed is at rest), ``transient`` and ``measurement`` (periods × steps_per_period,
    exact), ``shaking`` (their sum), ``total`` and ``seconds``.

    ``seconds`` is a rough estimate, an upper bound like ``preparation`` for the soft engine (for the event
    engine's shaking, see vibrobed.engines.event.kind.SECONDS_PER_PERIOD_GRAIN: not a bound, up to 2.4× over it at N = 10⁴, t_c = 1e-5):
    total × (1.0 µs + 0.0135 µs × N), fitted to the Gear-5 benchmark on this
    project's machine (README "Performance"); another machine may be several times
    faster or slower. Every config that validates has a finite budget of at most
    ``max_steps`` steps.

    The event engine (``engine = "event"``) prepares its bed with the soft engine at
    :func:`prepare_contact_time`, or (``event_preparation = "hard"``) itself, counted as
    HARD_PREPARATION_PERIODS periods of its steps; its shaking costs events, not steps: its steps are where the
    protocol looks (steps_per_period of them, independent of t_c), ``max_events`` is the
    storm cap over the whole shaking ((transient + periods) × event_cap_per_period) and
    ``seconds`` adds the shaking at about SECONDS_PER_PERIOD_GRAIN × N × max(1, 0.001 cs / t_c)^½ per period.
    """
    b = _budget(config)
    spp = steps_per_period(config)
    prep = math.ceil(_value(b["log_prep"]))
    shaking = (config.transient + config.periods) * spp
    total = prep + shaking
    out = {
        "dt": config.dt, "steps_per_period": spp, "preparation": prep, "transient": config.transient * spp,
        "measurement": config.periods * spp, "shaking": shaking, "total": total,
        "seconds": total * (SECONDS_PER_STEP + SECONDS_PER_GRAIN_STEP * config.n_grains),
    }
    out.update(engine_kind(config.engine).budget_extras(config, _value(b["log_seconds"])))
    return out


def budget_text(config: RunConfig) -> str:
    """The step budget in one line: steps, parts and the estimated wall time."""
    b = _budget(config)
    return (f"the run needs up to {_budget_parts(config, b)}, about "
            f"{_duration(b['log_seconds'])} of wall time (rough estimate at N = {config.n_grains})")


def steps_per_period(config) -> int:
    """Steps in one period, a multiple of the samplings (series and flux), as the engine of ``config`` counts them.

    The soft engine: ceil(T / (t_c/dt_fraction)), rounded up to a multiple of the samplings. The event engine's
    steps are only where the protocol looks, so it has the smallest multiple of the samplings that is at least
    MIN_STEPS_PER_PERIOD, independent of t_c."""
    return engine_kind(config.engine).steps_per_period(config, _sampling(config))
