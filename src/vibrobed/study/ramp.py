"""Onset hysteresis: α ramped up and then down through the onset at fixed A0, the bed carried along.

One ramp is one bed (one seed): prepared as a run at the first α (placement, settling, taps), then
shaken for ``transient`` periods there, then for ``periods_per_step`` periods at each α of the
ramp, up and then back down, without resettling. At each step the flux field is measured as in a
run (stroboscopic samples at phase 0, container cells) in two blocks, each after an unmeasured
period (:func:`ramp_one`), and reduced to the paper's J, the unbiased Ĵ² (the product of the two
blocks' fields) and J_u, and the roll amplitude R (:mod:`vibrobed.runner.convection`), beside
h_cm, v0 and σ. Between steps ω changes at phase 0 (z0 = 0): the box keeps its position and
its velocity jumps from A0 ω to A0 ω', a kick of A0 ‖ω' − ω‖ (0.07 mm/cs for a step of 0.1 in α at
α = 2, A0 = 1.1 mm), small against the grains' velocities.

Seeds run in parallel on a local process pool or a Dask cluster (:func:`vibrobed.study.sweep.executor_for`);
each finished seed is written to ``DIR/seed_<s>.nc`` at once, so a killed ramp loses only the seeds in
flight and a rerun skips the finished ones. :func:`vibrobed.analysis.hysteresis.hysteresis` finds the up
and down onsets; :func:`vibrobed.viz.ramp.plot_ramp` draws the loop.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from concurrent.futures import as_completed
from pathlib import Path

import numpy as np

from vibrobed.config import RunConfig, from_mapping, steps_per_period, to_toml
from vibrobed.container import Container
from vibrobed.files import atomic_to_netcdf, atomic_write_text
from vibrobed.runner.convection import roll_amplitude, signed_sqrt, unbiased_J2
from vibrobed.runner.observables import FluxField, block_sums, detachment_ratio
from vibrobed.runner.protocol import Runner

RAMP_FILE = "ramp.nc"
VALUES = ("J", "J2_u", "J_u", "roll", "h_cm", "v0", "sigma")


def ramp_alphas(alpha_min: float, alpha_max: float, step: float) -> tuple[np.ndarray, np.ndarray]:
    """The ramp's α, up from ``alpha_min`` to ``alpha_max`` and back down, and each step's branch (+1 up, −1 down)."""
    if not (0.0 < alpha_min < alpha_max and step > 0.0):
        raise ValueError(f"ramp: need 0 < alpha_min < alpha_max and step > 0, got {alpha_min}, {alpha_max}, {step}")
    n = int(math.floor((alpha_max - alpha_min) / step + 1e-9))
    if n < 2 or n > 1000:
        raise ValueError(f"ramp: {n + 1} values of alpha from {alpha_min} to {alpha_max} by {step}; use 3 to 1001")
    up = alpha_min + step * np.arange(n + 1)
    alphas = np.concatenate([up, up[-2::-1]])
    return alphas, np.concatenate([np.ones(n + 1), -np.ones(n)])


def ramp_one(config: RunConfig, alphas: Sequence[float], periods_per_step: int, blocks: int = 2) -> dict[str, np.ndarray]:
    """Ramp one bed (the seed of ``config``) through ``alphas``; per step the values of :data:`VALUES`.

    A step of P periods holds ``blocks`` blocks, each after one unmeasured period: the first absorbs the
    change of α, and the gaps keep a grain's rattle from being counted at the end of one block and undone at
    the start of the next (which biases Ĵ² of adjacent short blocks low). Ĵ² is the mean product of the
    blocks' fields; J and R are those of the blocks together."""
    first = config.replace(alpha=float(alphas[0]))
    runner = Runner(first)
    runner.prepare()
    sim = runner.sim
    for _ in range(config.transient):
        sim.advance(runner.nper)
    length = periods_per_step // blocks - 1
    if length < 1:
        raise ValueError(f"ramp: {periods_per_step} periods per step hold no {blocks} blocks after a period's gap each")
    out = {k: np.zeros(len(alphas)) for k in VALUES}
    cell = config.cell_size * config.diameter

    def where():
        return sim.positions if config.flux_frame == "container" else sim.lab_positions()

    for i, a in enumerate(alphas):
        c = config.replace(alpha=float(a))
        box = Container.from_alpha(config.box_width, c.amplitude, c.alpha, c.gravity)
        nper = steps_per_period(c)
        sim.set_dt(box.period / nper)
        sim.set_container(box, step=0)
        sim.reset_averages()
        flux = FluxField(config.box_width, cell)
        parts = [FluxField(config.box_width, cell) for _ in range(blocks)]
        for b in range(blocks):
            sim.advance(nper)  # the gap
            pos = where()
            for _ in range(length):
                sim.advance(nper)
                new = where()
                flux.update(pos, new)
                parts[b].update(pos, new)
                pos = new
        rest = periods_per_step - blocks * (length + 1)
        if rest:
            sim.advance(nper * rest)  # the rest of the step
        av = sim.averages()
        sums, counts = block_sums(parts, flux)
        j2 = unbiased_J2(sums / counts[:, None, None, None], gap=1)  # its blocks are a period apart already
        v0 = math.sqrt(av["v2"])
        out["J"][i] = flux.J
        out["J2_u"][i], out["J_u"][i], out["roll"][i] = j2, signed_sqrt(j2), roll_amplitude(flux.field)
        out["h_cm"][i], out["v0"][i] = av["h_cm"], v0
        out["sigma"][i] = detachment_ratio(av["h_cm"], runner.h_cm0, config.box_width, config.n_grains,
                                           config.diameter, v0, config.contact_time)
    return out


