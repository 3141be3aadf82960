"""The protocol of one run (SPEC §6): prepare, settle, shake, measure.

1. Place N grains without overlap (seeded) and let them settle at rest in the still
   container; then (``compaction_taps`` > 0, default 20) tap the bed for that many
   periods at ``compaction_alpha`` (default 2.5) and let it settle again, so that the
   rest state is reasonably dense (SPEC §7: otherwise shaking compacts the loosely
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
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from vibrobed._version import __version__
from vibrobed.config import OPERATIONAL, RunConfig, keyed, prepare_contact_time, settings_hash, steps_per_period, to_toml
from vibrobed.contact.model import ContactModel
from vibrobed.contact.params import ContactParameters
from vibrobed.container import Container
from vibrobed.engines.soft.preparation import compact, place_grains, settle
from vibrobed.engines.soft.simulation import Simulation
from vibrobed.runner.observables import FluxField, detachment_ratio
from vibrobed.runner.results import Result, atomic_savez, atomic_write_text

CHECKPOINT = "checkpoint.npz"
CONFIG_FILE = "config.toml"
AUTO_CHECKPOINT_SECONDS = 60.0
N_BLOCKS = 6
# the pair list and the contacts' history in a Simulation state: stored with a settled bed whose
# contacts keep history, so that shaking starts from the same springs with or without the cache
LIST_STATE = ("pairs", "pair_ref", "walls", "wall_counts", "pair_hist", "wall_hist")


def contact_parameters(config: RunConfig) -> ContactParameters:
    """The paper's linear constants of ``config`` (whatever its law: the reference (K, D_n) at its (ε, t_c))."""
    return ContactParameters.from_restitution(
        config.restitution, config.contact_time, config.wall_factor, config.tangential_ratio,
        wall_tangential_factor=config.wall_tangential_factor,
    )


def contact_model(config: RunConfig) -> ContactModel:
    """The contact law and options of ``config``."""
    return ContactModel(
        law=config.contact_law, restitution=config.restitution, contact_time=config.contact_time,
        wall_factor=config.wall_factor, tangential_ratio=config.tangential_ratio,
        wall_tangential_factor=config.wall_tangential_factor, reference_velocity=config.reference_velocity, friction=config.friction_coefficient,
        tangential_stiffness_ratio=config.tangential_stiffness_ratio, rotation=config.rotation,
        diameter_spread=config.diameter_spread, clip_normal=config.clip_normal,
    )


def grain_diameters(config: RunConfig) -> np.ndarray | None:
    """Seeded diameters d0 (1 ± w) of a polydisperse bed (None for equal grains).

    Drawn from their own stream of the seed, so the placement of a bed does not depend on w."""
    w = config.diameter_spread
    if w == 0.0:
        return None
    rng = np.random.default_rng([config.seed, 1])
    return config.diameter * rng.uniform(1.0 - w, 1.0 + w, config.n_grains)


PREPARATION_FIELDS = (
    "n_grains", "diameter", "width", "gravity", "restitution", "contact_time", "tangential_ratio", "wall_factor",
    "wall_tangential_factor", "clip_normal", "settle_time", "settle_tolerance", "seed", "integrator", "dt_fraction", "skin",
    "amplitude", "compaction_taps", "compaction_alpha", "contact_law", "reference_velocity", "friction_coefficient",
    "tangential_stiffness_ratio", "rotation", "diameter_spread",
)


def preparation_key(config: RunConfig) -> str:
    """Hash of the settings that determine the settled bed (not the vibration or the measurement)."""
    return settings_hash(keyed({k: getattr(config, k) for k in PREPARATION_FIELDS}))


def _result_settings(settings: dict) -> dict:
    """The settings that determine a run's result (how often to checkpoint and the step cap do not)."""
    return {k: v for k, v in settings.items() if k not in OPERATIONAL}


