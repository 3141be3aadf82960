"""The protocol of one run (docs/model.md, "The protocol of a run"): prepare, shake, measure.

1. Place N grains without overlap (seeded) and let them settle at rest in the still
   container; then (``compaction_taps`` > 0, default 20) tap the bed for that many
   periods at ``compaction_alpha`` (default 2.5) and let it settle again, so that the
   rest state is reasonably dense (docs/model.md, "Observables (Eqs. 7–10)": otherwise shaking compacts the loosely
   poured bed and h_cm < h_cm0); h_cm0 is then the centre-of-mass height above the bottom.
2. Start z0(t) = A0 sin(ω t) at phase 0 and discard ``transient`` periods.
3. Measure over ``periods`` periods: the flux field sampled every T/k (default
   stroboscopically at phase 0), time averages of h_cm and ⟨v²⟩ (sampled every 8th step),
   the displacement map over ``displacement_periods`` periods, and time series.

The time step is t_c/dt_fraction rounded down so that one period is a whole number
of steps (a multiple of the sampling counts), so samples fall exactly on their phase;
the config refuses a period shorter than 20 such steps and a run of more than
``max_steps`` steps (:func:`vibrobed.config.step_budget`).
A run is fully determined by its config (which holds the seed). With a ``run_dir`` it
writes a checkpoint every ``checkpoint_every`` periods, or by default about once a
minute of wall time (at a period boundary, atomically), and can resume from it
bit-identically: the state is saved whole, and the neighbour list is rebuilt at
every chunk boundary anyway, so the continuation repeats the same arithmetic.

The runner holds its engine through the contract of :mod:`vibrobed.engines.base` and never
asks which engine it is: the engine's kind prepares the bed, the engine steps it, its
state goes into checkpoints unread, and its diagnostics into the summary.
"""

from __future__ import annotations

import math
import shutil
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from vibrobed._version import __version__
from vibrobed.config import RunConfig, steps_per_period, to_toml
from vibrobed.container import Container
from vibrobed.engines.base import EngineError
from vibrobed.engines.common import contact_model, contact_parameters, grain_diameters  # noqa: F401  (0.2 API)
from vibrobed.engines.registry import engine_kind
from vibrobed.engines.soft.preparation import preparation_key  # noqa: F401  (0.2 API)
from vibrobed.files import atomic_write_text
from vibrobed.runner import checkpoint as _checkpoint
from vibrobed.runner.checkpoint import CHECKPOINT
from vibrobed.runner.convection import J_of_blocks, estimators, jackknife
from vibrobed.runner.fields import PhaseFields
from vibrobed.runner.observables import FluxField, block_sums, detachment_ratio
from vibrobed.runner.results import Result, RunRecord

CONFIG_FILE = "config.toml"
OWN_BED_DIR = "preparation"  # a run's own settled bed and its preparation's checkpoint, while it runs
AUTO_CHECKPOINT_SECONDS = 60.0
N_BLOCKS = 6


