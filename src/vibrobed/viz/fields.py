"""The phase-resolved fields of a run (:mod:`vibrobed.runner.fields`): packing fraction and granular
temperature against height and phase (averaged across the box), and the mean flow over the period."""

from __future__ import annotations

import json

import numpy as np

from vibrobed.viz.common import axes_or_new


def _num(v) -> str:
    return "n/a" if v is None else f"{v:.3g}"


def _across(ds, name: str, weight=None) -> np.ndarray:
    """(phase, z) average across the box of field ``name`` (weighted by ``weight``, e.g. the density)."""
    v = ds[name].values
    if weight is None:
        return np.nanmean(v, axis=2)
    w = np.nan_to_num(weight)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.nansum(np.nan_to_num(v) * w, axis=2) / w.sum(axis=2)


def plot_fields(ds, axes=None):
    """Three panels: φ(phase, z) and T(phase, z) averaged across the box (T weighted by the packing
    fraction), and the mean velocity over the period (arrows, mass-weighted over the phases) on the
    period's mean packing fraction."""
    axes = axes_or_new(axes, 3, (13.5, 4.6))
    phase = ds["phase"].values
    z = ds["field_z"].values
    x = ds["field_x"].values
    packing = ds["field_packing"].values
    extent_phase = np.append(phase, 1.0)
    dz = z[1] - z[0] if z.size > 1 else 1.0
    z_edges = np.append(z - dz / 2, z[-1] + dz / 2)
    phi = _across(ds, "field_packing")
    temp = _across(ds, "field_temperature", weight=packing)
    top = z_edges[-1]
    filled = np.nonzero(phi.max(axis=0) > 0.02)[0]
    if filled.size:
        top = min(top, z_edges[filled[-1] + 1] + 2 * dz)
    m0 = axes[0].pcolormesh(extent_phase, z_edges, phi.T, cmap="viridis", vmin=0.0, shading="flat")
    axes[0].figure.colorbar(m0, ax=axes[0], label="packing fraction φ")
    m1 = axes[1].pcolormesh(extent_phase, z_edges, temp.T, cmap="magma", shading="flat")
    axes[1].figure.colorbar(m1, ax=axes[1], label="granular temperature T [mm²/cs²]")
    for ax, title in ((axes[0], "packing fraction across the box"), (axes[1], "granular temperature across the box")):
        ax.set_xlabel("phase of the period (0: the box at z0 = 0, rising)")
        ax.set_ylabel("height z above the bottom [mm]")
        ax.set_ylim(0, top)
        ax.set_title(title, fontsize=9)
    # the mean flow over the period, mass-weighted over the phases
    rho = np.nan_to_num(ds["field_velocity"].values * 0 + packing[:, None])
    vel = np.nan_to_num(ds["field_velocity"].values)
    with np.errstate(invalid="ignore", divide="ignore"):
        u = (vel * rho).sum(axis=0) / rho.sum(axis=0)
    mean_phi = packing.mean(axis=0)
    m2 = axes[2].pcolormesh(np.append(x - (x[1] - x[0]) / 2, x[-1] + (x[1] - x[0]) / 2), z_edges, mean_phi,
                            cmap="Greys", vmin=0.0, shading="flat")
    axes[2].figure.colorbar(m2, ax=axes[2], label="φ over the period")
    keep = mean_phi > 0.2  # where the bed is, not its dilute top (whose few grains make noisy arrows)
    X, Z = np.meshgrid(x, z)
    speed = np.hypot(u[0], u[1])[keep]
    ref = float(np.percentile(speed, 90)) if speed.size else 1.0
    q = axes[2].quiver(X[keep], Z[keep], u[0][keep], u[1][keep], color="C3", angles="xy", pivot="middle")
    axes[2].quiverkey(q, 0.62, 0.95, ref, f"{ref:.2g} mm/cs", labelpos="E", coordinates="axes", fontproperties={"size": 8})
    axes[2].set_aspect("equal")
    axes[2].set_ylim(0, top)
    axes[2].set_xlabel("x [mm]")
    axes[2].set_ylabel("z [mm]")
    axes[2].set_title("mean velocity over the period where φ > 0.2", fontsize=9, loc="left")
    cfg = json.loads(ds.attrs.get("config", "{}"))
    s = json.loads(ds.attrs.get("summary", "{}"))
    axes[0].figure.suptitle(
        f"phase-resolved fields: N = {cfg.get('n_grains')}, α = {cfg.get('alpha')}, t_c = {cfg.get('contact_time')} cs, "
        f"{cfg.get('periods')} periods, {phase.size} phases; Gaussian kernel w = d0/2; "
        f"J = {_num(s.get('J'))}, roll R = {_num(s.get('roll'))}", fontsize=9)
    return axes[0].figure
