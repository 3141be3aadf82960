"""Run configuration: one frozen, validated record of everything that defines a run.

Units are the paper's: mm, cs (0.01 s), grain mass m0 = 1, so g = 1 mm/cs².
Dimensional fields also accept a string with units (``"1e-4 s"``, ``"10 m/s**2"``,
``"1.1 mm"``), converted once here, at the edge (with pint).

Every field has a default taken from the paper or from SPEC's choices; every field
is checked when a config is made, and a bad value raises :class:`ConfigError` with a
one-line message naming the field and its allowed range.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from vibrobed.contact.registry import LAW_NAMES
from vibrobed.container import max_grains_in_box

MAX_LAYERS = 10_000
MAX_GRAINS = 10_000_000  # 600 bytes of state per grain: 6 GB; about 0.14 s per step
MAX_WIDTH = 100_000.0  # [d0]; the neighbour cells and the flux field are as wide as the box
MAX_FLUX_CELLS = 100_000  # flux cells across the box (width / cell_size)
OPERATIONAL = ("checkpoint_every", "max_steps")  # settings that never change a run's result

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
# Rough wall time of one period of the event engine per grain (benchmarks/speed/bench_event.py speed and scale, with
# resting contacts): 5e-5 to 1.3e-4 s at t_c = 0.001 cs (N = 100 to 10⁴, α 2 to 6); below, it grows by ×1.6
# (N = 100) to ×18 (N = 10⁴) over two decades of t_c: estimated as 1e-4 s × sqrt(0.001 cs / t_c)
EVENT_SECONDS_PER_PERIOD_GRAIN = 1e-4
EVENT_REFERENCE_TC = 1e-3
# Settings added after vibrobed 0.2: left out of run and preparation keys while they
# hold their default, so every earlier run keeps its key (and its directory).
LATER_DEFAULTS = {
    "contact_law": "linear", "reference_velocity": 1.0, "friction_coefficient": None,
    "tangential_stiffness_ratio": 2.0 / 7.0, "rotation": False, "diameter_spread": 0.0,
    "engine": "soft", "event_samples_per_period": 2000, "event_cap_per_period": 10**8, "event_prepare_contact_time": 0.01,
    "event_core_slack": 1e-4, "event_resting": True, "wall_tangential_factor": None,
    "event_tc_time": None,
}
ENGINES = ("soft", "event")


def keyed(settings: dict[str, Any]) -> dict[str, Any]:
    """``settings`` without the later settings that hold their defaults (see LATER_DEFAULTS).

    ``event_resting`` is kept in an event run's key even at its default: event runs made before resting
    contacts existed ran the TC model alone, so they must not share a key with the runs made since."""
    event = settings.get("engine", "soft") == "event"
    return {k: v for k, v in settings.items()
            if not (k in LATER_DEFAULTS and v == LATER_DEFAULTS[k] and not (event and k == "event_resting"))}


class ConfigError(ValueError):
    """An invalid configuration value (message: one line, names the field)."""


def _f(default, doc, unit=None, lo=None, hi=None, lo_open=False, hi_open=False, choices=None):
    return field(
        default=default,
        metadata={"doc": doc, "unit": unit, "lo": lo, "hi": hi, "lo_open": lo_open, "hi_open": hi_open, "choices": choices},
    )


# pint unit names of each dimension, and the unit the engine works in
_UNITS = {"mm": "millimeter", "cs": "centisecond", "mm/cs": "millimeter / centisecond",
          "mm/cs^2": "millimeter / centisecond**2"}


@dataclass(frozen=True)
class RunConfig:
    """The configuration of one run (defaults: the paper's system at α = 2, t_c = 0.01 cs)."""

    # grains
    n_grains: int = _f(100, "number of grains N", lo=1, hi=MAX_GRAINS)
    diameter: float = _f(2.0, "grain diameter d0", "mm", lo=0.0, lo_open=True)
    # container
    width: float = _f(13.0, "box width L in units of d0", lo=1.0, hi=MAX_WIDTH)
    amplitude: float = _f(1.1, "vibration amplitude A0", "mm", lo=0.0, lo_open=True)
    alpha: float = _f(2.0, "dimensionless acceleration α = A0 ω²/g", lo=0.0, lo_open=True)
    gravity: float = _f(1.0, "gravitational acceleration g", "mm/cs^2", lo=0.0, lo_open=True)
    # contact law
    restitution: float = _f(0.9, "coefficient of restitution ε of a pair", lo=0.0, hi=1.0, lo_open=True, hi_open=True)
    contact_time: float = _f(0.01, "contact time t_c of a pair", "cs", lo=0.0, lo_open=True)
    tangential_ratio: float = _f(1.0, "D_t / D_n", lo=0.0)
    wall_factor: float = _f(20.0, "lateral-wall dissipation D̃/D", lo=0.0)
    wall_tangential_factor: float | None = _f(None, "lateral walls' tangential dashpot D̃_t/D_t (unset: wall_factor, "
                                                    "the paper's; 0: grains slide freely along the side walls)", lo=0.0)
    clip_normal: bool = _f(False, "clip attractive normal forces to zero")
    contact_law: str = _f("linear", "normal contact law (linear: the paper)", choices=LAW_NAMES)
    reference_velocity: float = _f(1.0, "impact speed at which a Hertz contact has (restitution, contact_time)", "mm/cs",
                                   lo=0.0, lo_open=True)
    friction_coefficient: float | None = _f(None, "Coulomb friction coefficient μ with a tangential spring "
                                                  "(unset: the paper's viscous tangential law)", lo=0.0)
    tangential_stiffness_ratio: float = _f(2.0 / 7.0, "tangential spring K_t / normal stiffness (Coulomb friction)",
                                           lo=0.0, lo_open=True)
    rotation: bool = _f(False, "grains rotate (moment of inertia m d²/8)")
    diameter_spread: float = _f(0.0, "polydispersity w: diameters uniform in d0 (1 ± w), masses ∝ d²", lo=0.0, hi=0.5,
                                hi_open=True)
    # protocol
    periods: int = _f(180, "measured periods", lo=1)
    transient: int = _f(20, "periods discarded before measuring", lo=0)
    settle_time: float = _f(500.0, "longest settling time before shaking", "cs", lo=0.0, lo_open=True)
    settle_tolerance: float = _f(1e-8, "rest: kinetic energy per grain below this × m0 g d0", lo=0.0, lo_open=True)
    compaction_taps: int = _f(20, "periods of tapping (at compaction_alpha) between two settlings, to densify the rest state", lo=0)
    compaction_alpha: float = _f(2.5, "dimensionless acceleration of the compaction taps", lo=0.0, lo_open=True)
    seed: int = _f(0, "random seed of the placement", lo=0)
    # engine
    engine: str = _f("soft", "engine: soft (time-stepped soft spheres, the paper) or event (hard disks, the t_c -> 0 limit, "
                             "TC model of duration contact_time)", choices=("soft", "event"))
    event_samples_per_period: int = _f(2000, "event engine: samples of the time averages per period (independent of t_c)",
                                       lo=1, hi=10**7)
    event_cap_per_period: int = _f(10**8, "event engine: stop with an error after this many events in one period "
                                          "(event storm, inelastic collapse)", lo=1, hi=10**15)
    event_prepare_contact_time: float = _f(0.01, "event engine: the bed is prepared by the soft engine at "
                                                 "max(contact_time, this)", "cs", lo=0.0, lo_open=True)
    event_resting: bool = _f(True, "event engine: resting contacts (a grain whose impact on the bottom or on a resting grain "
                                   "below it the TC model flags as an enduring contact, or whose rebound would return within "
                                   "t_c, rests there until the lift-off); false: the TC model alone")
    event_tc_time: float | None = _f(None, "event engine: the TC model's duration (unset: contact_time, the hard "
                                           "counterpart of the soft run at t_c)", "cs", lo=0.0)
    event_core_slack: float = _f(1e-4, "event engine: the hard disks' diameter is d0 (1 - this); a box L = 13 d0 holds a "
                                       "row of 13 disks of d0 only with zero slack (an infinitely fast Newton's cradle)",
                                 lo=0.0, hi=0.01)
    # numerics
    integrator: str = _f("gear5", "time integrator", choices=("gear5", "verlet"))
    dt_fraction: float = _f(50.0, "time step dt = t_c / dt_fraction (rounded so a period is whole steps)", lo=0.0, lo_open=True)
    skin: float = _f(0.1, "neighbour-list skin in units of d0", lo=0.0, lo_open=True)
    # observables
    cell_size: float = _f(1.0, "flux-field cell side in units of d0", lo=0.0, lo_open=True)
    flux_samples_per_period: int = _f(1, "J sampling: Δt = T / this (1 = stroboscopic at phase 0)", lo=1)
    flux_frame: str = _f("container", "frame of the flux cells", choices=("container", "lab"))
    series_per_period: int = _f(20, "time-series samples per period", lo=1)
    displacement_periods: int = _f(10, "periods of the displacement map (Fig. 2)", lo=1)
    trajectory_every: int = _f(0, "store a trajectory frame every this many series samples (0 = none)", lo=0)
    checkpoint_every: int = _f(0, "checkpoint every this many periods (0 = about once a minute of wall time)", lo=0)
    max_steps: int = _f(DEFAULT_MAX_STEPS, "refuse a run that needs more steps than this (preparation, upper bound, and shaking)",
                        lo=1, hi=MAX_STEPS_LIMIT)

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            object.__setattr__(self, f.name, _check(f, getattr(self, f.name)))
        if self.n_grains > MAX_LAYERS * max_grains_in_box(self.box_width, self.diameter):
            raise ConfigError(
                f"n_grains: {self.n_grains} grains do not fit in the box: at most {MAX_LAYERS} layers of "
                f"{max_grains_in_box(self.box_width, self.diameter)} (width {self.width} d0)"
            )
        if self.width / self.cell_size > MAX_FLUX_CELLS:
            raise ConfigError(
                f"cell_size: {self.cell_size:g} d0 cuts the box (width {self.width:g} d0) into {self.width / self.cell_size:.3g} "
                f"flux cells across; at most {MAX_FLUX_CELLS}"
            )
        if self.engine == "event":
            _check_event(self)
        _check_periods(self)
        b = _budget(self)
        if b["log_total"] > math.log(self.max_steps):
            raise ConfigError(
                f"max_steps: the run needs up to {_budget_parts(self, b)}, "
                f"about {_duration(b['log_seconds'])} (rough estimate at N = {self.n_grains}), more than "
                f"max_steps = {self.max_steps:.3g}; to allow it, raise max_steps (vibrobed run --max-steps, or max_steps in a "
                f"config file or a sweep's [base])"
            )
        _check_numbers(self)

    # -- derived ------------------------------------------------------------------
    @property
    def box_width(self) -> float:
        """L [mm]."""
        return self.width * self.diameter

    @property
    def omega(self) -> float:
        """Angular frequency ω = sqrt(α g / A0) [cs⁻¹]."""
        return math.sqrt(self.alpha * self.gravity / self.amplitude)

    @property
    def dt(self) -> float:
        """The nominal time step t_c / dt_fraction [cs] (shaking rounds it down to whole steps per period)."""
        return self.contact_time / self.dt_fraction

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), sort_keys=True)

    def key(self) -> str:
        """A short hash of the config (identifies a run directory).

        Settings that do not change the result (how often to checkpoint) are left out.
        """
        return settings_hash(keyed({k: v for k, v in self.to_dict().items() if k not in OPERATIONAL}))

    def replace(self, **changes) -> RunConfig:
        return from_mapping({**self.to_dict(), **changes})


