"""Results of a run: one xarray Dataset, written as netCDF beside a JSON summary.

``DIR/result.nc`` holds the scalars (as attributes and in ``summary``), the flux
field J̃ on its cell grid, the displacement map, the rest state, the time series,
optionally the trajectory, and the full config and version as attributes.
``DIR/summary.json`` holds the summary alone. Every file is written to a temporary
name in the same directory and renamed into place, so a killed run never leaves a
truncated file that reads as a finished result.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from vibrobed.files import atomic_savez, atomic_to_netcdf, atomic_write_text  # noqa: F401  (re-exported)

RESULT_FILE = "result.nc"
SUMMARY_FILE = "summary.json"

# the contact model's figures copied to the top level of the summary (None where a law has no such constant;
# every derived constant of the law is in the summary's "contact" record)
CONTACT_KEYS = ("t_c", "eps", "K_over_m0", "D_n", "D_t", "wall_factor", "t_c_wall", "eps_wall", "t_c_side_wall",
                "eps_side_wall")
# the summary keys an engine's diagnostics may fill (None where the engine has no such figure)
ENGINE_KEYS = ("events", "events_per_s", "tc_elastic_fraction", "rest_fraction")
# keys of the summary, in print order (JSON output of ``vibrobed run``)
SUMMARY_KEYS = (
    "J", "J_mm", "J_block_sem", "J2_u", "J_u", "J2_u_p", "J2_u_sem", "J2_u_2B", "J2_u_gap", "roll", "roll_sem",
    "sigma", "sigma_cm", "sigma_block_sem", "h_cm", "h_cm0", "h_cm_block_sem",
    "v0", "v0_cm", "compacted", "settled", "settle_time", "flux_samples", "flux_crossings",
    "alpha", "omega", "period", "amplitude", "t_c", "eps", "K_over_m0", "D_n", "D_t", "wall_factor",
    "t_c_wall", "eps_wall", "t_c_side_wall", "eps_side_wall", "dt", "steps_per_period", "steps",
    "steps_per_s", "engine", "events", "events_per_s", "tc_elastic_fraction", "rest_fraction",
    "settle_wall_s", "periods", "transient", "seed", "n_grains", "width_mm",
    "integrator", "flux_frame", "flux_samples_per_period", "contact_law", "friction", "rotation", "diameter_spread",
    "contact", "wall_time_s", "version",
)


def _num(v: Any, spec: str = ".4g") -> str:
    if v is None:
        return "n/a"
    if isinstance(v, str):
        return v
    return format(v, spec)


def _jsonable(v: Any) -> Any:
    if isinstance(v, dict):
        return {k: _jsonable(x) for k, x in v.items()}
    if isinstance(v, np.generic):
        v = v.item()
    if isinstance(v, float) and not math.isfinite(v):
        return None if math.isnan(v) else ("inf" if v > 0 else "-inf")
    return v


@dataclass
class RunRecord:
    """What a finished run hands to :meth:`Result.build`: plain values, no engine or runner."""

    config: Any  # the RunConfig
    contact: dict[str, Any]  # the contact model's summary (ContactModel.summary)
    scalars: dict[str, Any]  # J, sigma, h_cm, v0 ... (the first keys of SUMMARY_KEYS)
    diagnostics: dict[str, Any]  # the engine's own figures (Engine.diagnostics)
    period: float  # T [cs]
    dt: float  # the run's step [cs]
    steps_per_period: int
    steps: int  # steps of the shaking
    shake_seconds: float  # its wall time [s]
    settle_seconds: float  # the preparation's wall time [s]
    flux: Any  # the FluxField of the measurement
    series: dict[str, list]  # t, h_cm, kinetic_energy, contacts, z0
    frames: dict[str, list]  # t, positions, velocities, z0 (angular_velocities): the trajectory, if any
    grain_diameters: np.ndarray  # (N,) [mm]
    rest_positions: np.ndarray  # (N, 2) [mm]
    map_start: np.ndarray | None
    map_end: np.ndarray | None
    version: str
    block_sums: np.ndarray | None = None  # the unbiased J's fine blocks: flux sums (2B, 2, nx, nz) [cells]
    block_samples: np.ndarray | None = None  # and their samples (2B,)
    fields: Any = None  # the PhaseFields of the measurement (config field_phases > 0), or None


class Result:
    """The outcome of one run: ``summary`` (dict) and ``dataset`` (xarray)."""

    def __init__(self, dataset):
        self.dataset = dataset

    @property
    def summary(self) -> dict[str, Any]:
        """The summary values (the keys of ``vibrobed run --json``), a fresh dict."""
        return json.loads(self.dataset.attrs["summary"])

    @property
    def config(self):
        """The :class:`~vibrobed.config.RunConfig` of the run."""
        from vibrobed.config import from_mapping

        return from_mapping(json.loads(self.dataset.attrs["config"]))

    def __getitem__(self, key: str) -> Any:
        return self.summary[key]

    def __repr__(self) -> str:
        s = self.summary
        return (f"<vibrobed.Result: N = {s['n_grains']}, alpha = {s['alpha']:g}, t_c = {s['t_c']:g} cs, "
                f"J = {_num(s['J'])}, sigma = {_num(s['sigma'])}>")

    def _repr_html_(self) -> str:
        """A table of the main values and the settings that differ from the defaults (shown by Jupyter)."""
        import html

        from vibrobed.config import RunConfig

        s = self.summary
        rows = [
            ("convection strength J (Eq. 8)", f"{_num(s['J'])} ± {_num(s['J_block_sem'], '.2g')} cells/sample"),
            ("unbiased convection J_u", f"{_num(s.get('J_u'))} (Ĵ² = {_num(s.get('J2_u'))} ± {_num(s.get('J2_u_sem'), '.2g')}, "
                                        f"p = {_num(s.get('J2_u_p'), '.2g')}); roll R = {_num(s.get('roll'))} ± "
                                        f"{_num(s.get('roll_sem'), '.2g')}"),
            ("detachment ratio σ (Eq. 10)", f"{_num(s['sigma'])} ± {_num(s['sigma_block_sem'], '.2g')} "
                                            f"(centre-of-mass frame: {_num(s['sigma_cm'])})"),
            ("centre-of-mass height h_cm", f"{_num(s['h_cm'])} ± {_num(s['h_cm_block_sem'], '.2g')} mm "
                                           f"(at rest: {_num(s['h_cm0'])} mm)"),
            ("v0 = sqrt(⟨v²⟩)", f"{_num(s['v0'])} mm/cs"),
            ("bed compacted by shaking", "yes" if s["compacted"] else "no"),
            ("pair contact", f"K/m0 = {_num(s['K_over_m0'])} cs⁻², D_n = {_num(s['D_n'])} cs⁻¹, "
                             f"D_t = {_num(s['D_t'])} cs⁻¹"),
            ("bottom contact", f"t_c = {_num(s['t_c_wall'])} cs, ε = {_num(s['eps_wall'])}"),
            ("side-wall contact", f"t_c = {_num(s['t_c_side_wall'])} cs, ε = {_num(s['eps_side_wall'])}"),
            ("numerics", f"dt = {_num(s['dt'])} cs, {s['steps']} steps, {_num(s['steps_per_s'], '.3g')} steps/s, "
                         f"wall time {_num(s['wall_time_s'], '.3g')} s"),
        ]
        default = RunConfig().to_dict()
        changed = ", ".join(f"{k} = {v}" for k, v in self.config.to_dict().items() if v != default[k]) or "none"
        rows.append(("settings that differ from the defaults", changed))
        body = "".join(f"<tr><th style='text-align:left'>{html.escape(a)}</th><td style='text-align:left'>"
                       f"{html.escape(b)}</td></tr>" for a, b in rows)
        head = (f"vibrobed {s['version']} run: N = {s['n_grains']}, L = {s['width_mm']:g} mm, α = {s['alpha']:g}, "
                f"t_c = {s['t_c']:g} cs, ε = {s['eps']:g}, wall factor {s['wall_factor']:g}, seed {s['seed']}, "
                f"{s['periods']} periods, {s['integrator']}")
        return f"<div class='vibrobed-summary'><p><strong>{html.escape(head)}</strong></p><table>{body}</table></div>"

    @classmethod
    def build(cls, record: RunRecord) -> Result:
        """Assemble the Result of a finished run from its :class:`RunRecord` (made by
        :func:`vibrobed.runner.protocol.run`)."""
        import xarray as xr

        config, model = record.config, record.contact
        summary = dict(record.scalars)
        summary.update({k: model.get(k) for k in CONTACT_KEYS})
        # an engine's own figures (the event engine: collisions, the TC rule's share, comings to rest); None elsewhere
        summary.update({k: None for k in ENGINE_KEYS})
        summary.update(record.diagnostics)
        events = record.diagnostics.get("events")
        if events is not None and record.shake_seconds > 0:
            summary["events_per_s"] = events / record.shake_seconds
        summary.update(
            alpha=config.alpha, omega=config.omega, period=record.period, amplitude=config.amplitude,
            contact_law=config.contact_law, friction=config.friction_coefficient, rotation=config.rotation,
            diameter_spread=config.diameter_spread, contact=model, dt=record.dt, steps_per_period=record.steps_per_period,
            steps=record.steps, steps_per_s=record.steps / record.shake_seconds if record.shake_seconds > 0 else math.nan,
            settle_wall_s=record.settle_seconds, periods=config.periods, transient=config.transient,
            seed=config.seed, n_grains=config.n_grains, width_mm=config.box_width, integrator=config.integrator,
            flux_frame=config.flux_frame, flux_samples_per_period=config.flux_samples_per_period,
            wall_time_s=math.nan, version=record.version, engine=config.engine,
        )
        summary = {k: _jsonable(summary[k]) for k in SUMMARY_KEYS}
        fx, fz = record.flux.cell_centres()
        field = record.flux.field
        field_mm = record.flux.field_mm
        ser = record.series
        data = {
            "flux": (("component", "cell_x", "cell_z"), field, {"units": "cells per sample", "long_name": "flux field J~(r), Eq. 7"}),
            "flux_mm": (("component", "cell_x", "cell_z"), field_mm, {"units": "mm per sample"}),
            **_block_fields(record),
            **_phase_fields(record),
            "grain_diameter": (("grain",), record.grain_diameters, {"units": "mm", "long_name": "grain diameter"}),
            "rest_position": (("grain", "component"), record.rest_positions, {"units": "mm", "long_name": "settled bed, container frame"}),
            "series_h_cm": (("sample",), np.array(ser["h_cm"]), {"units": "mm", "long_name": "centre-of-mass height above the bottom"}),
            "series_kinetic_energy": (("sample",), np.array(ser["kinetic_energy"]), {"units": "m0 mm2/cs2", "long_name": "kinetic energy, container frame"}),
            "series_contacts": (("sample",), np.array(ser["contacts"], dtype=np.int64), {"long_name": "grain-grain plus grain-wall contacts"}),
            "series_z0": (("sample",), np.array(ser["z0"]), {"units": "mm", "long_name": "container position z0(t)"}),
        }
        if record.map_start is not None:
            data["map_start"] = (("grain", "component"), record.map_start, {"units": "mm", "long_name": "positions at phase 0, start of measurement"})
        if record.map_end is not None:
            data["map_displacement"] = (
                ("grain", "component"), record.map_end - record.map_start,
                {"units": "mm", "long_name": f"displacement after {config.displacement_periods} periods"},
            )
        coords = {
            "component": ["x", "z"], "cell_x": fx, "cell_z": fz, "sample_time": (("sample",), np.array(ser["t"]), {"units": "cs"}),
        }
        if record.fields is not None:
            pf = record.fields
            coords.update(phase=(("phase",), np.arange(pf.phases) / pf.phases, {"long_name": "phase of the period (0: z0 = 0, rising)"}),
                          field_x=(("field_x",), pf.x, {"units": "mm"}), field_z=(("field_z",), pf.z, {"units": "mm"}),
                          stress_component=["xx", "xz", "zz"])
        if record.frames["t"]:
            fr = record.frames
            data["traj_position"] = (("frame", "grain", "component"), np.array(fr["positions"]), {"units": "mm", "long_name": "container frame"})
            data["traj_velocity"] = (("frame", "grain", "component"), np.array(fr["velocities"]), {"units": "mm/cs"})
            data["traj_z0"] = (("frame",), np.array(fr["z0"]), {"units": "mm"})
            if "angular_velocities" in fr:
                data["traj_angular_velocity"] = (("frame", "grain"), np.array(fr["angular_velocities"]),
                                                 {"units": "rad/cs", "long_name": "counter-clockwise in the x-z plane"})
            coords["frame_time"] = (("frame",), np.array(fr["t"]), {"units": "cs"})
        ds = xr.Dataset(data, coords=coords)
        ds.attrs.update(
            title="vibrobed run", config=config.to_json(), version=record.version,
            summary=json.dumps(summary), cell_size_mm=config.cell_size * config.diameter,
            flux_frame=config.flux_frame, flux_samples_per_period=config.flux_samples_per_period,
        )
        return cls(ds)

    def set_wall_time(self, seconds: float) -> None:
        """Record the run's wall time [s] in the summary."""
        s = self.summary
        s["wall_time_s"] = seconds
        self.dataset.attrs["summary"] = json.dumps(s)

    # -- files --------------------------------------------------------------------
    def save(self, directory: str | Path) -> Path:
        """Write ``DIR/result.nc`` and then ``DIR/summary.json`` (which marks a finished run); returns ``DIR``."""
        d = Path(directory)
        d.mkdir(parents=True, exist_ok=True)
        atomic_to_netcdf(self.dataset, d / RESULT_FILE)
        atomic_write_text(d / SUMMARY_FILE, json.dumps(self.summary, indent=2) + "\n")
        return d

    @classmethod
    def load(cls, directory: str | Path) -> Result:
        """Read the Result stored in a run directory (``FileNotFoundError`` if it holds no finished result)."""
        import xarray as xr

        p = Path(directory) / RESULT_FILE
        if not p.exists():
            raise FileNotFoundError(f"no finished result in {directory} ({RESULT_FILE} missing)")
        with xr.open_dataset(p, engine="netcdf4") as ds:
            return cls(ds.load())


