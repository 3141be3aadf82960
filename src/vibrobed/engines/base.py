"""The engine contract: what the runner needs of an engine, and nothing it may ask beyond.

An engine advances a bed of grains in the container frame of a (possibly shaken) box:
the soft engine (:mod:`vibrobed.engines.soft`) by time steps of a spring–dashpot model,
the event engine (:mod:`vibrobed.engines.event`) collision by collision, the moreau engine
(:mod:`vibrobed.engines.moreau`) by steps of contact dynamics. The runner
(:mod:`vibrobed.runner.protocol`) drives any through :class:`Engine` alone and never asks
which one it holds; an engine's own settings, preparation, state and errors stay in its
package, described to the rest of vibrobed by an :class:`EngineKind` (its ``kind.py``) that
:func:`vibrobed.engines.registry.engine_kind` finds by name.

Nothing here imports compiled code: the config validates against the kinds.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol, runtime_checkable

import numpy as np


@dataclass(frozen=True)
class ChunkStats:
    """What an engine reports after a chunk: contacts at its end and neighbour-list rebuilds during it."""

    pair_contacts: int
    wall_contacts: int
    rebuilds: int

    @property
    def contacts(self) -> int:
        return self.pair_contacts + self.wall_contacts


class TimeAverages:
    """The time averages every engine accumulates in ``obs`` = [samples, Σ⟨z⟩, Σ⟨v²⟩, Σ|v_cm|²]."""

    obs: np.ndarray

    def accumulated(self) -> np.ndarray:
        """The running sums behind :meth:`averages`: [samples, Σ⟨z⟩, Σ⟨v²⟩] (for block averages)."""
        return self.obs[:3].copy()

    def averages(self) -> dict[str, float]:
        """Time averages since the last reset: ⟨h_cm⟩ [mm], ⟨v²⟩ [mm²/cs²] (container frame), ``⟨|v_cm|²⟩``."""
        n = self.obs[0]
        if n == 0:
            return {"h_cm": math.nan, "v2": math.nan, "vcm2": math.nan, "steps": 0}
        return {"h_cm": self.obs[1] / n, "v2": self.obs[2] / n, "vcm2": self.obs[3] / n, "steps": int(n)}


class StepClock:
    """The clock every engine keeps: ``step`` steps of ``dt`` since the vibration started, in ``container``."""

    step: int
    dt: float

    @property
    def time(self) -> float:
        """Time since the vibration started [cs]."""
        return self.step * self.dt

    def advance_to(self, time: float) -> ChunkStats:
        """Advance to the step nearest ``time`` [cs] (never backwards)."""
        return self.advance(int(round(time / self.dt)) - self.step)

    def lab_positions(self) -> np.ndarray:
        """(N, 2) positions in the lab frame [mm] (z + z0(t))."""
        p = self.positions
        p[:, 1] += self.container.z0(self.time)
        return p


class EngineError(RuntimeError):
    """An engine could not go on. ``code`` is a member of the engine's own error enum (their values are
    disjoint across engines), ``time`` [cs] when it stopped, ``grain`` and ``other`` (−1: none) who."""

    code: int
    time: float
    grain: int
    other: int


@runtime_checkable
class Engine(Protocol):
    """What the runner, the preparation and the tools use of an engine (every engine implements it).

    Positions are in the container frame [mm] (x from the left wall, z from the bottom),
    velocities relative to the box [mm/cs]. ``advance(n)`` moves the clock by ``n`` steps of
    ``dt``: a time-stepped engine integrates them, an event engine processes every event up to
    then; ``dt`` is where the runner looks. ``get_state`` returns arrays and numbers only, all
    an engine needs to continue bit-identically (the runner stores them in checkpoints without
    reading them); ``set_state`` takes them back.
    """

    n: int
    dt: float
    step: int
    radii: np.ndarray
    masses: np.ndarray

    @property
    def time(self) -> float: ...

    @property
    def positions(self) -> np.ndarray: ...

    @property
    def velocities(self) -> np.ndarray: ...

    @property
    def angular_velocities(self) -> np.ndarray: ...

    def lab_positions(self) -> np.ndarray: ...

    def kinetic_energy(self) -> float: ...

    def mean_height(self) -> float: ...

    def advance(self, n_steps: int) -> ChunkStats: ...

    def set_container(self, container, step: int = 0) -> None: ...

    def set_dt(self, dt: float) -> None: ...

    def reset_averages(self) -> None: ...

    def accumulated(self) -> np.ndarray: ...

    def averages(self) -> dict[str, float]: ...

    def get_state(self) -> dict[str, Any]: ...

    def set_state(self, state: Mapping[str, Any]) -> None: ...

    def diagnostics(self) -> dict[str, Any]:
        """The engine's own named figures for the run's summary (e.g. ``events``); {} when it has none."""
        ...


@dataclass
class Prepared:
    """A bed ready to shake: the engine (clock at 0, averages reset, in the shaken box at the run's dt)
    and what the preparation measured of the rest state."""

    engine: Engine
    h_cm0: float  # centre-of-mass height of the bed at rest [mm]
    rest_positions: np.ndarray  # (N, 2) [mm], container frame
    settled: bool  # the bed came to rest within settle_time
    settle_time: float  # simulated preparation time [cs]
    settle_seconds: float  # its wall time [s]


Progress = Callable[[str, float, float], None]


class EngineKind(Protocol):
    """An engine as the rest of vibrobed knows it: its name, the settings it owns, how a run of it is
    checked, costed, prepared and built (a module ``vibrobed.engines.<name>.kind``; nothing at its top
    level imports compiled code)."""

    NAME: str
    DESCRIPTION: str
    SETTINGS: tuple[str, ...]  # the config fields it owns (ignored by other engines)
    ALWAYS_KEYED: tuple[str, ...]  # of those, the ones kept in its run keys even at their defaults
    TIME_STEPPED: bool  # its run advances by the step dt = t_c/dt_fraction (the step's warnings concern it)

    def check(self, config) -> str | None:
        """A one-line reason why this engine cannot run ``config`` (None: it can)."""

    def warnings(self, config) -> list[str]:
        """One-line warnings about legal but doubtful settings for this engine (stability, validity)."""

    def likely_cause(self, config, error: EngineError) -> str | None:
        """The likely cause of ``error`` in a run of ``config``, where the engine's checks can tell (None: they cannot)."""

    def prepare_contact_time(self, config) -> float:
        """The contact time [cs] of the soft preparation of the bed."""

    def steps_per_period(self, config, sampling: int) -> int | None:
        """The run's steps per period, a multiple of ``sampling`` (None: beyond the float range)."""

    def log_preparation_steps(self, config, log_soft_steps: float, log_steps_per_period: float) -> float:
        """ln of the preparation's steps: the soft preparation's ``exp(log_soft_steps)``, or the engine's own."""

    def log_seconds(self, config, log_prep_steps: float, log_shake_steps: float, log_step_seconds: float) -> float:
        """ln of a rough estimate of the run's wall time [s]."""

    def prepare(self, config, shaken, dt: float, prepared_dir: Path | None, progress: Progress | None) -> Prepared:
        """Place and settle the bed of ``config``; the engine ready in ``shaken`` at step ``dt``."""

    def create(self, config, positions: np.ndarray, container, dt: float) -> Engine:
        """An engine of ``config`` holding ``positions`` at rest in ``container`` (to restore a state into)."""
