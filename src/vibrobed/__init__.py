"""vibrobed: soft-sphere (DEM) simulation of vertically vibrated granular beds.

The model and protocol of S. Luding et al., Phys. Rev. E 50, R1762 (1994): disks in a
box shaken as z0(t) = A0 sin(ω t), linear spring–dashpot contacts with viscous
tangential friction, a fifth-order Gear predictor–corrector, Taguchi's convection
strength J and the detachment ratio σ.

Typical use::

    import vibrobed
    result = vibrobed.run(vibrobed.RunConfig(contact_time=0.1, periods=40))
    print(result["J"], result["sigma"])
"""

from vibrobed import _compat
from vibrobed._version import __version__

_compat.install()  # the import paths of vibrobed 0.2, for one release
from vibrobed.config import ConfigError, RunConfig, from_mapping, read_toml  # noqa: E402
from vibrobed.contact.params import ContactParameters  # noqa: E402
from vibrobed.container import Container  # noqa: E402
from vibrobed.engines.base import Engine, EngineError  # noqa: E402
from vibrobed.engines.registry import ENGINE_NAMES, make_engine  # noqa: E402
from vibrobed.engines.soft.simulation import Simulation, SimulationError  # noqa: E402
from vibrobed.runner.observables import FluxField, detachment_ratio  # noqa: E402
from vibrobed.runner.protocol import run  # noqa: E402
from vibrobed.runner.results import Result  # noqa: E402

__all__ = [
    "ConfigError",
    "ENGINE_NAMES",
    "Engine",
    "EngineError",
    "ContactParameters",
    "Container",
    "FluxField",
    "Result",
    "RunConfig",
    "Simulation",
    "SimulationError",
    "__version__",
    "detachment_ratio",
    "from_mapping",
    "make_engine",
    "read_toml",
    "run",
]
