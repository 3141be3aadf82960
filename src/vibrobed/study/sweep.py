"""Sweeps: grids of configs → runs on an executor → one tidy dataset.

A sweep is a base config, a grid (each swept field over a list of values) and a list
of seeds; the points are the Cartesian product. Each point runs in its own directory
``DIR/runs/<key>/`` (``key`` = hash of the full config), written exactly as
``vibrobed run --out`` writes it, so a re-run skips finished points and an
interrupted sweep resumes. A point that fails is recorded in ``error.json`` there
and does not stop the sweep.

Executors (one code path): a local process pool (default), a Dask LocalCluster
(``scheduler="local"``) or a Dask distributed scheduler at an address; all are used
through the ``concurrent.futures.Executor`` interface.

Results are gathered into ``DIR/sweep.nc`` (an xarray Dataset with one dimension per
swept field plus ``seed``) and ``DIR/sweep.csv`` (one row per run).
"""

from __future__ import annotations

import contextlib
import itertools
import json
import math
import os
from collections.abc import Callable, Iterator
from concurrent.futures import Executor, ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from vibrobed.config import FIELDS, ConfigError, RunConfig, from_mapping
from vibrobed.runner.results import SUMMARY_FILE, atomic_write_text, is_finished, refresh_unbiased

SWEEP_FILE = "sweep.json"
ERROR_FILE = "error.json"
LOCK_FILE = ".lock"  # held while a point runs (run_lock)
NOT_ASKED = "not asked"  # the status of a seed that a point's spec does not ask for (see SweepSpec.extra_seeds)
PREPARED_DIR = "_prepared"  # settled beds shared by the runs of a runs directory
NUMERIC_KEYS = (
    "J", "J_mm", "J_block_sem", "J2_u", "J_u", "J2_u_p", "J2_u_sem", "J2_u_2B", "J2_u_gap", "roll", "roll_sem",
    "sigma", "sigma_cm", "sigma_block_sem", "h_cm", "h_cm0", "h_cm_block_sem",
    "v0", "v0_cm", "steps", "steps_per_s", "wall_time_s", "t_c_wall", "eps_wall", "t_c_side_wall", "eps_side_wall",
    "omega", "dt", "events", "events_per_s", "tc_elastic_fraction", "rest_fraction",  # the last four: event engine
)


