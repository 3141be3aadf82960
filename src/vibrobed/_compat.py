"""The import paths of vibrobed 0.2, kept for one release (0.3) with a DeprecationWarning.

vibrobed 0.3 moved its flat modules into layered subpackages (see ``docs/development.md``).
``import vibrobed.protocol`` (and every other 0.2 path below) still works: a finder on
``sys.meta_path`` hands out the module at its new place under the old name, once, with a
warning that names the new path. They go in vibrobed 0.4.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.util
import sys
import warnings

# 0.2 module -> its 0.3 home
MOVED = {
    "vibrobed.params": "vibrobed.contact.params",
    "vibrobed.contact.linear": "vibrobed.contact.laws.linear",
    "vibrobed.contact.hertz": "vibrobed.contact.laws.hertz",
    "vibrobed.contact.walton_braun": "vibrobed.contact.laws.walton_braun",
    "vibrobed.collide": "vibrobed.study.collide",
    "vibrobed.simulation": "vibrobed.engines.soft.simulation",
    "vibrobed.state": "vibrobed.engines.soft.preparation",
    "vibrobed.engine": "vibrobed.engines.soft.kernels",
    "vibrobed.engine.drive": "vibrobed.engines.soft.kernels.drive",
    "vibrobed.engine.forces": "vibrobed.engines.soft.kernels.forces",
    "vibrobed.engine.fpenv": "vibrobed.engines.soft.kernels.fpenv",
    "vibrobed.engine.generic": "vibrobed.engines.soft.kernels.generic",
    "vibrobed.engine.integrators": "vibrobed.engines.soft.kernels.integrators",
    "vibrobed.engine.layout": "vibrobed.engines.soft.kernels.layout",
    "vibrobed.engine.neighbours": "vibrobed.engines.soft.kernels.neighbours",
    "vibrobed.engine.event": "vibrobed.engines.event.kernels",
    "vibrobed.engine.event_prep": "vibrobed.engines.event.kernels.separate",
    "vibrobed.event_engine": "vibrobed.engines.event.simulation",
    "vibrobed.protocol": "vibrobed.runner.protocol",
    "vibrobed.observables": "vibrobed.runner.observables",
    "vibrobed.results": "vibrobed.runner.results",
    "vibrobed.sweep": "vibrobed.study.sweep",
    "vibrobed.experiments": "vibrobed.study.experiments",
    "vibrobed.stats": "vibrobed.analysis.stats",
    "vibrobed.onsets": "vibrobed.analysis.onsets",
    "vibrobed.sequential": "vibrobed.analysis.sequential",
    "vibrobed.settle": "vibrobed.reproduction.adaptive",
    "vibrobed.report": "vibrobed.reproduction",  # report.py split into rules, claims, sections, render, pipeline
    "vibrobed.plots": "vibrobed.viz",  # plots.py split into viz (drawing) and analysis (what it computed)
    "vibrobed.trajectory": "vibrobed.viz.trajectory",
    "vibrobed.cli_animate": "vibrobed.cli.animate",
    "vibrobed.cli_collide": "vibrobed.cli.collide",
    "vibrobed.cli_errors": "vibrobed.cli.errors",
    "vibrobed.cli_sweep": "vibrobed.cli.sweep",
}


class _Alias(importlib.abc.Loader):
    def __init__(self, old: str, new: str):
        self.old, self.new = old, new

    def create_module(self, spec):
        warnings.warn(f"{self.old} is deprecated since vibrobed 0.3 and goes in 0.4: import {self.new}",
                      DeprecationWarning, stacklevel=3)
        return importlib.import_module(self.new)

    def exec_module(self, module) -> None:  # the new module is executed already
        return None


class _Finder(importlib.abc.MetaPathFinder):
    def find_spec(self, fullname, path, target=None):
        new = MOVED.get(fullname)
        if new is None:
            return None
        return importlib.util.spec_from_loader(fullname, _Alias(fullname, new))


def install() -> None:
    """Put the finder on ``sys.meta_path`` (once)."""
    if not any(isinstance(f, _Finder) for f in sys.meta_path):
        sys.meta_path.insert(0, _Finder())  # before the path finder, which would load a second copy of a module
