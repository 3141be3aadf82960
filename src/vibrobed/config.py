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

from .contact.registry import LAW_NAMES
from .state import max_grains_in_box

MAX_LAYERS = 10_000
OPERATIONAL = ("checkpoint_every",)  # settings that never change a run's result
# Settings added after vibrobed 0.2: left out of run and preparation keys while they
# hold their default, so every earlier run keeps its key (and its directory).
LATER_DEFAULTS = {
    "contact_law": "linear", "reference_velocity": 1.0, "friction_coefficient": None,
    "tangential_stiffness_ratio": 2.0 / 7.0, "rotation": False, "diameter_spread": 0.0,
}


def keyed(settings: dict[str, Any]) -> dict[str, Any]:
    """``settings`` without the later settings that hold their defaults (see LATER_DEFAULTS)."""
    return {k: v for k, v in settings.items() if not (k in LATER_DEFAULTS and v == LATER_DEFAULTS[k])}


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
    n_grains: int = _f(100, "number of grains N", lo=1)
    diameter: float = _f(2.0, "grain diameter d0", "mm", lo=0.0, lo_open=True)
    # container
    width: float = _f(13.0, "box width L in units of d0", lo=1.0)
    amplitude: float = _f(1.1, "vibration amplitude A0", "mm", lo=0.0, lo_open=True)
    alpha: float = _f(2.0, "dimensionless acceleration α = A0 ω²/g", lo=0.0, lo_open=True)
    gravity: float = _f(1.0, "gravitational acceleration g", "mm/cs^2", lo=0.0, lo_open=True)
    # contact law
    restitution: float = _f(0.9, "coefficient of restitution ε of a pair", lo=0.0, hi=1.0, lo_open=True, hi_open=True)
    contact_time: float = _f(0.01, "contact time t_c of a pair", "cs", lo=0.0, lo_open=True)
    tangential_ratio: float = _f(1.0, "D_t / D_n", lo=0.0)
    wall_factor: float = _f(20.0, "lateral-wall dissipation D̃/D", lo=0.0)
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

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            object.__setattr__(self, f.name, _check(f, getattr(self, f.name)))
        if self.n_grains > MAX_LAYERS * max_grains_in_box(self.box_width, self.diameter):
            raise ConfigError(
                f"n_grains: {self.n_grains} grains do not fit in the box: at most {MAX_LAYERS} layers of "
                f"{max_grains_in_box(self.box_width, self.diameter)} (width {self.width} d0)"
            )

    # -- derived ------------------------------------------------------------------
    @property
    def box_width(self) -> float:
        """L [mm]."""
        return self.width * self.diameter

    @property
    def omega(self) -> float:
        """Angular frequency ω = sqrt(α g / A0) [cs⁻¹]."""
        return math.sqrt(self.alpha * self.gravity / self.amplitude)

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


def warnings_for(config: RunConfig) -> list[str]:
    """Legal but dubious settings, each as a one-line warning."""
    from .params import ContactParameters

    out = []
    if config.dt_fraction < 20:
        out.append(f"dt_fraction = {config.dt_fraction:g} < 20: fewer than 20 steps per contact resolve it poorly")
    p = ContactParameters.from_restitution(config.restitution, config.contact_time)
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