class Runner:
    """The state of a run in progress; ``run()`` drives it to the end."""

    def __init__(self, config: RunConfig, progress: Callable[[str, float, float], None] | None = None):
        self.config = config
        self.progress = progress
        c = config
        self.kind = engine_kind(c.engine)
        self.contact = contact_model(c)
        self.width = c.box_width
        self.d0 = c.diameter
        self.shaken = Container.from_alpha(self.width, c.amplitude, c.alpha, c.gravity)
        self.nper = steps_per_period(c)
        self.dt = self.shaken.period / self.nper
        self.chunk = self.nper // c.series_per_period
        self.flux_every = c.series_per_period // c.flux_samples_per_period  # in chunks
        self.n_blocks = min(N_BLOCKS, c.periods)
        self.flux = FluxField(self.width, c.cell_size * self.d0)
        self.block_flux = [FluxField(self.width, c.cell_size * self.d0) for _ in range(self.n_blocks)]
        # the unbiased J's fine blocks: 2 × flux_blocks (merged in pairs for Ĵ², whole for the 2B check)
        self.n_fine = min(2 * c.flux_blocks, c.periods)
        self.fine_flux = [FluxField(self.width, c.cell_size * self.d0) for _ in range(self.n_fine)]
        self.fine_missing = False  # resumed from a checkpoint without the fine blocks (see runner.checkpoint)
        self.field_phases = c.field_phases  # phase-resolved fields (0: none), made at the first sample
        self.fields: PhaseFields | None = None
        self.period = 0  # periods completed since shaking began
        self.series: dict[str, list] = {k: [] for k in ("t", "h_cm", "kinetic_energy", "contacts", "z0")}
        self.frames: dict[str, list] = {k: [] for k in ("t", "positions", "velocities", "z0")
                                        + (("angular_velocities",) if c.rotation else ())}
        self.block_sums: list[np.ndarray] = []
        self.map_start: np.ndarray | None = None
        self.map_end: np.ndarray | None = None
        self.prev_flux_pos: np.ndarray | None = None
        self.shake_seconds = 0.0
        self.shake_steps = 0
        self.settle_seconds = 0.0
        self.sim = None  # the engine (vibrobed.engines.base.Engine), once prepared or restored

    # -- preparation ----------------------------------------------------------------
    def prepare(self, prepared_dir: Path | None = None) -> None:
        """Place and settle the bed (the engine's kind does it); with ``prepared_dir``, reuse (or store) the
        settled state of an identical preparation (it does not depend on the vibration)."""
        bed = self.kind.prepare(self.config, self.shaken, self.dt,
                                Path(prepared_dir) if prepared_dir is not None else None, self.progress)
        self.sim = bed.engine
        self.h_cm0 = bed.h_cm0
        self.rest_positions = bed.rest_positions
        self.settled, self.settle_time, self.settle_seconds = bed.settled, bed.settle_time, bed.settle_seconds

    # -- shaking --------------------------------------------------------------------
    def advance_period(self) -> None:
        c = self.config
        sim = self.sim
        p_meas = self.period - c.transient  # index of this period in the measurement (<0: transient)
        if p_meas == 0:
            sim.reset_averages()
            self.map_start = self._flux_positions()
            self.prev_flux_pos = self.map_start
        t0 = time.perf_counter()
        field_every = c.series_per_period // self.field_phases if self.field_phases else 0
        for k in range(c.series_per_period):
            stats = sim.advance(self.chunk)
            if field_every and p_meas >= 0 and (k + 1) % field_every == 0:  # at the end of chunks: the same run
                self._field_sample((k + 1) // field_every % self.field_phases)
            self.series["t"].append(sim.time)
            self.series["h_cm"].append(sim.mean_height())
            self.series["kinetic_energy"].append(sim.kinetic_energy())
            self.series["contacts"].append(stats.contacts)
            self.series["z0"].append(self.shaken.z0(sim.time))
            n_series = len(self.series["t"])
            if c.trajectory_every and n_series % c.trajectory_every == 0:
                self.frames["t"].append(sim.time)
                self.frames["positions"].append(sim.positions)
                self.frames["velocities"].append(sim.velocities)
                self.frames["z0"].append(self.shaken.z0(sim.time))
                if "angular_velocities" in self.frames:
                    self.frames["angular_velocities"].append(sim.angular_velocities)
            if p_meas >= 0 and (k + 1) % self.flux_every == 0:
                new = self._flux_positions()
                self.flux.update(self.prev_flux_pos, new)
                self.block_flux[p_meas * self.n_blocks // c.periods].update(self.prev_flux_pos, new)
                self.fine_flux[p_meas * self.n_fine // c.periods].update(self.prev_flux_pos, new)
                self.prev_flux_pos = new
        self.shake_seconds += time.perf_counter() - t0
        self.shake_steps += self.nper
        self.period += 1
        if p_meas >= 0:
            if p_meas + 1 == c.displacement_periods:
                self.map_end = sim.positions
            if (p_meas + 1) * self.n_blocks // c.periods != p_meas * self.n_blocks // c.periods:
                self.block_sums.append(sim.accumulated())  # cumulative [samples, Σ⟨z⟩, Σ⟨v²⟩]

    def _field_sample(self, phase: int) -> None:
        if self.fields is None:
            top = 2.0 * float(np.max(self.rest_positions[:, 1])) + 6.0 * self.d0
            self.fields = PhaseFields(self.width, top, self.d0, self.field_phases)
        sim = self.sim
        self.fields.update(phase, sim.positions, sim.velocities, 2.0 * sim.radii, sim.masses)

    def _flux_positions(self) -> np.ndarray:
        p = self.sim.positions if self.config.flux_frame == "container" else self.sim.lab_positions()
        return p

    @property
    def total_periods(self) -> int:
        return self.config.transient + self.config.periods

    def done(self) -> bool:
        return self.period >= self.total_periods

    # -- checkpoints ------------------------------------------------------------------
    def checkpoint(self, path: Path) -> None:
        """Write the whole state of the run to ``path`` (atomically): :func:`vibrobed.runner.checkpoint.write`."""
        _checkpoint.write(self, path)

    def restore(self, path: Path) -> None:
        """Continue from the checkpoint at ``path``: :func:`vibrobed.runner.checkpoint.read`."""
        _checkpoint.read(self, path)

    # -- result -----------------------------------------------------------------------
    def result(self) -> Result:
        c = self.config
        a = self.sim.averages()
        h_cm = a["h_cm"]
        v0 = math.sqrt(a["v2"])
        v0_cm = math.sqrt(max(a["v2"] - a["vcm2"], 0.0))
        cum = np.array(self.block_sums).reshape(-1, 3)
        per_block = np.diff(np.vstack([np.zeros(3), cum]), axis=0)
        n_b = per_block.shape[0]
        bh = per_block[:, 1] / per_block[:, 0]
        bv = np.sqrt(per_block[:, 2] / per_block[:, 0])
        sig_b = [detachment_ratio(h, self.h_cm0, self.width, c.n_grains, self.d0, v, c.contact_time) for h, v in zip(bh, bv)]
        j_sums, j_counts = block_sums(self.block_flux, self.flux)
        fine_sums, fine_counts = block_sums(self.fine_flux, self.flux)
        full = j_counts > 0
        scalars = {
            "J": self.flux.J,
            "J_mm": self.flux.J_mm,
            # the jackknife over the blocks of J itself (not the spread of the blocks' own, more biased, J)
            "J_block_sem": jackknife(j_sums[full] / j_counts[full, None, None, None], J_of_blocks, j_counts[full]),
            **estimators(fine_sums, 0 * fine_counts if self.fine_missing else fine_counts),
            "sigma": detachment_ratio(h_cm, self.h_cm0, self.width, c.n_grains, self.d0, v0, c.contact_time),
            "sigma_cm": detachment_ratio(h_cm, self.h_cm0, self.width, c.n_grains, self.d0, v0_cm, c.contact_time),
            "sigma_block_sem": float(np.std(sig_b, ddof=1) / math.sqrt(n_b)) if n_b > 1 else math.nan,
            "h_cm": h_cm,
            "h_cm0": self.h_cm0,
            "h_cm_block_sem": float(np.std(bh, ddof=1) / math.sqrt(n_b)) if n_b > 1 else math.nan,
            "v0": v0,
            "v0_cm": v0_cm,
            "compacted": bool(h_cm < self.h_cm0),
            "settled": bool(self.settled),
            "settle_time": self.settle_time,
            "flux_samples": self.flux.samples,
            "flux_crossings": self.flux.crossings,
        }
        return Result.build(RunRecord(
            config=c, contact=self.contact.summary(c.dt_fraction), scalars=scalars,
            diagnostics=self.sim.diagnostics(), period=self.shaken.period, dt=self.sim.dt,
            steps_per_period=self.nper, steps=self.shake_steps, shake_seconds=self.shake_seconds,
            settle_seconds=self.settle_seconds, flux=self.flux, series=self.series, frames=self.frames,
            block_sums=fine_sums, block_samples=fine_counts, fields=self.fields,
            grain_diameters=2.0 * self.sim.radii, rest_positions=self.rest_positions, map_start=self.map_start,
            map_end=self.map_end, version=__version__,
        ))


def run(
    config: RunConfig,
    *,
    progress: Callable[[str, float, float], None] | None = None,
    run_dir: str | Path | None = None,
    resume: bool = False,
    prepared_dir: str | Path | None = None,
) -> Result:
    """Run the protocol for ``config`` and return its :class:`Result`.

    ``progress(stage, done, total)`` is called after each period ("shake") and during
    settling ("settle"). With ``run_dir`` the run keeps its directory: the config
    (``config.toml``) first, a checkpoint while it runs, the result (``result.nc``,
    ``summary.json``) at the end, when the checkpoint is removed; with ``resume`` the
    run continues from the checkpoint. With ``prepared_dir`` settled beds are shared between
    runs that differ only in vibration or measurement (as the points of a sweep over α); a bed in
    preparation keeps its own checkpoint there, so a preparation stopped part of the way goes on from
    it. Without ``prepared_dir``, a run with ``run_dir`` keeps its bed in ``run_dir/preparation``
    until it has finished.
    """
    t_start = time.perf_counter()
    runner = Runner(config, progress)
    rd = Path(run_dir) if run_dir is not None else None
    if rd is not None:
        rd.mkdir(parents=True, exist_ok=True)
        atomic_write_text(rd / CONFIG_FILE, to_toml(config))
    ckpt = rd / CHECKPOINT if rd is not None else None
    own_bed = rd / OWN_BED_DIR if rd is not None and prepared_dir is None else None
    try:
        if resume and ckpt is not None and ckpt.exists():
            runner.restore(ckpt)
        else:
            runner.prepare(Path(prepared_dir) if prepared_dir is not None else own_bed)
        last_ckpt = time.perf_counter()
        while not runner.done():
            runner.advance_period()
            if progress is not None:
                progress("shake", runner.period, runner.total_periods)
            if ckpt is None or runner.done():
                continue
            k = config.checkpoint_every
            if (k and runner.period % k == 0) or (not k and time.perf_counter() - last_ckpt >= AUTO_CHECKPOINT_SECONDS):
                runner.checkpoint(ckpt)
                last_ckpt = time.perf_counter()
    except EngineError as exc:  # name the likely cause where the pre-run checks can tell
        cause = engine_kind(config.engine).likely_cause(config, exc)
        if cause and len(exc.args) == 1:
            exc.args = (f"{exc.args[0]}; likely cause: {cause}",)
        raise
    result = runner.result()
    result.set_wall_time(time.perf_counter() - t_start)
    if rd is not None:
        result.save(rd)
        ckpt.unlink(missing_ok=True)
        if own_bed is not None:
            shutil.rmtree(own_bed, ignore_errors=True)
    return result