@dataclass(frozen=True)
class SweepSpec:
    """What to run: ``base`` settings, ``grid`` {field: [values]}, and ``seeds``.

    ``variants`` (optional): named bundles of settings {label: {field: value}}, a first
    dimension ``variant`` of the sweep, for combinations that are not a product of fields
    (the contact models of the experiment ``models``).

    ``extra_seeds`` (optional): more seeds at some points only, {:func:`point_label` of the
    point's coordinates: [seeds]}; the settled reproduction adds seeds where an undecided
    claim needs them. The dataset's ``seed`` axis is the union; a seed a point was never
    asked for has the status ``not asked``.
    """

    name: str
    base: dict[str, Any] = field(default_factory=dict)
    grid: dict[str, list] = field(default_factory=dict)
    seeds: tuple[int, ...] = (0, 1, 2)
    figure: str = ""  # which figure ``vibrobed plot`` draws from it
    variants: dict[str, dict[str, Any]] = field(default_factory=dict)
    extra_seeds: dict[str, list[int]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        bundled = [k for v in self.variants.values() for k in v]
        for k in list(self.base) + list(self.grid) + bundled:
            if k not in FIELDS or k == "seed":
                raise ConfigError(f"{k}: unknown or not sweepable setting in sweep {self.name!r}")
        for k, v in self.grid.items():
            if not isinstance(v, list | tuple) or len(v) == 0:
                raise ConfigError(f"{k}: a grid entry must be a non-empty list of values")
        if not self.seeds and not self.extra_seeds:
            raise ConfigError("seeds: a sweep needs at least one seed")
        for s in (*self.seeds, *(s for v in self.extra_seeds.values() for s in v)):
            if not isinstance(s, int) or isinstance(s, bool) or s < 0:
                raise ConfigError(f"seeds: expected integers >= 0, got {s!r}")

    @property
    def dims(self) -> list[str]:
        """The dimensions of the sweep dataset: ``variant`` (if any), the swept fields in grid order, ``seed``."""
        return (["variant"] if self.variants else []) + list(self.grid) + ["seed"]

    def axis(self, dim: str) -> list:
        """The coordinate values along ``dim``."""
        if dim == "seed":
            return sorted({*self.seeds, *(s for v in self.extra_seeds.values() for s in v)})
        if dim == "variant":
            return list(self.variants)
        return list(self.grid[dim])

    def points(self) -> Iterator[tuple[dict[str, Any], RunConfig]]:
        """(coordinates, config) for every point of the grid × its seeds (a bad point raises ConfigError)."""
        for point in self.grid_points():
            for seed in self.seeds_at(point):
                yield self._point({**point, "seed": seed})

    def grid_points(self) -> list[dict[str, Any]]:
        """The grid points (coordinates without the seed), in the order of :meth:`points`."""
        names = self.dims[:-1]
        return [dict(zip(names, v)) for v in itertools.product(*(self.axis(n) for n in names))]

    def seeds_at(self, point: dict[str, Any]) -> list[int]:
        """The seeds asked for at one grid point: ``seeds``, then its ``extra_seeds``."""
        return [*self.seeds, *(s for s in self.extra_seeds.get(point_label(point), []) if s not in self.seeds)]

    def _point(self, coords: dict[str, Any]) -> tuple[dict[str, Any], RunConfig]:
        settings = {k: v for k, v in coords.items() if k != "variant"}
        if "variant" in coords:
            settings = {**self.variants[coords["variant"]], **settings}
        try:
            config = from_mapping({**self.base, **settings})
        except ConfigError as exc:  # the field first, then which point
            raise ConfigError(f"{exc} (sweep {self.name!r}, point {coords})") from None
        return coords, config

    def to_dict(self) -> dict[str, Any]:
        """The spec as a JSON-able dict (as stored in ``sweep.json``)."""
        d = {"name": self.name, "base": self.base, "grid": self.grid, "seeds": list(self.seeds), "figure": self.figure}
        if self.variants:
            d["variants"] = self.variants
        if self.extra_seeds:
            d["extra_seeds"] = self.extra_seeds
        return d


def point_label(coords: dict[str, Any]) -> str:
    """The key of a grid point (its coordinates without the seed) in :attr:`SweepSpec.extra_seeds`."""
    return json.dumps({k: v for k, v in sorted(coords.items()) if k != "seed"}, sort_keys=True)


def _expand(name: str, v) -> list:
    """A grid entry: a list, or a table {range = [start, stop, num]} / {log_range = [...]}."""
    if isinstance(v, list):
        return v
    if isinstance(v, dict) and len(v) == 1:
        (kind, args), = v.items()
        if kind in ("range", "log_range") and isinstance(args, list) and len(args) == 3:
            a, b, n = args
            if not (isinstance(n, int) and n >= 1):
                raise ConfigError(f"{name}: {kind} needs [start, stop, number >= 1]")
            vals = np.geomspace(a, b, n) if kind == "log_range" else np.linspace(a, b, n)
            return [float(x) for x in vals]
    raise ConfigError(f"{name}: a grid entry is a list, {{range = [a, b, n]}} or {{log_range = [a, b, n]}}")


def read_grid_file(path: str | Path) -> SweepSpec:
    """A sweep from TOML: ``[base]`` settings, ``[grid]`` swept values, ``seeds = [...]``."""
    from vibrobed.config import load_toml

    data = load_toml(path)
    unknown = set(data) - {"base", "grid", "seeds", "figure", "name"}
    if unknown:
        raise ConfigError(f"{sorted(unknown)[0]}: unknown sweep-file key (known: base, grid, seeds, figure, name)")
    grid = {k: _expand(k, v) for k, v in data.get("grid", {}).items()}
    seeds = data.get("seeds", [0, 1, 2])
    if not isinstance(seeds, list):
        raise ConfigError("seeds: expected a list of integers")
    return SweepSpec(name=data.get("name", Path(path).stem), base=data.get("base", {}), grid=grid,
                     seeds=tuple(seeds), figure=data.get("figure", ""))


# -- running --------------------------------------------------------------------------
def run_point(config_json: str, run_dir: str) -> dict[str, Any]:
    """Run one point into ``run_dir`` (top level, so process pools and Dask can ship it).

    Returns the summary, or {"error": message} after writing ``error.json``. Two sweeps may share one runs
    directory: the point is run under an exclusive lock on ``run_dir/.lock``, so a process that comes to a
    point another one is running waits for it, and a run finished by another process since the point was
    queued is read, not run again.
    """
    from vibrobed.runner.protocol import run

    d = Path(run_dir)
    with run_lock(d):
        if is_finished(d):
            return json.loads((d / SUMMARY_FILE).read_text())
        config = from_mapping(json.loads(config_json))
        (d / ERROR_FILE).unlink(missing_ok=True)
        try:
            return run(config, run_dir=d, resume=True, prepared_dir=d.parent / PREPARED_DIR).summary
        except Exception as exc:  # a failed point is recorded, not fatal to the sweep
            msg = f"{type(exc).__name__}: {exc}"
            atomic_write_text(d / ERROR_FILE, json.dumps({"error": msg}) + "\n")
            return {"error": msg}


@contextlib.contextmanager
def run_lock(run_dir: Path) -> Iterator[None]:
    """Hold an exclusive lock on ``run_dir/.lock`` (created with the directory), waiting while another process
    holds it. The operating system releases it when its holder ends, killed or not, so a crash leaves no stale
    lock. An advisory ``flock``: POSIX only; where ``fcntl`` is missing (Windows) the point runs unlocked."""
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not POSIX
        yield
        return
    run_dir.mkdir(parents=True, exist_ok=True)
    with open(run_dir / LOCK_FILE, "a") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)


