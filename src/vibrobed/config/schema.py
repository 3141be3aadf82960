"""Run configuration: one frozen, validated record of everything that defines a run.

Units are the paper's: mm, cs (0.01 s), grain mass m0 = 1, so g = 1 mm/cs².
Dimensional fields also accept a string with units (``"1e-4 s"``, ``"10 m/s**2"``,
``"1.1 mm"``), converted once here, at the edge (with pint).

Every field has a default taken from the paper or from the choices of docs/model.md, "How we read the paper"; every field
is checked when a config is made, and a bad value raises :class:`ConfigError` with a
one-line message naming the field and its allowed range.
"""

from __future__ import annotations

import dataclasses
import json
import math
import re
from dataclasses import dataclass, field
from typing import Any

from vibrobed.config.budget import DEFAULT_MAX_STEPS, MAX_STEPS_LIMIT, _budget, _budget_parts, _check_numbers, _check_periods, _duration
from vibrobed.config.errors import ConfigError
from vibrobed.config.keys import OPERATIONAL, keyed, settings_hash
from vibrobed.contact.registry import LAW_NAMES
from vibrobed.container import max_grains_in_box
from vibrobed.engines.registry import ENGINE_NAMES, engine_kind

MAX_LAYERS = 10_000
MAX_GRAINS = 10_000_000  # 600 bytes of state per grain: 6 GB; about 0.14 s per step
MAX_WIDTH = 100_000.0  # [d0]; the neighbour cells and the flux field are as wide as the box
MAX_FLUX_CELLS = 100_000  # flux cells across the box (width / cell_size)