FIELDS = {f.name: f for f in dataclasses.fields(RunConfig)}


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


def _logadd(a: float, b: float) -> float:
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
    log_settle = _logadd(_logadd(math.log(c.settle_time) - ld, -ld), 0.0)
    log_prep = log_settle
    if c.compaction_taps:
        log_prep = math.log(2.0) + log_settle
        log_taps = math.log(c.compaction_taps) + _log_period(c.amplitude, c.compaction_alpha, c.gravity) - ld
        log_prep = _logadd(log_prep, _logadd(log_taps, 0.0))  # compact(): round(taps T / dt) steps
    spp = _steps_per_period_or_none(c) if c.engine == "soft" else steps_per_period(c)
    # rounded up to a multiple of the samplings: exactly as the run does, or (out of the float range) a bound
    log_spp = math.log(spp) if spp is not None else _logadd(log_per, math.log(_sampling(c)))
    log_shake = math.log(c.transient + c.periods) + log_spp
    log_total = _logadd(log_prep, log_shake)
    rate = SECONDS_PER_STEP + SECONDS_PER_GRAIN_STEP * c.n_grains
    if c.engine == "event":  # the shaking costs events, not steps: estimate it at EVENT_SECONDS_PER_PERIOD_GRAIN
        per_period = EVENT_SECONDS_PER_PERIOD_GRAIN * c.n_grains * max(1.0, EVENT_REFERENCE_TC / c.contact_time) ** 0.5
        secs = _logadd(log_prep + math.log(rate), math.log(c.transient + c.periods) + math.log(per_period))
        return {"log_per_period": math.log(spp), "log_prep": log_prep, "log_spp": math.log(spp), "log_shake": log_shake,
                "log_total": log_total, "log_seconds": secs}
    return {"log_per_period": log_per, "log_prep": log_prep, "log_spp": log_spp, "log_shake": log_shake,
            "log_total": log_total, "log_seconds": log_total + math.log(rate)}


