"""Whole runs of vibrobed's protocol for the soft-against-event benchmarks and studies.

A run is ``vibrobed.run`` of a :class:`~vibrobed.config.RunConfig` (the paper's bed: N = 100,
ε = 0.9, wall factor 20, unless set otherwise): preparation, ``transient`` periods, then
``periods`` measured ones (``docs/model.md``, "The protocol of a run"). Used by
``benchmarks.studies.soft_vs_event`` (agreement) and ``benchmarks.speed.bench_event`` (cost).
"""

from __future__ import annotations

import contextlib
import tempfile
from pathlib import Path
from typing import NamedTuple

from vibrobed.config import RunConfig
from vibrobed.runner.protocol import run

OBS = ("J", "h_cm", "v0", "sigma")  # the observables compared (``docs/model.md``, "Observables (Eqs. 7–10)")


class RunSummary(NamedTuple):
    """What the benchmarks keep of one run."""

    engine: str  # "soft" or "event"
    contact_time: float  # t_c [cs]
    alpha: float  # α = A0 ω²/g
    seed: int
    obs: dict  # J, h_cm [mm], v0 [mm/cs], sigma
    seconds_per_period: float  # wall time of the shaking (preparation excluded) per period [s]
    events: int  # collisions (event engine; the summary's count for the soft engine)
    tc_elastic_fraction: float  # share of the event engine's collisions made elastic by the TC model
    rest_fraction: float  # share of its collisions that end at rest


def run_summary(engine: str, contact_time: float, alpha: float, seed: int, periods: int, transient: int,
                prepared_dir: str | None, extra: dict | None = None) -> RunSummary:
    """Run ``engine`` at contact time ``contact_time`` [cs] and acceleration ``alpha`` for ``transient`` +
    ``periods`` periods, with the prepared beds cached in ``prepared_dir``; ``extra`` holds further
    ``RunConfig`` fields, and ``event_tc_factor``: the TC model's duration in units of ``contact_time``."""
    extra = dict(extra) if extra else {}
    if "event_tc_factor" in extra:  # the TC model's duration, a multiple of the run's t_c
        extra["event_tc_time"] = extra.pop("event_tc_factor") * contact_time
    c = RunConfig(engine=engine, contact_time=contact_time, alpha=alpha, seed=seed, periods=periods,
                  transient=transient, **extra)
    s = run(c, prepared_dir=prepared_dir).summary
    shake = s["steps"] / s["steps_per_s"]
    return RunSummary(engine, contact_time, alpha, seed, {k: s[k] for k in OBS}, shake / (periods + transient),
                      s["events"], s["tc_elastic_fraction"], s["rest_fraction"])


def prepared_dir(path: str | None):
    """A context manager giving the directory for the prepared beds: ``path`` (created, kept), or a
    temporary one removed afterwards when ``path`` is None."""
    if path:
        Path(path).mkdir(parents=True, exist_ok=True)
        return contextlib.nullcontext(path)
    return tempfile.TemporaryDirectory()


def run_mode(modes: dict, a) -> None:
    """Run the mode ``a.what`` of ``modes`` (name -> (function, periods, transient, t_c list, α list)), its
    defaults filling the options ``a`` leaves unset."""
    fn, periods, transient, tcs, alphas = modes[a.what]
    a.periods = a.periods or periods
    a.transient = transient if a.transient is None else a.transient
    a.tcs = a.tcs or tcs
    a.alphas = a.alphas or alphas
    fn(a)
