"""Configs in and out: flat mappings, TOML files (with engine sub-tables), the commented default."""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any

from vibrobed.config.errors import ConfigError
from vibrobed.config.schema import FIELDS, RunConfig, _range_text, from_mapping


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