def _budget_parts(c, b) -> str:
    return (f"{_count(b['log_total'])} steps of dt = t_c/dt_fraction = {_count(_log_dt(c))} cs (preparation at most "
            f"{_count(b['log_prep'])}, shaking {_count(b['log_shake'])} = {_count(b['log_shake'] - b['log_spp'])} "
            f"periods of {_count(b['log_spp'])} steps)")


def _check_event(c) -> None:
    """The event engine runs the paper's model only: equal disks, linear law, viscous tangential dashpot."""
    bad = [(name, v) for name, v, ok in (
        ("contact_law", c.contact_law, c.contact_law == "linear"),
        ("friction_coefficient", c.friction_coefficient, c.friction_coefficient is None),
        ("rotation", c.rotation, not c.rotation),
        ("diameter_spread", c.diameter_spread, c.diameter_spread == 0.0),
        ("clip_normal", c.clip_normal, not c.clip_normal),
    ) if not ok]
    if bad:
        name, v = bad[0]
        raise ConfigError(f"{name}: the event engine supports the paper's model only (linear law, viscous tangential "
                          f"dashpot, equal disks, no rotation, unclipped), got {name} = {v!r}")


def prepare_contact_time(c) -> float:
    """The contact time at which the bed of ``c`` is prepared (the soft engine's t_c; the event engine's is
    max(t_c, event_prepare_contact_time): the rest state of hard disks is the t_c -> 0 limit, and preparing it
    at the paper's smallest t_c would cost 1/t_c)."""
    return c.contact_time if c.engine == "soft" else max(c.contact_time, c.event_prepare_contact_time)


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
    from vibrobed.contact.params import ContactParameters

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
    engine's shaking, see EVENT_SECONDS_PER_PERIOD_GRAIN: not a bound, up to 2.4× over it at N = 10⁴, t_c = 1e-5):
    total × (1.0 µs + 0.0135 µs × N), fitted to the Gear-5 benchmark on this
    project's machine (README "Performance"); another machine may be several times
    faster or slower. Every config that validates has a finite budget of at most
    ``max_steps`` steps.

    The event engine (``engine = "event"``) prepares its bed with the soft engine at
    :func:`prepare_contact_time`; its shaking costs events, not steps: its steps are where the
    protocol looks (steps_per_period of them, independent of t_c), ``max_events`` is the
    storm cap over the whole shaking ((transient + periods) × event_cap_per_period) and
    ``seconds`` adds the shaking at about EVENT_SECONDS_PER_PERIOD_GRAIN × N × max(1, 0.001 cs / t_c)^½ per period.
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
    if config.engine == "event":
        out["seconds"] = _value(b["log_seconds"])
        out["max_events"] = (config.transient + config.periods) * config.event_cap_per_period
    return out