def _block_fields(record: RunRecord) -> dict:
    """``flux_block`` (the fine blocks' mean fields) and ``flux_block_samples``, from which J2_u is recomputed."""
    if record.block_sums is None or not np.all(record.block_samples > 0):
        return {}
    means = record.block_sums / record.block_samples.reshape(-1, 1, 1, 1)
    return {
        "flux_block": (("block", "component", "cell_x", "cell_z"), means,
                       {"units": "cells per sample", "long_name": "flux field J~(r) of each consecutive block "
                        "(2 x flux_blocks); J2_u merges them in pairs"}),
        "flux_block_samples": (("block",), record.block_samples.astype(np.int64), {"long_name": "flux samples per block"}),
    }


def _phase_fields(record: RunRecord) -> dict:
    """The phase-resolved fields (docs/model.md, "Phase-resolved fields"), dims (phase, z, x)."""
    pf = record.fields
    if pf is None:
        return {}
    f = pf.fields()
    zx = ("phase", "field_z", "field_x")
    return {
        "field_packing": (zx, f["packing"], {"units": "1", "long_name": "packing fraction (area of grains per area)"}),
        "field_velocity": (("phase", "component", "field_z", "field_x"), f["velocity"],
                           {"units": "mm/cs", "long_name": "mean velocity u (mass-weighted), container frame"}),
        "field_temperature": (zx, f["temperature"], {"units": "mm2/cs2", "long_name": "granular temperature <|v - u|^2>/2"}),
        "field_stress": (("phase", "stress_component", "field_z", "field_x"), f["stress"],
                         {"units": "m0/cs2", "long_name": "kinetic stress sum m (v - u)(v - u) G (xx, xz, zz)"}),
        "field_psi6": (zx, f["psi6"], {"units": "1", "long_name": "hexatic order |psi6| (freud), coarse-grained"}),
        "field_samples": (("phase",), pf.samples, {"long_name": "samples per phase"}),
    }