@contextlib.contextmanager
def executor_for(scheduler: str | None, workers: int | None = None) -> Iterator[Executor]:
    """A local process pool (``None``), a Dask LocalCluster (``"local"``) or a Dask scheduler address."""
    if scheduler is None:
        with ProcessPoolExecutor(max_workers=workers or os.cpu_count() or 1) as ex:
            yield ex
        return
    from distributed import Client, LocalCluster

    if scheduler == "local":
        cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1, processes=True)
        client = Client(cluster)
        print(f"dask dashboard: {client.dashboard_link}")
    else:
        cluster = None
        client = Client(scheduler)
    try:
        yield client.get_executor(pure=False)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def run_dir_for(runs: Path, config: RunConfig) -> Path:
    """The directory of one point: ``runs/<hash of the full config>``."""
    return Path(runs) / config.key()


def runs_dir_of(out: Path) -> Path:
    """Where a sweep directory keeps its runs (``sweep.json`` may point elsewhere)."""
    p = Path(out) / SWEEP_FILE
    if p.exists():
        rd = json.loads(p.read_text()).get("runs_dir")
        if rd:
            return (Path(out) / rd).resolve()
    return Path(out) / "runs"


def run_configs(
    configs: list[RunConfig],
    runs: Path,
    *,
    scheduler: str | None = None,
    workers: int | None = None,
    progress: bool = True,
    on_point: Callable[[RunConfig, dict], None] | None = None,
    desc: str = "runs",
) -> int:
    """Run every unfinished config (duplicates once) into ``runs/<key>/`` on one executor.

    The longest runs go first, so the pool does not end on one straggler. Returns the
    number of runs computed.
    """
    unique = {c.key(): c for c in configs}
    todo = [c for c in unique.values() if not is_finished(run_dir_for(runs, c))]
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(unique), initial=len(unique) - len(todo), unit="run", desc=desc)
    if todo:
        todo.sort(key=lambda c: -_cost(c))
        with executor_for(scheduler, workers) as ex:
            futures = {ex.submit(run_point, c.to_json(), str(run_dir_for(runs, c))): c for c in todo}
            for fut in as_completed(futures):
                summary = fut.result()
                if on_point is not None:
                    on_point(futures[fut], summary)
                if bar is not None:
                    bar.update(1)
    if bar is not None:
        bar.close()
    return len(todo)


def write_spec(spec: SweepSpec, out: Path, runs: Path) -> None:
    """Write ``out/sweep.json``: the spec and where its runs live (relative to ``out``)."""
    out.mkdir(parents=True, exist_ok=True)
    meta = {**spec.to_dict(), "runs_dir": os.path.relpath(runs, out)}
    atomic_write_text(out / SWEEP_FILE, json.dumps(meta, indent=2) + "\n")


def run_sweep(
    spec: SweepSpec,
    out: str | Path,
    *,
    scheduler: str | None = None,
    workers: int | None = None,
    progress: bool = True,
    on_point: Callable[[dict, dict], None] | None = None,
    runs_dir: str | Path | None = None,
):
    """Run every unfinished point of ``spec`` into ``out`` and gather ``sweep.nc``/``sweep.csv``.

    Runs live in ``runs_dir`` (default ``out/runs``); sweeps that share it share the
    runs of identical configs. ``on_point(coords, summary)`` is called as each point
    finishes. Returns the gathered dataset; failed points are listed in
    ``ds.attrs['failed']``.
    """
    out = Path(out)
    runs = Path(runs_dir) if runs_dir is not None else out / "runs"
    points = list(spec.points())  # every point is checked before anything is written or run
    write_spec(spec, out, runs)
    coords_of = {cfg.key(): c for c, cfg in points}
    cb = None if on_point is None else (lambda cfg, summary: on_point(coords_of[cfg.key()], summary))
    run_configs([cfg for _, cfg in points], runs, scheduler=scheduler, workers=workers, progress=progress,
                on_point=cb, desc=spec.name)
    return gather(out, spec)


