"""Phase-resolved fields: the coarse-graining conserves mass at the walls, gives back a uniform flow and
its temperature, ψ6 tells a triangular lattice from a square one, and a run with fields is the same run."""

import math

import numpy as np
import pytest

from vibrobed import RunConfig, run
from vibrobed.runner.fields import PhaseFields, hexatic

D0 = 2.0
WIDTH = 26.0


def _grid_area(pf: PhaseFields, field: np.ndarray) -> float:
    return float(field.sum() * (pf.width / pf.nx) * pf.h)


def test_packing_fraction_integrates_to_the_grains_area_with_walls_and_corners():
    rng = np.random.default_rng(2)
    pos = np.column_stack([rng.uniform(0.0, WIDTH, 60), rng.uniform(0.0, 20.0, 60)])
    pos[:4] = [[0.0, 0.0], [WIDTH, 0.0], [1.0, 1.0], [WIDTH - 0.3, 5.0]]  # on the corners and at the walls
    d = rng.uniform(1.8, 2.2, 60)
    pf = PhaseFields(WIDTH, 40.0, D0, 2)
    pf.update(0, pos, np.zeros_like(pos), d, (d / D0) ** 2)
    area = _grid_area(pf, pf.fields()["packing"][0])
    # mirror images at the three walls: the kernel's mass stays in the box; the error is the top edge
    # (20 mm below it, e^{-200}) and the midpoint rule of a Gaussian of width w on cells of side w (below 1e-8)
    assert area == pytest.approx(float(np.sum(math.pi / 4 * d**2)), rel=1e-8)


def test_a_uniform_flow_has_its_velocity_and_no_temperature_or_stress():
    pos = np.array([[5.0, 3.0], [9.0, 4.0], [15.0, 2.0], [20.0, 6.0]])
    v = np.tile([1.0, -0.5], (4, 1))
    pf = PhaseFields(WIDTH, 20.0, D0, 1)
    pf.update(0, pos, v, np.full(4, D0), np.ones(4))
    f = pf.fields()
    where = f["density"][0] > 1e-6
    assert np.allclose(f["velocity"][0, 0][where], 1.0) and np.allclose(f["velocity"][0, 1][where], -0.5)
    assert np.allclose(f["temperature"][0][where], 0.0, atol=1e-9)
    assert np.allclose(f["stress"][0][:, where], 0.0, atol=1e-9)


def test_two_grains_at_one_place_moving_apart_have_temperature_half_their_speed_squared():
    pos = np.array([[13.0, 10.0], [13.0, 10.0]])
    v = np.array([[0.3, 0.4], [-0.3, -0.4]])  # |v|² = 0.25, mean flow 0
    pf = PhaseFields(WIDTH, 20.0, D0, 1)
    pf.update(0, pos, v, np.full(2, D0), np.ones(2))
    f = pf.fields()
    where = f["density"][0] > 1e-6
    assert np.allclose(f["temperature"][0][where], 0.125)
    # kinetic stress: Σ m v v G = 2 (0.09, 0.12, 0.16) G
    rho = f["density"][0][where]
    assert np.allclose(f["stress"][0][0][where], 0.09 * rho) and np.allclose(f["stress"][0][2][where], 0.16 * rho)


def test_psi6_is_one_in_a_triangular_lattice_and_small_in_a_square_one():
    i, j = np.meshgrid(np.arange(8), np.arange(8))
    tri = np.column_stack([(i + 0.5 * (j % 2)).ravel() * D0, (j * math.sqrt(3) / 2).ravel() * D0])
    sq = np.column_stack([i.ravel() * D0, j.ravel() * D0])
    inner = (i.ravel() > 1) & (i.ravel() < 6) & (j.ravel() > 1) & (j.ravel() < 6)
    assert np.allclose(hexatic(tri, D0)[inner], 1.0, atol=1e-5)
    assert np.all(hexatic(sq, D0)[inner] < 1e-5)  # four neighbours at 90°: Σ e^{6iθ} = 0


def test_field_phases_must_divide_the_series_samples():
    from vibrobed.config import ConfigError

    with pytest.raises(ConfigError, match="^field_phases: 16 does not divide series_per_period = 20"):
        RunConfig(field_phases=16)
    assert RunConfig(field_phases=16, series_per_period=32).field_phases == 16


def test_a_run_with_fields_is_the_same_run_and_stores_them():
    base = dict(n_grains=40, width=8.0, contact_time=0.1, alpha=2.5, periods=6, transient=2, seed=3)
    plain = run(RunConfig(**base)).summary
    r = run(RunConfig(**base, field_phases=10))
    for k in ("J", "J2_u", "sigma", "h_cm", "v0", "steps"):
        assert r[k] == plain[k], k  # the stops at the phases change nothing
    ds = r.dataset
    assert ds["field_packing"].dims == ("phase", "field_z", "field_x") and ds.sizes["phase"] == 10
    assert list(ds["field_samples"].values) == [6] * 10
    h = float(ds["field_x"][1] - ds["field_x"][0]) * float(ds["field_z"][1] - ds["field_z"][0])
    area = float(np.sum(math.pi / 4 * ds["grain_diameter"].values ** 2))
    assert np.allclose(ds["field_packing"].sum(("field_z", "field_x")).values * h, area, rtol=1e-6)
    assert ds["field_velocity"].attrs["units"] == "mm/cs" and np.nanmax(ds["field_psi6"].values) <= 1.0


def test_run_fields_from_the_cli_draws_the_figure(tmp_path, capsys):
    from vibrobed.cli.main import main

    out = tmp_path / "f"
    assert main(["run", "--tc", "0.1", "--alpha", "2.5", "--grains", "40", "--width", "8", "--periods", "3",
                 "--transient", "1", "--fields", "--quiet", "--out", str(out)]) == 0
    assert "fields.png" in capsys.readouterr().out and (out / "fields.png").stat().st_size > 10_000
    import xarray as xr

    assert xr.open_dataset(out / "result.nc").sizes["phase"] == 20
