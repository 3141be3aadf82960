"""The engines vibrobed knows, by name (no compiled code: the config imports this).

Each engine is a subpackage of :mod:`vibrobed.engines` whose ``kind`` module describes it
(:class:`vibrobed.engines.base.EngineKind`): adding an engine is a new subpackage and one
line here. :func:`make_engine` builds one from a config.
"""

from __future__ import annotations

import importlib
from types import ModuleType

ENGINE_NAMES = ("soft", "event", "moreau")  # the soft engine first: the default, the paper's


def engine_kind(name: str) -> ModuleType:
    """The :class:`~vibrobed.engines.base.EngineKind` of the engine ``name`` (its ``kind`` module)."""
    if name not in ENGINE_NAMES:
        raise ValueError(f"unknown engine {name!r} (known: {', '.join(ENGINE_NAMES)})")
    return importlib.import_module(f"vibrobed.engines.{name}.kind")


def make_engine(config, positions, container, dt: float):
    """An engine of ``config.engine`` holding ``positions`` [mm] at rest in ``container``, stepping ``dt`` [cs]."""
    return engine_kind(config.engine).create(config, positions, container, dt)
