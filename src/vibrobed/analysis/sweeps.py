"""Sweep data as the figures and the report read it: a sweep directory loaded with its spec and runs,
the paper's t_c grid, Fig. 1 merged with its bisection points, and the flux field averaged over runs.

A sweep directory (:mod:`vibrobed.study.sweep`) holds ``sweep.json`` (the spec), ``sweep.nc``
(one value per grid point and seed) and points at its runs directory; every function here reads
those files and computes nothing that a run has not stored.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from vibrobed.analysis.stats import seed_stats

REFINE = "fig1-refine"  # the sweep of the bisection points near the onsets of Fig. 1 (directory and name)


@dataclass
class SweepData:
    """A loaded sweep: dataset, spec (if known), runs directory (if known)."""

    ds: Any
    spec: Any = None
    runs: Path | None = None
    directory: Path | None = None

    @property
    def base(self) -> dict[str, Any]:
        """The full config of the sweep's base (grid fields at their defaults)."""
        return json.loads(self.ds.attrs.get("base_config", "{}"))

    @property
    def grid_dims(self) -> list[str]:
        """The swept fields (the dims of ``J`` other than ``seed``)."""
        return [d for d in self.ds["J"].dims if d != "seed"]

    @property
    def n_seeds(self) -> int:
        """The number of seeds of the sweep."""
        return int(self.ds.sizes.get("seed", 1))

    def run_dirs(self, **point) -> list[tuple[int, Path]]:
        """(seed, run directory) of the finished runs at ``point`` (a value per grid dim)."""
        if self.runs is None:
            raise ValueError("this figure needs the runs: pass the sweep directory, not a dataset")
        sel = self.ds.sel(point)
        out = []
        for s in sel["seed"].values:
            one = sel.sel(seed=s)
            if str(one["status"].values) == "ok":
                out.append((int(s), self.runs / str(one["run_key"].values)))
        return out


def load(source) -> SweepData:
    """A sweep directory (str/Path), a :class:`SweepData`, or an xarray Dataset."""
    if isinstance(source, SweepData):
        return source
    if isinstance(source, str | Path):
        from vibrobed.study.sweep import load_spec, load_sweep, runs_dir_of

        d = Path(source)
        return SweepData(load_sweep(d), load_spec(d), runs_dir_of(d), d)
    return SweepData(source)


def sweep_or_none(out: str | Path, name: str):
    """The gathered sweep ``out/name`` (its ``sweep.nc``), or None where it has not been gathered."""
    from vibrobed.study.sweep import load_sweep

    out = Path(out)
    return load_sweep(out / name) if (out / name / "sweep.nc").exists() else None


def paper_grid(ds):
    """``ds`` without the realistic t_c (0.001 cs) that the full Fig. 1 and Fig. 4 sweeps add to the paper's
    grid: the claims' rules were written for the paper's t_c (claim 2's smallest t_c is the paper's 0.00316 cs),
    so they are judged on those alone; the report's section on the realistic t_c reports the added point."""
    from vibrobed.study.experiments import REALISTIC_TC

    if ds is None or "contact_time" not in ds.dims:
        return ds
    keep = [t for t in ds["contact_time"].values.tolist() if not math.isclose(t, REALISTIC_TC)]
    return ds.sel(contact_time=keep) if 0 < len(keep) < ds.sizes["contact_time"] else ds


def at_contact_time(ds, tc: float):
    """``ds`` at the contact time that matches ``tc`` (``math.isclose``; None if none does)."""
    hit = [t for t in ds["contact_time"].values.tolist() if math.isclose(t, tc)]
    return ds.sel(contact_time=hit[0]) if hit else None


def unfinished(ds) -> str:
    """'' when every run of ``ds`` that was asked for has finished (ok or failed), else 'k of n runs finished'."""
    st = ds["status"].values.ravel().tolist()
    asked = [x for x in st if x != "not asked"]
    done = sum(x in ("ok", "failed") for x in asked)
    return "" if done == len(asked) else f"{done} of {len(asked)} runs finished"


def has_unbiased(ds) -> bool:
    """Whether a sweep's runs hold the unbiased Ĵ² (``J2_u``; vibrobed 0.3.0's runs do not)."""
    return ds is not None and "J2_u" in ds and bool(np.isfinite(ds["J2_u"].values).any())


def merged_fig1(out: str | Path):
    """The fig1 sweep of ``out`` with the bisection points of ``fig1-refine`` merged along α (NaN where not run)."""
    import xarray as xr

    from vibrobed.study.sweep import load_sweep

    out = Path(out)
    ds = load_sweep(out / "fig1")
    if not (out / REFINE / "sweep.nc").exists():
        return ds
    ref = load_sweep(out / REFINE)
    keep = [v for v in ("J", "J2_u", "sigma", "status") if v in ds and v in ref]
    return xr.merge([ds[keep], ref[keep]], join="outer", compat="no_conflicts")


def mean_field(run_dirs: list[Path]):
    """The flux field J̃ (Eq. 7) [cells/sample] averaged over runs (cells a run never reached count as zero)."""
    import xarray as xr

    from vibrobed.runner.results import Result

    fields = [Result.load(d).dataset["flux"] for d in run_dirs]
    if not fields:
        return None
    stacked = xr.concat(fields, dim="run", join="outer", fill_value=0.0)
    return stacked.mean("run")


def unbiased_table(ds):
    """The unbiased convection of a sweep per grid point: the seed mean of Ĵ² (``J2_u``) with its standard
    error from the seed spread, J_u of that mean (sign(Ĵ²) sqrt(‖Ĵ²‖), in J's units), the roll amplitude's seed
    mean and error, and the paper's J beside them (docs/model.md, "Observables"). Average Ĵ², never J_u: the
    mean of Ĵ² is unbiased, the mean of its square root is not."""
    from vibrobed.runner.convection import signed_sqrt

    frame = summary_table(ds, ("J", "J2_u", "roll"))
    frame.insert(4, "J_u", [signed_sqrt(v) for v in frame["J2_u"]])
    return frame


def summary_table(ds, variables=("J", "sigma", "h_cm", "v0")):
    """Mean and standard error over seeds per grid point of a sweep dataset, as a pandas DataFrame.

    One row per grid point (indexed by the swept fields), columns ``<var>`` and ``<var>_se``
    for each of ``variables`` (:func:`vibrobed.analysis.stats.seed_stats`: failed or missing runs left
    out), and ``ok`` / ``failed`` / ``missing``, the number of seeds of each status. A sweep
    dataset is a plain xarray Dataset (Jupyter shows xarray's own view); a DataFrame shows
    itself as a table.
    """
    import pandas as pd

    columns = {}
    for var in variables:
        mean, se, _ = seed_stats(ds[var])
        columns[var], columns[f"{var}_se"] = mean, se
    for state in ("ok", "failed", "missing"):
        columns[state] = (ds["status"] == state).sum("seed")
    grid = [d for d in ds["J"].dims if d != "seed"]
    if not grid:
        return pd.DataFrame({k: [float(v.values)] for k, v in columns.items()})
    frame = pd.DataFrame({k: v.transpose(*grid).values.ravel() for k, v in columns.items()},
                         index=pd.MultiIndex.from_product([ds[d].values for d in grid], names=grid))
    return frame.astype({s: int for s in ("ok", "failed", "missing")})