def budget_text(config: RunConfig) -> str:
    """The step budget in one line: steps, parts and the estimated wall time."""
    b = _budget(config)
    return (f"the run needs up to {_budget_parts(config, b)}, about "
            f"{_duration(b['log_seconds'])} of wall time (rough estimate at N = {config.n_grains})")


def steps_per_period(config: RunConfig) -> int:
    """Steps in one period: ceil(T / (t_c/dt_fraction)), rounded up to a multiple of the samplings.

    The event engine's steps are only where the protocol looks (series and flux samples), so it has the smallest
    multiple of the samplings that is at least MIN_STEPS_PER_PERIOD, independent of t_c."""
    m = _sampling(config)
    if config.engine == "event":
        return m * math.ceil(MIN_STEPS_PER_PERIOD / m)
    period = 2.0 * math.pi / config.omega
    base = math.ceil(period / (config.contact_time / config.dt_fraction) - 1e-9)
    return m * math.ceil(base / m)


def _steps_per_period_or_none(c) -> int | None:
    """steps_per_period, or None where its arithmetic would leave the float range."""
    omega = math.sqrt(c.alpha * c.gravity / c.amplitude)
    dt = c.contact_time / c.dt_fraction
    if not (0.0 < omega < math.inf and 0.0 < dt < math.inf and 1.0 <= 2.0 * math.pi / omega / dt < 1e300):
        return None
    return steps_per_period(c)


def settings_hash(settings: dict[str, Any]) -> str:
    """A short, stable hash of a mapping of settings (keys sorted)."""
    return hashlib.sha256(json.dumps(settings, sort_keys=True).encode()).hexdigest()[:16]