def _cost(config: RunConfig) -> float:
    """Relative cost of a run: steps × grains."""
    period = 2 * math.pi / config.omega
    return config.n_grains * (config.periods + config.transient) * period * config.dt_fraction / config.contact_time


def gather(out: str | Path, spec: SweepSpec | None = None):
    """Collect the finished runs of a sweep directory into ``sweep.nc`` and ``sweep.csv``.

    The dataset's attributes also record the sweep's cost: ``core_hours`` (the finished runs'
    wall times, each distinct run once, one core each) and ``preparation_share`` (the part of
    it spent settling and tapping beds; runs that reuse a settled bed spend next to none).
    """
    import xarray as xr

    out = Path(out)
    if spec is None:
        spec = load_spec(out)
    runs = runs_dir_of(out)
    shape = [len(spec.axis(d)) for d in spec.dims]
    data = {k: np.full(shape, np.nan) for k in NUMERIC_KEYS}
    keys = np.full(shape, "", dtype=object)
    status = np.full(shape, NOT_ASKED, dtype=object)
    index = {d: {v: i for i, v in enumerate(spec.axis(d))} for d in spec.dims}
    failed = []
    cost: dict[str, tuple[float, float]] = {}  # run key -> (wall time, of which preparation) [s], each run once
    for coords, cfg in spec.points():
        idx = tuple(index[d][coords[d]] for d in spec.dims)
        rd = run_dir_for(runs, cfg)
        keys[idx] = cfg.key()
        status[idx] = "missing"
        if is_finished(rd):
            refresh_unbiased(rd)  # a run of an older Ĵ²: recomputed from its block fields
            s = json.loads((rd / SUMMARY_FILE).read_text())
            for k in NUMERIC_KEYS:
                v = s.get(k)
                data[k][idx] = np.nan if v is None or isinstance(v, str) else v
            status[idx] = "ok"
            wall, prep = s.get("wall_time_s"), s.get("settle_wall_s")
            if isinstance(wall, int | float) and isinstance(prep, int | float):
                cost[cfg.key()] = (float(wall), float(prep))
        elif (rd / ERROR_FILE).exists():
            status[idx] = "failed"
            failed.append(f"{coords}: {json.loads((rd / ERROR_FILE).read_text())['error']}")
    coords = {d: spec.axis(d) for d in spec.dims}
    ds = xr.Dataset({k: (spec.dims, v) for k, v in data.items()}, coords=coords)
    ds["run_key"] = (spec.dims, keys.astype(str))
    ds["status"] = (spec.dims, status.astype(str))
    from vibrobed._version import __version__

    wall = sum(w for w, _ in cost.values())
    ds.attrs.update(core_hours=wall / 3600.0, preparation_share=sum(p for _, p in cost.values()) / wall if wall > 0 else 0.0,
                    runs_timed=len(cost))
    ds.attrs.update(sweep=json.dumps(spec.to_dict()), version=__version__, failed=json.dumps(failed),
                    base_config=RunConfig().replace(**spec.base).to_json() if spec.base else RunConfig().to_json())
    from vibrobed.runner.results import atomic_to_netcdf

    atomic_to_netcdf(ds, out / "sweep.nc")
    df = ds.to_dataframe().reset_index()
    atomic_write_text(out / "sweep.csv", df.to_csv(index=False))
    return ds


def load_spec(out: str | Path) -> SweepSpec:
    """The :class:`SweepSpec` stored in a sweep directory's ``sweep.json``."""
    p = Path(out) / SWEEP_FILE
    if not p.exists():
        raise FileNotFoundError(f"{out} holds no sweep ({SWEEP_FILE} missing)")
    d = json.loads(p.read_text())
    return SweepSpec(name=d["name"], base=d["base"], grid=d["grid"], seeds=tuple(d["seeds"]), figure=d.get("figure", ""),
                     variants=d.get("variants", {}), extra_seeds=d.get("extra_seeds", {}))


def load_sweep(out: str | Path):
    """The gathered dataset ``out/sweep.nc``, loaded into memory (xarray Dataset)."""
    import xarray as xr

    with xr.open_dataset(Path(out) / "sweep.nc", engine="netcdf4") as ds:
        return ds.load()


def __getattr__(name: str):
    """``summary_table`` lived here in vibrobed 0.2; it is analysis: :func:`vibrobed.analysis.sweeps.summary_table`."""
    if name == "summary_table":
        import importlib
        import warnings

        warnings.warn("vibrobed.study.sweep.summary_table moved to vibrobed.analysis.sweeps.summary_table in vibrobed 0.3",
                      DeprecationWarning, stacklevel=2)
        return importlib.import_module("vibrobed.analysis.sweeps").summary_table
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
