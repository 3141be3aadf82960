"""Checkpoints of a run in progress: one ``.npz`` written atomically at a period boundary.

A checkpoint holds the runner's own record (periods done, the rest state, the flux fields,
the series, the block sums, the timings and the config) beside the engine's state, which
the runner stores as the engine hands it out (:meth:`vibrobed.engines.base.Engine.get_state`)
and hands back unread. Restoring it continues the run bit-identically.

Checkpoints of vibrobed 0.2 restore: their engine keys are the ones the engines still
write (the soft engine's ``g``, ``pairs``, …; the event engine's ``ev_*``), and a soft
checkpoint of vibrobed < 0.2 without a pair list rebuilds it. One written for another config
is refused with a clear message (compared as run keys compare configs, so a setting added
later and left at its default means the same).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from vibrobed.config import OPERATIONAL, keyed
from vibrobed.files import atomic_savez

CHECKPOINT = "checkpoint.npz"
_RECORD = ("period", "h_cm0", "settled", "settle_time", "rest_positions", "block_sums", "shake_seconds",
           "shake_steps", "settle_seconds", "config", "map_start", "map_end", "prev_flux_pos")


def _fluxes(runner) -> list[tuple[str, object]]:
    return ([("flux", runner.flux)] + [(f"block{i}", b) for i, b in enumerate(runner.block_flux)]
            + [(f"fine{i}", b) for i, b in enumerate(runner.fine_flux)])


def _runner_keys(runner) -> set[str]:
    """Every key of the runner's own record in a checkpoint; the others are the engine's."""
    keys = set(_RECORD)
    for name, _ in _fluxes(runner):
        keys.update((f"{name}_sum", f"{name}_sum_mm", f"{name}_n"))
    keys.update(f"series_{k}" for k in runner.series)
    keys.update(f"frames_{k}" for k in runner.frames)
    keys.update(("fields_sums", "fields_samples", "fields_top"))
    return keys


def _result_settings(settings: dict) -> dict:
    """The settings that determine a run's result (how often to checkpoint and the step cap do not)."""
    return {k: v for k, v in settings.items() if k not in OPERATIONAL}


def write(runner, path: Path) -> None:
    """Write the whole state of ``runner`` (a :class:`vibrobed.runner.protocol.Runner`) to ``path``."""
    arrays = {k: np.asarray(v) for k, v in runner.sim.get_state().items()}
    clash = _runner_keys(runner) & set(arrays)
    if clash:
        raise RuntimeError(f"the engine's state uses the runner's checkpoint keys {sorted(clash)}")
    arrays.update({
        "period": np.int64(runner.period), "h_cm0": np.float64(runner.h_cm0),
        "settled": np.bool_(runner.settled), "settle_time": np.float64(runner.settle_time),
        "rest_positions": runner.rest_positions,
        "block_sums": np.array(runner.block_sums).reshape(-1, 3),
        "shake_seconds": np.float64(runner.shake_seconds), "shake_steps": np.int64(runner.shake_steps),
        "settle_seconds": np.float64(runner.settle_seconds), "config": np.str_(runner.config.to_json()),
    })
    for name, ff in _fluxes(runner):
        st = ff.state()
        arrays[f"{name}_sum"] = st["sum"]
        arrays[f"{name}_sum_mm"] = st["sum_mm"]
        arrays[f"{name}_n"] = np.array([st["samples"], st["crossings"]], dtype=np.int64)
    for k, v in runner.series.items():
        arrays[f"series_{k}"] = np.array(v, dtype=np.float64)
    if runner.frames["t"]:
        for k, v in runner.frames.items():
            arrays[f"frames_{k}"] = np.array(v, dtype=np.float64)
    for name in ("map_start", "map_end", "prev_flux_pos"):
        v = getattr(runner, name)
        if v is not None:
            arrays[name] = v
    if runner.fields is not None:  # the phase-resolved fields' sums and their grid's top
        arrays.update(fields_sums=runner.fields.sums, fields_samples=runner.fields.samples,
                      fields_top=np.float64(runner.fields.nz * runner.fields.h))
    atomic_savez(path, arrays)


def read(runner, path: Path) -> None:
    """Restore ``runner`` from the checkpoint at ``path``; ValueError if it belongs to another config."""
    with np.load(path, allow_pickle=False) as z:
        d = {k: z[k] for k in z.files}
    if keyed(_result_settings(json.loads(str(d["config"])))) != keyed(_result_settings(runner.config.to_dict())):
        raise ValueError(f"{path} belongs to another config")
    own = _runner_keys(runner)
    sim = runner.kind.create(runner.config, d["rest_positions"], runner.shaken, float(d["dt"]))
    sim.set_state({k: v for k, v in d.items() if k not in own})
    runner.sim = sim
    runner.period = int(d["period"])
    runner.h_cm0 = float(d["h_cm0"])
    runner.settled = bool(d["settled"])
    runner.settle_time = float(d["settle_time"])
    runner.rest_positions = d["rest_positions"]
    runner.block_sums = list(d["block_sums"])
    runner.shake_seconds = float(d["shake_seconds"])
    runner.shake_steps = int(d["shake_steps"])
    runner.settle_seconds = float(d["settle_seconds"])
    # a checkpoint of vibrobed 0.3.0 or earlier has no fine blocks: written during the measurement, the unbiased
    # J's keys of the resumed run are left undefined (nan) rather than computed from part of it
    runner.fine_missing = "fine0_n" not in d and runner.period > runner.config.transient
    for name, ff in _fluxes(runner):
        if f"{name}_n" not in d and name.startswith("fine"):
            continue
        n = d[f"{name}_n"]
        ff.set_state({"sum": d[f"{name}_sum"], "sum_mm": d[f"{name}_sum_mm"], "samples": n[0], "crossings": n[1]})
    runner.series = {k: list(d[f"series_{k}"]) for k in runner.series}
    runner.series["contacts"] = [int(v) for v in runner.series["contacts"]]
    if "frames_t" in d:
        runner.frames = {k: list(d[f"frames_{k}"]) for k in runner.frames}
    for name in ("map_start", "map_end", "prev_flux_pos"):
        setattr(runner, name, d.get(name))
    if "fields_sums" in d:
        from vibrobed.runner.fields import PhaseFields

        runner.fields = PhaseFields(runner.width, float(d["fields_top"]) - 1e-9, runner.d0, runner.field_phases)
        runner.fields.set_state({"sums": d["fields_sums"], "samples": d["fields_samples"]})