class Runner:
    """The state of a run in progress; ``run()`` drives it to the end."""

    def __init__(self, config: RunConfig, progress: Callable[[str, float, float], None] | None = None):
        self.config = config
        self.progress = progress
        c = config
        self.contact = contact_model(c)
        self.diameters = grain_diameters(c)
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
        self.sim: Simulation | None = None

    # -- preparation ----------------------------------------------------------------
    def prepare(self, prepared_dir: Path | None = None) -> None:
        """Place and settle the bed; with ``prepared_dir``, reuse (or store) the settled
        state of an identical preparation (it does not depend on the vibration).

        The event engine takes the bed the soft engine settles at
        :func:`~vibrobed.config.prepare_contact_time` (the same preparation, shared with the soft
        runs at that t_c): the rest state of hard disks is the t_c → 0 limit of the soft one. Its
        overlaps (≈ weight/K) are pushed apart and a gap of g t_c²/2 is opened under every grain
        (:func:`~vibrobed.engines.event.simulation.hard_rest_state`); the grains start at rest."""
        c = self.config
        if c.engine == "event":
            self._prepare_event(prepared_dir)
            return
        pos = place_grains(c.n_grains, self.width, self.d0 * (1.0 + c.diameter_spread), c.seed)
        sim = self._simulation(pos, Container(self.width), c.contact_time / c.dt_fraction)
        t0 = time.perf_counter()
        cache = Path(prepared_dir) / f"{preparation_key(c)}.npz" if prepared_dir is not None else None
        if cache is not None and cache.exists():
            with np.load(cache, allow_pickle=False) as z:
                state = {"g": z["g"], "step": int(z["step"]), "dt": float(z["dt"]), "obs": np.zeros(4)}
                if "pair_hist" in z.files:  # the contacts' history (friction springs) of the settled bed
                    state.update({k: z[k] for k in LIST_STATE})
                sim.set_state(state)
                self.settled, self.settle_time = bool(z["settled"]), float(z["settle_time"])
        else:
            cb = None if self.progress is None else (lambda t, tmax: self.progress("settle", t, tmax))
            self.settled, self.settle_time = settle(sim, max_time=c.settle_time, tolerance=c.settle_tolerance, progress=cb)
            if c.compaction_taps:
                tap = Container.from_alpha(self.width, c.amplitude, c.compaction_alpha, c.gravity)
                t_tap = compact(sim, tap, c.compaction_taps)
                sim.set_container(Container(self.width), step=0)
                settled, t_again = settle(sim, max_time=c.settle_time, tolerance=c.settle_tolerance, progress=cb)
                self.settled = self.settled and settled
                self.settle_time += t_tap + t_again
            if cache is not None:
                st = sim.get_state()
                arrays = {"g": st["g"], "step": np.int64(st["step"]), "dt": np.float64(st["dt"]),
                          "settled": np.bool_(self.settled), "settle_time": np.float64(self.settle_time)}
                if sim.has_history:  # carried into the shaking phase by grain pair, as without the cache
                    arrays.update({k: st[k] for k in LIST_STATE})
                atomic_savez(cache, arrays)
        self.settle_seconds = time.perf_counter() - t0
        self.h_cm0 = sim.mean_height()
        self.rest_positions = sim.positions
        sim.set_dt(self.dt)
        sim.set_container(self.shaken, step=0)
        sim.reset_averages()
        self.sim = sim

    def _prepare_event(self, prepared_dir: Path | None) -> None:
        from vibrobed.engines.event.preparation import hard_rest_state

        c = self.config
        soft = Runner(c.replace(engine="soft", contact_time=prepare_contact_time(c)), self.progress)
        soft.prepare(prepared_dir)
        self.settled, self.settle_time, self.settle_seconds = soft.settled, soft.settle_time, soft.settle_seconds
        core = self.d0 * (1.0 - c.event_core_slack)
        pos = hard_rest_state(soft.sim.positions, core, self.width, 0.5 * c.gravity * c.contact_time**2)
        self.h_cm0 = float(np.mean(pos[:, 1]))
        self.rest_positions = pos
        self.sim = self._simulation(pos, self.shaken, self.dt)
        self.sim.reset_averages()

    def _simulation(self, positions, container: Container, dt: float):
        c = self.config
        if c.engine == "event":
            from vibrobed.engines.event.simulation import EventSimulation

            return EventSimulation(
                positions, rules=contact_parameters(c), container=container, dt=dt,
                diameter=self.d0 * (1.0 - c.event_core_slack),
                gravity=c.gravity, tc_time=c.contact_time if c.event_tc_time is None else c.event_tc_time,
                samples_per_period=c.event_samples_per_period,
                max_events_per_period=c.event_cap_per_period, resting=c.event_resting,
            )
        return Simulation(
            positions, contact=self.contact, container=container, dt=dt, diameter=self.d0, gravity=c.gravity,
            diameters=self.diameters, integrator=c.integrator, skin=c.skin * self.d0,
        )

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
        for k in range(c.series_per_period):
            stats = sim.advance(self.chunk)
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
                self.prev_flux_pos = new
        self.shake_seconds += time.perf_counter() - t0
        self.shake_steps += self.nper
        self.period += 1
        if p_meas >= 0:
            if p_meas + 1 == c.displacement_periods:
                self.map_end = sim.positions
            if (p_meas + 1) * self.n_blocks // c.periods != p_meas * self.n_blocks // c.periods:
                self.block_sums.append(sim.accumulated())  # cumulative [samples, Σ⟨z⟩, Σ⟨v²⟩]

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
        s = self.sim.get_state()
        if self.config.engine == "event":
            arrays = {k: np.asarray(v) for k, v in s.items() if k.startswith("ev_")}
            arrays.update(step=np.int64(s["step"]), dt=np.float64(s["dt"]), obs=s["obs"])
        else:
            arrays = {
                "g": s["g"], "step": np.int64(s["step"]), "dt": np.float64(s["dt"]), "obs": s["obs"],
                "pairs": s["pairs"], "pair_ref": s["pair_ref"], "walls": s["walls"], "wall_counts": s["wall_counts"],
                "list_stale": np.int64(s["list_stale"]), "pair_hist": s["pair_hist"], "wall_hist": s["wall_hist"],
            }
        arrays.update({
            "period": np.int64(self.period), "h_cm0": np.float64(self.h_cm0),
            "settled": np.bool_(self.settled), "settle_time": np.float64(self.settle_time),
            "rest_positions": self.rest_positions,
            "block_sums": np.array(self.block_sums).reshape(-1, 3),
            "shake_seconds": np.float64(self.shake_seconds), "shake_steps": np.int64(self.shake_steps),
            "settle_seconds": np.float64(self.settle_seconds), "config": np.str_(self.config.to_json()),
        })
        for name, ff in [("flux", self.flux)] + [(f"block{i}", b) for i, b in enumerate(self.block_flux)]:
            st = ff.state()
            arrays[f"{name}_sum"] = st["sum"]
            arrays[f"{name}_sum_mm"] = st["sum_mm"]
            arrays[f"{name}_n"] = np.array([st["samples"], st["crossings"]], dtype=np.int64)
        for k, v in self.series.items():
            arrays[f"series_{k}"] = np.array(v, dtype=np.float64)
        if self.frames["t"]:
            for k, v in self.frames.items():
                arrays[f"frames_{k}"] = np.array(v, dtype=np.float64)
        for name in ("map_start", "map_end", "prev_flux_pos"):
            v = getattr(self, name)
            if v is not None:
                arrays[name] = v
        atomic_savez(path, arrays)

    def restore(self, path: Path) -> None:
        with np.load(path, allow_pickle=False) as z:
            d = {k: z[k] for k in z.files}
        # compared as run keys compare them: a setting added later and left at its default is absent from
        # checkpoints written before it existed, and means the same
        if keyed(_result_settings(json.loads(str(d["config"])))) != keyed(_result_settings(self.config.to_dict())):
            raise ValueError(f"{path} belongs to another config")
        sim = self._simulation(d["rest_positions"], self.shaken, float(d["dt"]))
        state = {"g": d.get("g"), "step": int(d["step"]), "dt": float(d["dt"]), "obs": d["obs"]}
        state.update({k: v for k, v in d.items() if k.startswith("ev_")})
        if "pairs" in d:  # checkpoints of vibrobed < 0.2 have no pair list: it is rebuilt
            state.update(pairs=d["pairs"], pair_ref=d["pair_ref"], walls=d["walls"],
                         wall_counts=d["wall_counts"], list_stale=int(d["list_stale"]))
        if "pair_hist" in d:
            state.update(pair_hist=d["pair_hist"], wall_hist=d["wall_hist"])
        sim.set_state(state)
        self.sim = sim
        self.period = int(d["period"])
        self.h_cm0 = float(d["h_cm0"])
        self.settled = bool(d["settled"])
        self.settle_time = float(d["settle_time"])
        self.rest_positions = d["rest_positions"]
        self.block_sums = list(d["block_sums"])
        self.shake_seconds = float(d["shake_seconds"])
        self.shake_steps = int(d["shake_steps"])
        self.settle_seconds = float(d["settle_seconds"])
        for name, ff in [("flux", self.flux)] + [(f"block{i}", b) for i, b in enumerate(self.block_flux)]:
            n = d[f"{name}_n"]
            ff.set_state({"sum": d[f"{name}_sum"], "sum_mm": d[f"{name}_sum_mm"], "samples": n[0], "crossings": n[1]})
        self.series = {k: list(d[f"series_{k}"]) for k in self.series}
        self.series["contacts"] = [int(v) for v in self.series["contacts"]]
        if "frames_t" in d:
            self.frames = {k: list(d[f"frames_{k}"]) for k in self.frames}
        for name in ("map_start", "map_end", "prev_flux_pos"):
            setattr(self, name, d.get(name))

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
        j_blocks = [b.J for b in self.block_flux if b.samples]
        scalars = {
            "J": self.flux.J,
            "J_mm": self.flux.J_mm,
            "J_block_sem": float(np.std(j_blocks, ddof=1) / math.sqrt(len(j_blocks))) if len(j_blocks) > 1 else math.nan,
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
        return Result.build(
            config=c, contact=self.contact, scalars=scalars, runner=self, version=__version__,
        )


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
    runs that differ only in vibration or measurement (as the points of a sweep over α).
    """
    t_start = time.perf_counter()
    runner = Runner(config, progress)
    rd = Path(run_dir) if run_dir is not None else None
    if rd is not None:
        rd.mkdir(parents=True, exist_ok=True)
        atomic_write_text(rd / CONFIG_FILE, to_toml(config))
    ckpt = rd / CHECKPOINT if rd is not None else None
    if resume and ckpt is not None and ckpt.exists():
        runner.restore(ckpt)
    else:
        runner.prepare(Path(prepared_dir) if prepared_dir is not None else None)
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
    result = runner.result()
    result.set_wall_time(time.perf_counter() - t_start)
    if rd is not None:
        result.save(rd)
        ckpt.unlink(missing_ok=True)
    return result
