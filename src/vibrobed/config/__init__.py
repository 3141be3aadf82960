"""Run configuration: one frozen, validated record of everything that defines a run.

Units are the paper's: mm, cs (0.01 s), grain mass m0 = 1, so g = 1 mm/cs². Dimensional
fields also accept a string with units (``"1e-4 s"``, ``"10 m/s**2"``, ``"1.1 mm"``),
converted once, at the edge (with pint). Every field has a default taken from the paper or from the choices of docs/model.md ("How we read the
paper"), and every field is checked when a config is made: a bad value raises
:class:`ConfigError` with a one-line message naming the field and its allowed range.

- :mod:`.schema`: :class:`RunConfig`, its fields and their checks;
- :mod:`.keys`: the run keys that name run directories and prepared beds;
- :mod:`.budget`: the step budget, the refusals of runs too long or too coarse;
- :mod:`.advice`: warnings for legal but dubious settings;
- :mod:`.io`: TOML in and out.

An engine's own settings, its refusals and its cost are its kind's
(:mod:`vibrobed.engines.registry`); this package imports no compiled code.
"""

from vibrobed.config.advice import TANGENTIAL_RESOLUTION, side_tangential_factor, tangential_rate, warnings_for
from vibrobed.config.budget import (
    DEFAULT_MAX_STEPS,
    MAX_STEPS_LIMIT,
    MIN_STEPS_PER_PERIOD,
    SECONDS_PER_GRAIN_STEP,
    SECONDS_PER_STEP,
    WARN_SECONDS,
    WARN_STEPS,
    budget_text,
    contact_parameters_or_error,
    duration_text,
    prepare_contact_time,
    step_budget,
    steps_per_period,
)
from vibrobed.config.errors import ConfigError
from vibrobed.config.io import default_toml, load_toml, read_toml, to_toml
from vibrobed.config.keys import LATER_DEFAULTS, OPERATIONAL, keyed, settings_hash
from vibrobed.config.schema import (
    FIELDS,
    MAX_FLUX_CELLS,
    MAX_GRAINS,
    MAX_LAYERS,
    MAX_WIDTH,
    RunConfig,
    check_settings,
    from_mapping,
)

__all__ = [
    "DEFAULT_MAX_STEPS", "FIELDS", "LATER_DEFAULTS", "MAX_FLUX_CELLS", "MAX_GRAINS", "MAX_LAYERS", "MAX_STEPS_LIMIT",
    "MAX_WIDTH", "MIN_STEPS_PER_PERIOD", "OPERATIONAL", "SECONDS_PER_GRAIN_STEP", "SECONDS_PER_STEP",
    "TANGENTIAL_RESOLUTION", "WARN_SECONDS", "WARN_STEPS", "ConfigError", "RunConfig", "budget_text", "check_settings",
    "contact_parameters_or_error", "default_toml", "duration_text", "from_mapping", "keyed", "load_toml",
    "prepare_contact_time", "read_toml", "settings_hash", "side_tangential_factor", "step_budget", "steps_per_period",
    "tangential_rate", "to_toml", "warnings_for",
]