def refresh_unbiased(directory: str | Path) -> bool:
    """Bring a finished run's unbiased-J keys up to today's Ĵ², recomputed from its stored block fields.

    vibrobed 0.3.0's first Ĵ² paired adjacent blocks too, which biases it low where grains rattle
    (:mod:`vibrobed.runner.convection`); its summaries lack ``J2_u_gap``. Their ``J2_u``, ``J_u``,
    ``J2_u_p``, ``J2_u_sem``, ``J2_u_2B`` and ``roll`` are recomputed from ``flux_block`` and rewritten in
    ``summary.json`` and ``result.nc`` (each atomically; J and every other key untouched, the old values kept
    under ``unbiased_before``). Returns True if it rewrote the run; False if the run is current or had no Ĵ²
    to bring up to date (a run of vibrobed 0.2, or one too short for block fields: its result is not opened)."""
    import xarray as xr

    from vibrobed.runner.convection import GAP, estimators

    d = Path(directory)
    s = json.loads((d / SUMMARY_FILE).read_text())
    if s.get("J2_u_gap") == GAP or s.get("J2_u") is None:  # current, or no Ĵ² (a 0.2 run, or no block fields)
        return False
    with xr.open_dataset(d / RESULT_FILE, engine="netcdf4") as ds:
        ds = ds.load()
    if "flux_block" not in ds:
        return False
    counts = ds["flux_block_samples"].values.astype(np.float64)
    new = {k: _jsonable(v) for k, v in estimators(ds["flux_block"].values * counts[:, None, None, None], counts).items()}
    s = s | new | {"unbiased_before": {k: s.get(k) for k in new if k != "J2_u_gap"}}
    ds.attrs["summary"] = json.dumps(s)
    atomic_to_netcdf(ds, d / RESULT_FILE)
    atomic_write_text(d / SUMMARY_FILE, json.dumps(s, indent=2) + "\n")
    return True


def is_finished(directory: str | Path) -> bool:
    """True if ``directory`` holds a complete result (both files, readable summary)."""
    d = Path(directory)
    try:
        json.loads((d / SUMMARY_FILE).read_text())
    except (OSError, ValueError):
        return False
    return (d / RESULT_FILE).exists()