def _range_text(m) -> str:
    if m["choices"]:
        return "one of " + ", ".join(m["choices"])
    lo, hi = m["lo"], m["hi"]
    parts = []
    if lo is not None:
        parts.append(("> " if m["lo_open"] else ">= ") + f"{lo:g}")
    if hi is not None:
        parts.append(("< " if m["hi_open"] else "<= ") + f"{hi:g}")
    return " and ".join(parts) if parts else "any finite value"


def _convert_units(name: str, value: str, unit: str) -> float:

    ureg = _registry()
    try:
        q = ureg.Quantity(value)
        return float(q.to(_UNITS[unit]).magnitude)
    except Exception as exc:  # pint raises many types; all mean the same to the user
        raise ConfigError(f"{name}: cannot read {value!r} as a quantity in {unit} ({type(exc).__name__})") from None


_REG = None


def _registry():
    global _REG
    if _REG is None:
        import pint

        _REG = pint.UnitRegistry()
    return _REG


def _check(f: dataclasses.Field, value: Any) -> Any:
    m = f.metadata
    name = f.name
    if f.type == "float | None" and value is None:
        return None
    kind = f.type if isinstance(f.type, type) else {"int": int, "float": float, "bool": bool, "str": str,
                                                     "float | None": float}[f.type]
    if kind is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{name}: expected true or false, got {value!r}")
        return value
    if kind is str:
        if not isinstance(value, str) or value not in m["choices"]:
            raise ConfigError(f"{name}: expected {_range_text(m)}, got {value!r}")
        return value
    if isinstance(value, str) and m["unit"] is not None:
        value = _convert_units(name, value, m["unit"])
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ConfigError(f"{name}: expected a number ({_range_text(m)}), got {value!r}")
    if kind is int:
        if isinstance(value, float):
            if not (math.isfinite(value) and value == int(value)):
                raise ConfigError(f"{name}: expected an integer ({_range_text(m)}), got {value!r}")
            value = int(value)
    else:
        value = float(value)
        if not math.isfinite(value):
            raise ConfigError(f"{name}: must be finite ({_range_text(m)}), got {value!r}")
    lo, hi = m["lo"], m["hi"]
    if (lo is not None and (value <= lo if m["lo_open"] else value < lo)) or (
        hi is not None and (value >= hi if m["hi_open"] else value > hi)
    ):
        unit = f" {m['unit']}" if m["unit"] else ""
        raise ConfigError(f"{name}: must be {_range_text(m)}{unit}, got {value!r}")
    return value


def check_settings(**values) -> dict[str, Any]:
    """Check (and convert units of) single settings, without building a whole config."""
    return {name: _check(FIELDS[name], v) for name, v in values.items()}


def from_mapping(data: dict[str, Any]) -> RunConfig:
    """Build a config from a flat mapping; unknown keys are an error."""
    if not isinstance(data, dict):
        raise ConfigError(f"config: expected a table of settings, got {type(data).__name__}")
    unknown = sorted(set(data) - set(FIELDS))
    if unknown:
        raise ConfigError(f"{unknown[0]}: unknown setting (known: {', '.join(FIELDS)})")
    return RunConfig(**data)


def load_toml(path: str | Path) -> dict[str, Any]:
    """Read a TOML config file into a flat mapping (not yet validated)."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ConfigError(f"config: file not found: {p}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"config: cannot read {p}: {exc}") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"config: {p} is not valid TOML: {exc}".replace("\n", " ")) from None
    return data


def read_toml(path: str | Path, **overrides) -> RunConfig:
    """Config from a TOML file; keyword arguments override the file."""
    return from_mapping({**load_toml(path), **overrides})


def default_toml() -> str:
    """The full default config as commented TOML (``vibrobed config --write``)."""
    import tomli_w

    lines = ["# vibrobed run configuration (units: mm, cs = 0.01 s, m0 = 1; g = 1 mm/cs^2).",
             "# Dimensional values may also be strings with units, e.g. contact_time = \"1e-4 s\".", ""]
    for name, f in FIELDS.items():
        m = f.metadata
        unit = f" [{m['unit']}]" if m["unit"] else ""
        lines.append(f"# {m['doc']}{unit}; {_range_text(m)}")
        if f.default is None:
            lines.append(f"# {name} = 0.5   (unset by default)")
            continue
        lines.append(tomli_w.dumps({name: f.default}).strip())
    return "\n".join(lines) + "\n"


def to_toml(config: RunConfig) -> str:
    """The config as TOML (stored beside every result; ``--config`` reads it back)."""
    import tomli_w

    return tomli_w.dumps({k: v for k, v in config.to_dict().items() if v is not None})  # TOML has no null: unset is absent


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
    rate = tangential_rate(config)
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
    if config.dt_fraction < 20:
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
    return out