def _ramp_task(config_json: str, alphas: list[float], periods_per_step: int) -> dict[str, list[float]]:
    out = ramp_one(from_mapping(json.loads(config_json)), alphas, periods_per_step)
    return {k: v.tolist() for k, v in out.items()}


def _dataset(values: dict, alphas, branch, seed: int, config: RunConfig, periods_per_step: int):
    import xarray as xr

    from vibrobed._version import __version__

    units = {"J": "cells per sample", "J2_u": "cells2 per sample2", "J_u": "cells per sample", "roll": "cells per sample",
             "h_cm": "mm", "v0": "mm/cs", "sigma": "1"}
    data = {k: (("seed", "step"), np.asarray(values[k])[None, :], {"units": units[k]}) for k in VALUES}
    ds = xr.Dataset(data, coords={"seed": [seed], "alpha": (("step",), np.asarray(alphas)),
                                  "branch": (("step",), np.asarray(branch), {"long_name": "+1 up, -1 down"})})
    ds.attrs.update(title="vibrobed ramp", config=config.to_json(), periods_per_step=periods_per_step,
                    version=__version__)
    return ds


def run_ramp(config: RunConfig, alphas, branch, seeds: Sequence[int], out: str | Path, periods_per_step: int = 20,
             scheduler: str | None = None, workers: int | None = None, progress: bool = True):
    """Ramp every seed (finished seeds in ``out`` are kept) and return the gathered dataset (dims seed, step)."""
    import xarray as xr

    from vibrobed.study.sweep import executor_for

    d = Path(out)
    d.mkdir(parents=True, exist_ok=True)
    atomic_write_text(d / "config.toml", to_toml(config))
    todo = [s for s in seeds if not (d / f"seed_{s}.nc").exists()]
    if progress:
        print(f"ramp: t_c = {config.contact_time:g} cs, A0 = {config.amplitude:g} mm, {len(alphas)} steps of "
              f"{periods_per_step} periods, alpha {alphas[0]:g} -> {max(alphas):g} -> {alphas[-1]:g}; "
              f"{len(seeds) - len(todo)} of {len(seeds)} seeds done", flush=True)
    if todo:
        with executor_for(scheduler, workers) as ex:
            futures = {ex.submit(_ramp_task, config.replace(seed=s).to_json(), list(map(float, alphas)),
                                 periods_per_step): s for s in todo}
            for k, f in enumerate(as_completed(futures), 1):
                s = futures[f]
                atomic_to_netcdf(_dataset(f.result(), alphas, branch, s, config.replace(seed=s), periods_per_step),
                                 d / f"seed_{s}.nc")
                if progress:
                    print(f"ramp: seed {s} done ({k} of {len(todo)})", flush=True)
    parts = []
    for s in seeds:
        with xr.open_dataset(d / f"seed_{s}.nc", engine="netcdf4") as p:
            parts.append(p.load())
    ds = xr.concat(parts, dim="seed")
    ds.attrs.update(parts[0].attrs)
    ds.attrs["config"] = config.to_json()
    atomic_to_netcdf(ds, d / RAMP_FILE)
    return ds