def _f(default, doc, unit=None, lo=None, hi=None, lo_open=False, hi_open=False, choices=None, inf_ok=False):
    return field(
        default=default,
        metadata={"doc": doc, "unit": unit, "lo": lo, "hi": hi, "lo_open": lo_open, "hi_open": hi_open, "choices": choices,
                  "inf_ok": inf_ok},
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
    clip_normal: bool = _f(False, "clip attractive normal forces to zero (limit_damping, as LAMMPS names it; "
                                  "off in the paper's model)")
    contact_law: str = _f("linear", "normal contact law (linear: the paper)", choices=LAW_NAMES)
    reference_velocity: float = _f(1.0, "impact speed at which a Hertz contact has (restitution, contact_time)", "mm/cs",
                                   lo=0.0, lo_open=True)
    friction_coefficient: float | None = _f(None, "Coulomb friction coefficient μ with a tangential spring "
                                                  "(unset: the paper's viscous tangential law)", lo=0.0)
    wall_friction: float | None = _f(None, "side walls' Coulomb coefficient μ_w, with a tangential spring (unset: as "
                                           "the pairs, the paper's unbounded viscous wall without friction; inf: that "
                                           "viscous wall whatever the pairs)", lo=0.0, inf_ok=True)
    bottom_friction: float | None = _f(None, "the bottom's Coulomb coefficient (unset: as the pairs; inf: viscous)",
                                       lo=0.0, inf_ok=True)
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
    engine: str = _f("soft", "engine: soft (time-stepped soft spheres, the paper), event (hard disks, the t_c -> 0 limit, "
                             "TC model of duration contact_time) or moreau (rigid disks by contact dynamics)",
                     choices=ENGINE_NAMES)
    event_samples_per_period: int = _f(2000, "event engine: samples of the time averages per period (independent of t_c)",
                                       lo=1, hi=10**7)
    event_cap_per_period: int = _f(10**8, "event engine: stop with an error after this many events in one period "
                                          "(event storm, inelastic collapse)", lo=1, hi=10**15)
    event_prepare_contact_time: float = _f(0.01, "event engine: the bed is prepared at max(contact_time, this)", "cs",
                                           lo=0.0, lo_open=True)
    event_preparation: str = _f("soft", "event engine: who prepares the bed: soft (the soft engine settles and taps it) "
                                        "or hard (the event engine itself, the TC model alone, then the resting rule)",
                                choices=("soft", "hard"))
    event_resting: bool = _f(True, "event engine: resting contacts (a grain whose impact on the bottom or on a resting grain "
                                   "below it the TC model flags as an enduring contact, or whose rebound would return within "
                                   "t_c, rests there until the lift-off); false: the TC model alone")
    event_tc_time: float | None = _f(None, "event engine: the TC model's duration (unset: contact_time, the hard "
                                           "counterpart of the soft run at t_c)", "cs", lo=0.0)
    event_core_slack: float = _f(1e-4, "event engine: the hard disks' diameter is d0 (1 - this); a box L = 13 d0 holds a "
                                       "row of 13 disks of d0 only with zero slack (an infinitely fast Newton's cradle)",
                                 lo=0.0, hi=0.01)
    moreau_steps_per_period: int = _f(2000, "moreau engine: Moreau-Jean steps per vibration period (rounded up to a "
                                            "multiple of the samplings)", lo=20, hi=10**8)
    moreau_tolerance: float = _f(1e-4, "moreau engine: a step's Gauss-Seidel solve ends when no impulse changes by more "
                                       "than this x m0 (g + A0 omega^2) h in a sweep", lo=0.0, lo_open=True, hi=1.0)
    moreau_sweeps: int = _f(2000, "moreau engine: at most this many Gauss-Seidel sweeps a step (more: counted, not "
                                  "refused)", lo=1, hi=10**7)
    moreau_prepare_contact_time: float = _f(0.01, "moreau engine: the bed is prepared by the soft engine at max(contact_time, "
                                                  "this)", "cs", lo=0.0, lo_open=True)
    # numerics
    integrator: str = _f("gear5", "time integrator", choices=("gear5", "verlet"))
    dt_fraction: float = _f(50.0, "time step dt = t_c / dt_fraction (rounded so a period is whole steps)", lo=0.0, lo_open=True)
    skin: float = _f(0.1, "neighbour-list skin in units of d0", lo=0.0, lo_open=True)
    # observables
    cell_size: float = _f(1.0, "flux-field cell side in units of d0", lo=0.0, lo_open=True)
    flux_samples_per_period: int = _f(1, "J sampling: Δt = T / this (1 = stroboscopic at phase 0)", lo=1)
    flux_frame: str = _f("container", "frame of the flux cells", choices=("container", "lab"))
    field_phases: int = _f(0, "phase-resolved fields (packing fraction, velocity, temperature, stress, psi6) at this many "
                              "phases of the period, a divisor of series_per_period (0: none; vibrobed run --fields: 20)",
                           lo=0, hi=10**6)
    flux_blocks: int = _f(9, "blocks of the measurement for the unbiased J: J2_u from this many, checked against "
                             "twice as many (docs/model.md, Observables)", lo=2, hi=10_000)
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
        if self.field_phases and self.series_per_period % self.field_phases:
            raise ConfigError(
                f"field_phases: {self.field_phases} does not divide series_per_period = {self.series_per_period}; the "
                f"fields are sampled where the run's chunks end, so that a run with fields is the same run as without"
            )
        if self.width / self.cell_size > MAX_FLUX_CELLS:
            raise ConfigError(
                f"cell_size: {self.cell_size:g} d0 cuts the box (width {self.width:g} d0) into {self.width / self.cell_size:.3g} "
                f"flux cells across; at most {MAX_FLUX_CELLS}"
            )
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
        _check_engine(self)  # last: the engine's own checks (the soft engine's stability) see finite, sane numbers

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


def _check_engine(c) -> None:
    """The engine's own refusal of a config it cannot run (e.g. the event engine: equal disks of the linear law only)."""
    reason = engine_kind(c.engine).check(c)
    if reason:
        raise ConfigError(reason)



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


_LEADING_NUMBER = re.compile(r"\s*[+-]?\.?\d")  # a quantity starts with its number


def _convert_units(name: str, value: str, unit: str) -> float:
    """``value`` ("1.1 mm", "1e-4 s") in ``unit``'s engine unit. A number must lead: pint reads a bare unit name
    as one of it ("a" is a year, "ms" a millisecond), which in a config file is a slip, not a setting."""
    if not _LEADING_NUMBER.match(value):
        raise ConfigError(f"{name}: cannot read {value!r} as a quantity in {unit} (a number and a unit, as '0.01 cs')")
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
        if not (math.isfinite(value) or (m.get("inf_ok") and value == math.inf)):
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


def _engine_tables(data: dict[str, Any]) -> dict[str, Any]:
    """``data`` with each engine's table (``[event]`` in TOML: ``resting = false``) spelled as its flat settings
    (``event_resting = false``): an engine's settings are its own, read by its kind."""
    out = {k: v for k, v in data.items() if not (k in ENGINE_NAMES and isinstance(v, dict))}
    for name in ENGINE_NAMES:
        table = data.get(name)
        if not isinstance(table, dict):
            continue
        own = engine_kind(name).SETTINGS
        for sub, value in table.items():
            flat = f"{name}_{sub}"
            if flat not in own:
                known = ", ".join(s.removeprefix(name + "_") for s in own) or "none"
                raise ConfigError(f"{name}.{sub}: unknown setting of the {name} engine (known: {known})")
            if flat in data:
                raise ConfigError(f"{flat}: given twice (as {flat} and as {sub} in the [{name}] table)")
            out[flat] = value
    return out


# other spellings of a setting: alias -> field (the field's own name is the one results store)
ALIASES = {"limit_damping": "clip_normal"}


def _aliases(data: dict[str, Any]) -> dict[str, Any]:
    out = dict(data)
    for alias, name in ALIASES.items():
        if alias in out:
            value = out.pop(alias)
            if name in out and out[name] != value:
                raise ConfigError(f"{alias}: given twice with different values (as {alias} and as {name})")
            out[name] = value
    return out


def from_mapping(data: dict[str, Any]) -> RunConfig:
    """Build a config from a flat mapping; unknown keys are an error (``ALIASES`` spell some fields otherwise)."""
    if not isinstance(data, dict):
        raise ConfigError(f"config: expected a table of settings, got {type(data).__name__}")
    data = _aliases(_engine_tables(data))
    unknown = sorted(set(data) - set(FIELDS))
    if unknown:
        raise ConfigError(f"{unknown[0]}: unknown setting (known: {', '.join(FIELDS)})")
    return RunConfig(**data)
