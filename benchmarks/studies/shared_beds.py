"""The wall-friction runs that started from another μ_w's bed, against their reruns from their own beds.

    python -m benchmarks.studies.shared_beds OLD_DIR NEW_DIR [--sweeps wall-friction,wall-friction-controls,...]

OLD_DIR and NEW_DIR each hold the sweeps' directories (``<name>/sweep.nc``): OLD_DIR as gathered before the
reruns (``git worktree add /tmp/old <rev>``, then ``/tmp/old/docs/paper``), NEW_DIR after them (``docs/paper``).
Until the preparation's key held μ_w, the runs at one (pair model, t_c, seed) shared the bed of whichever μ_w
prepared first (``vibrobed.reproduction.wall_friction.shared_beds``). The runs that did are found in OLD_DIR as
those whose h_cm0 equals another μ_w's bit for bit, and were rerun from beds of their own.

Printed per sweep: for the points (all coordinates but the seed) with at least one such run, the seed means
± s.e. of h_cm0, Ĵ², σ, h_cm and v0 before and after, and z = (after − before)/sqrt(se² + se²) (with 3 seeds
|z| > 2.8 in about 5 % of the points by chance); then claim 3's and claim 5's verdicts per μ_w before and after.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

QUANTITIES = ("h_cm0", "J2_u", "sigma", "h_cm", "v0")


def _stat(v) -> tuple[float, float]:
    v = np.asarray(v, dtype=float)
    v = v[np.isfinite(v)]
    if not v.size:
        return math.nan, math.nan
    return float(v.mean()), float(v.std(ddof=1) / math.sqrt(v.size)) if v.size > 1 else math.nan


def shared_mask(ds) -> np.ndarray:
    """True where a finished run's h_cm0 equals that of another μ_w at the same other coordinates (a shared bed)."""
    h = ds["h_cm0"].where(ds["status"] == "ok").transpose(..., "wall_friction")
    vals = h.values
    mask = np.zeros(vals.shape, dtype=bool)
    for idx in np.ndindex(vals.shape[:-1]):
        row = vals[idx]
        for j, v in enumerate(row):
            if np.isfinite(v) and np.sum(row == v) > 1:
                mask[idx + (j,)] = True
    return h.copy(data=mask).transpose(*ds["h_cm0"].dims).values


def compare(name: str, old, new) -> None:
    import xarray as xr

    from vibrobed.reproduction.wall_friction import verdict_rows

    mask = xr.DataArray(shared_mask(old), dims=old["h_cm0"].dims, coords=old["h_cm0"].coords)
    point_dims = [d for d in old["h_cm0"].dims if d != "seed"]
    points = mask.any("seed")
    n_runs = int(mask.sum())
    print(f"\n## {name}: {n_runs} runs shared a bed with another μ_w (one of each group had prepared it), at "
          f"{int(points.sum())} points")
    zs = {q: [] for q in QUANTITIES}
    rows = []
    for idx in zip(*np.nonzero(points.values), strict=True):
        sel = {d: points[d].values[i] for d, i in zip(point_dims, idx, strict=True)}
        o, n = old.sel(sel), new.sel(sel)
        cells = []
        for q in QUANTITIES:
            mo, so = _stat(o[q].where(o["status"] == "ok").values)
            mn, sn = _stat(n[q].where(n["status"] == "ok").values)
            se = math.hypot(so, sn)
            z = (mn - mo) / se if se > 0 else math.nan
            zs[q].append(z)
            cells.append(f"{mo:.4g} → {mn:.4g} ({z:+.1f})")
        label = ", ".join(f"{d}={v:g}" if isinstance(v, (float, np.floating)) else f"{d}={v}" for d, v in sel.items())
        rows.append(f"  {label}: " + "; ".join(f"{q} {c}" for q, c in zip(QUANTITIES, cells, strict=True)))
    print("  per point, before → after (z):")
    print("\n".join(rows))
    for q in QUANTITIES:
        az = np.abs([z for z in zs[q] if math.isfinite(z)])
        if az.size:
            print(f"  {q:6s} |z| < 2 at {int((az < 2).sum())}/{az.size} points, < 3 at {int((az < 3).sum())}; "
                  f"max |z| {az.max():.2f}; mean z {np.nanmean(zs[q]):+.2f}")
    if "contact_time" in old.dims:
        before, _ = verdict_rows(old)
        after, _ = verdict_rows(new)
        print("  verdicts (claim 3, claim 5) per pair model and μ_w, before → after:")
        for b, a in zip(before, after, strict=True):
            print(f"    {b[0]} μ_w = {b[1]}: {b[2]}, {b[3]} → {a[2]}, {a[3]}")


def main(argv=None) -> None:
    import xarray as xr

    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("old", type=Path)
    p.add_argument("new", type=Path)
    p.add_argument("--sweeps", default="wall-friction,wall-friction-controls,wall-friction-event")
    a = p.parse_args(argv)
    for name in a.sweeps.split(","):
        with xr.open_dataset(a.old / name / "sweep.nc") as old, xr.open_dataset(a.new / name / "sweep.nc") as new:
            compare(name, old.load(), new.load())


if __name__ == "__main__":
    main()
