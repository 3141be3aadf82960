"""The event engine through the tools of the soft one: sweeps on the process pool and on Dask, trajectory
export and animation."""

from __future__ import annotations

import numpy as np
import pytest

import vibrobed
from vibrobed.runner.results import Result
from vibrobed.study.sweep import SweepSpec, run_sweep

BASE = dict(engine="event", n_grains=20, width=5.0, contact_time=0.001, periods=3, transient=1, series_per_period=4,
            settle_time=50.0, compaction_taps=2)
SPEC = SweepSpec("event-sweep", BASE, {"alpha": [1.5, 2.5]}, (0, 1))
VALUES = ("J", "sigma", "h_cm", "v0", "events", "rest_fraction")


def test_event_sweep_on_the_pool_and_on_dask_gives_identical_results(tmp_path):
    """Two workers on the pool, then a Dask LocalCluster: every value equal (each run depends on its config
    alone), every point ok, and the event keys gathered beside J."""
    pool = run_sweep(SPEC, tmp_path / "pool", workers=2, progress=False)
    assert set(np.unique(pool["status"].values)) == {"ok"}
    assert np.all(pool["events"].values > 0) and np.all(pool["rest_fraction"].values > 0)
    pytest.importorskip("distributed")
    dask = run_sweep(SPEC, tmp_path / "dask", scheduler="local", workers=2, progress=False)
    for k in VALUES:
        assert np.array_equal(pool[k].values, dask[k].values, equal_nan=True), k


def test_event_run_exports_and_animates_its_trajectory(tmp_path):
    """An event run with trajectory frames: the frames are the container-frame positions the engine holds (no
    two disks closer than the hard core), the extended XYZ export reads back with ASE, the GIF has one frame
    per stored frame."""
    ase_io = pytest.importorskip("ase.io")
    Image = pytest.importorskip("PIL.Image")
    from vibrobed.viz.trajectory import animate, export_extxyz

    r = vibrobed.run(vibrobed.RunConfig(**{**BASE, "alpha": 2.0, "trajectory_every": 2}))
    r.save(tmp_path / "run")
    ds = Result.load(tmp_path / "run").dataset
    pos = ds["traj_position"].values  # (frame, grain, 2), lab frame
    assert pos.shape[0] >= 6 and pos.shape[1] == 20
    d = np.sqrt(((pos[:, :, None] - pos[:, None]) ** 2).sum(-1)) + 10.0 * np.eye(20)
    assert d.min() > 2.0 * (1 - 1e-4) * (1 - 1e-9)
    xyz = export_extxyz(ds, tmp_path / "t.xyz")
    frames = ase_io.read(xyz, index=":")
    assert len(frames) == pos.shape[0]
    gif = animate(ds, tmp_path / "a.gif", fps=10, dpi=40)
    with Image.open(gif) as im:
        assert im.n_frames == pos.shape[0]
