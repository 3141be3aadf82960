"""Which grains moved: the fractions of grains displaced by more than a threshold over the map window,
by region of the bed (claim 4 of docs/report.md, "The paper's claims"; Fig. 2).

A run with ``displacement_periods`` > 0 stores each grain's position at the start of the map
window (``map_start`` [mm], phase 0) and its displacement over the window (``map_displacement``
[mm], unwrapped). A grain *moved* when ``|displacement|`` > ``threshold`` × d0.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

MOVE_THRESHOLD_D0 = 1.0  # a grain "moves" if displaced by more than this many d0 in the map window
REGIONS = ("all", "lower", "upper", "top", "below_top")


def mobile_fractions(start, displacement, diameter: float, width: float,
                     threshold: float = MOVE_THRESHOLD_D0) -> dict[str, float]:
    """Fractions of grains displaced by more than ``threshold`` × d0, by region of the bed.

    ``start`` and ``displacement``: (N, 2) [mm]; ``diameter`` d0 and ``width`` L of the box [mm].
    Regions (by the grains' heights at the start of the map): ``all``; ``lower`` and
    ``upper`` halves (split at the median height, so each holds half the grains);
    ``top`` = the top layer, i.e. the round(L / d0) highest grains; ``below_top`` = all
    the others.
    """
    start = np.asarray(start, dtype=float)
    disp = np.asarray(displacement, dtype=float)
    moved = np.hypot(disp[:, 0], disp[:, 1]) > threshold * diameter
    order = np.argsort(start[:, 1], kind="stable")
    n = len(order)
    n_top = min(n, max(1, round(width / diameter)))
    lower, upper = order[: n // 2], order[n // 2:]
    top, below = order[n - n_top:], order[: n - n_top]

    def frac(idx):
        return float(moved[idx].mean()) if len(idx) else math.nan

    return {"all": frac(order), "lower": frac(lower), "upper": frac(upper), "top": frac(top), "below_top": frac(below)}


def run_mobile_fractions(run_dir: Path, threshold: float = MOVE_THRESHOLD_D0) -> dict[str, float] | None:
    """:func:`mobile_fractions` of a stored run (None if it holds no displacement map)."""
    from vibrobed.runner.results import Result

    res = Result.load(run_dir)
    ds = res.dataset
    if "map_displacement" not in ds:
        return None
    cfg = res.config
    return mobile_fractions(ds["map_start"].values, ds["map_displacement"].values, cfg.diameter, cfg.box_width, threshold)


def fractions_dataset(source):
    """Per-run mobile fractions of a fig2 sweep (a sweep directory or :class:`~vibrobed.analysis.sweeps.SweepData`):
    a Dataset (grid dims..., seed) with one variable per region of :func:`mobile_fractions` (NaN where a run
    is not finished or has no map), and the map window in ``attrs["displacement_periods"]``."""
    import xarray as xr

    from vibrobed.analysis.sweeps import load

    data = load(source)
    J = data.ds["J"]
    arrays = {k: np.full(J.shape, np.nan) for k in REGIONS}
    for idx in np.ndindex(J.shape):
        one = data.ds.isel(dict(zip(J.dims, idx)))
        if str(one["status"].values) != "ok":
            continue
        f = run_mobile_fractions(data.runs / str(one["run_key"].values))
        if f is not None:
            for k in REGIONS:
                arrays[k][idx] = f[k]
    ds = xr.Dataset({k: (J.dims, v) for k, v in arrays.items()}, coords={d: J[d].values for d in J.dims})
    ds.attrs["displacement_periods"] = data.base.get("displacement_periods", 10)
    return ds
