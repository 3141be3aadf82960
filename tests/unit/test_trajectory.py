"""Trajectory export (extended XYZ, LAMMPS dump), animation, and their command lines."""

import json

import numpy as np
import pytest

import vibrobed
from vibrobed.cli.main import main
from vibrobed.runner.results import Result
from vibrobed.viz.trajectory import TrajectoryError, animate, export_extxyz, export_lammps_dump, snapshot

ase_io = pytest.importorskip("ase.io")
Image = pytest.importorskip("PIL.Image")

TINY = dict(n_grains=20, width=5.0, contact_time=0.1, periods=2, transient=0, trajectory_every=2)
TRAJ_VARS = ["traj_position", "traj_velocity", "traj_z0", "frame_time"]


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("traj") / "run"
    vibrobed.run(vibrobed.RunConfig(**TINY)).save(d)
    return d


@pytest.fixture(scope="module")
def ds(run_dir):
    return Result.load(run_dir).dataset


@pytest.fixture(scope="module")
def bare_dir(ds, tmp_path_factory):
    """The same run without its trajectory, as a run without --trajectory stores it."""
    d = tmp_path_factory.mktemp("bare") / "run"
    Result(ds.drop_vars(TRAJ_VARS)).save(d)
    return d


def _lab(ds):
    """Expected lab-frame positions (x, z + z0)."""
    pos = ds["traj_position"].values.copy()
    pos[:, :, 1] += ds["traj_z0"].values[:, None]
    return pos


def read_lammps_dump(path):
    """A minimal reader: per frame (time, timestep, box (3, 2), columns, rows)."""
    frames = []
    lines = path.read_text().splitlines()
    i = 0
    while i < len(lines):
        fr = {}
        while i < len(lines) and not lines[i].startswith("ITEM: ATOMS"):
            item = lines[i]
            if item == "ITEM: TIME":
                fr["time"] = float(lines[i + 1])
                i += 2
            elif item == "ITEM: TIMESTEP":
                fr["timestep"] = int(lines[i + 1])
                i += 2
            elif item == "ITEM: NUMBER OF ATOMS":
                fr["n"] = int(lines[i + 1])
                i += 2
            elif item.startswith("ITEM: BOX BOUNDS"):
                fr["box"] = np.array([[float(v) for v in lines[i + 1 + k].split()] for k in range(3)])
                i += 4
            else:
                raise AssertionError(f"unexpected line {item!r}")
        fr["columns"] = lines[i].split()[2:]
        fr["rows"] = np.array([[float(v) for v in row.split()] for row in lines[i + 1 : i + 1 + fr["n"]]])
        i += 1 + fr["n"]
        frames.append(fr)
    return frames


def test_dataset_has_frames(ds):
    # 2 periods × 20 samples, a frame every 2nd sample
    assert ds.sizes["frame"] == 20
    assert ds["traj_position"].shape == (20, 20, 2)


def test_extxyz_roundtrip_lab(ds, tmp_path):
    path = export_extxyz(ds, tmp_path / "t.extxyz")
    images = ase_io.read(path, index=":")
    assert len(images) == ds.sizes["frame"]
    expect = _lab(ds)
    vel = ds["traj_velocity"].values
    s = json.loads(ds.attrs["summary"])
    t = ds["frame_time"].values
    L = TINY["width"] * 2.0
    for k, atoms in enumerate(images):
        assert len(atoms) == 20
        assert set(atoms.get_chemical_symbols()) == {"X"}
        p = atoms.get_positions()
        np.testing.assert_allclose(p[:, :2], expect[k], atol=1e-7)  # written with 8 decimals
        assert np.all(p[:, 2] == 0.0)
        v = atoms.arrays["velo"]
        np.testing.assert_allclose(v[:, 0], vel[k, :, 0], atol=1e-7)
        # lab-frame vertical velocity adds the container's A0 ω cos(ω t)
        np.testing.assert_allclose(v[:, 1], vel[k, :, 1] + s["amplitude"] * s["omega"] * np.cos(s["omega"] * t[k]), atol=1e-7)
        np.testing.assert_allclose(atoms.arrays["radius"], 1.0)
        cell = atoms.cell.lengths()
        assert cell[0] == pytest.approx(L) and cell[2] == pytest.approx(2.0)
        # the box is at least as tall as the highest grain top, and it moves with z0
        assert cell[1] >= ds["traj_position"].values[:, :, 1].max() + 1.0
        np.testing.assert_allclose(atoms.info["Origin"], [0.0, ds["traj_z0"].values[k], -1.0])
        assert atoms.info["Time"] == pytest.approx(t[k])
        assert not atoms.pbc.any()
    # every grain inside the box of its frame
    for atoms in images:
        y = atoms.get_positions()[:, 1] - atoms.info["Origin"][1]
        assert np.all(y >= 0.5) and np.all(y <= atoms.cell.lengths()[1])
    header = path.read_text().splitlines()[1]
    assert "Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1" in header and "Lattice=" in header


def test_extxyz_container_frame(ds, tmp_path):
    images = ase_io.read(export_extxyz(ds, tmp_path / "c.xyz", frame="container"), index=":")
    pos = ds["traj_position"].values
    for k, atoms in enumerate(images):
        np.testing.assert_allclose(atoms.get_positions()[:, :2], pos[k], atol=1e-7)
        np.testing.assert_allclose(atoms.info["Origin"], [0.0, 0.0, -1.0])


def test_lammps_dump_roundtrip(ds, tmp_path):
    path = export_lammps_dump(ds, tmp_path / "t.lammpstrj")
    frames = read_lammps_dump(path)
    assert len(frames) == ds.sizes["frame"]
    expect = _lab(ds)
    s = json.loads(ds.attrs["summary"])
    steps = []
    for k, fr in enumerate(frames):
        assert fr["columns"] == ["id", "type", "x", "y", "z", "vx", "vy", "vz", "radius"]
        assert fr["n"] == 20 and fr["rows"].shape == (20, 9)
        np.testing.assert_array_equal(fr["rows"][:, 0], np.arange(1, 21))
        np.testing.assert_allclose(fr["rows"][:, 2:4], expect[k], rtol=1e-9, atol=1e-9)
        assert np.all(fr["rows"][:, 4] == 0.0)
        np.testing.assert_allclose(fr["rows"][:, 8], 1.0)
        z0 = ds["traj_z0"].values[k]
        np.testing.assert_allclose(fr["box"][0], [0.0, TINY["width"] * 2.0])
        assert fr["box"][1][0] == pytest.approx(z0) and fr["box"][2].tolist() == [-1.0, 1.0]
        assert fr["time"] == pytest.approx(ds["frame_time"].values[k])
        assert fr["timestep"] == round(fr["time"] / s["dt"])
        steps.append(fr["timestep"])
    assert np.all(np.diff(steps) > 0)
    # the container frame differs from the lab frame exactly by z0
    cont = read_lammps_dump(export_lammps_dump(ds, tmp_path / "c.dump", frame="container"))
    np.testing.assert_allclose(cont[3]["rows"][:, 3], ds["traj_position"].values[3, :, 1], rtol=1e-9, atol=1e-9)
    assert cont[3]["box"][1][0] == 0.0


def test_animate_gif_frames(ds, tmp_path):
    path = animate(ds, tmp_path / "a.gif", fps=10, overlay_flux=True, dpi=50)
    assert path.stat().st_size > 1000
    with Image.open(path) as im:
        assert im.n_frames == ds.sizes["frame"]
        assert im.info["duration"] == 100
        w, h = im.size
        assert h > w  # a tall bed in a narrow box: equal aspect
    with Image.open(animate(ds, tmp_path / "b.gif", frame="container", every=3, dpi=50)) as im:
        assert im.n_frames == len(range(0, ds.sizes["frame"], 3))


def test_snapshot_shows_disks_and_walls(ds, tmp_path):
    path = snapshot(ds, tmp_path / "f.png", index=0)
    with Image.open(path) as im:
        rgb = np.asarray(im.convert("RGB")).astype(int)
    # wall grey (0.35) and the first layer colour are both drawn
    grey = np.all(np.abs(rgb - int(0.35 * 255)) <= 2, axis=2)
    assert grey.sum() > 500
    assert len(np.unique(rgb.reshape(-1, 3), axis=0)) > 20


def test_errors(ds, bare_dir, tmp_path):
    bare = Result.load(bare_dir).dataset
    with pytest.raises(TrajectoryError, match="--trajectory"):
        export_extxyz(bare, tmp_path / "x.extxyz")
    with pytest.raises(TrajectoryError, match="--trajectory"):
        animate(bare, tmp_path / "x.gif")
    with pytest.raises(TrajectoryError, match="frame"):
        export_lammps_dump(ds, tmp_path / "x.dump", frame="moon")
    with pytest.raises(TrajectoryError, match=".gif or .mp4"):
        animate(ds, tmp_path / "x.avi")
    assert not (tmp_path / "x.extxyz").exists() and not (tmp_path / "x.gif").exists()


def test_mp4_without_ffmpeg_is_a_clear_error(ds, tmp_path, monkeypatch):
    from matplotlib import animation

    monkeypatch.setattr(animation.writers, "is_available", lambda name: False)
    with pytest.raises(TrajectoryError, match="ffmpeg"):
        animate(ds, tmp_path / "x.mp4")


def test_cli_animate_and_export(run_dir, tmp_path, capsys):
    assert main(["animate", str(run_dir), "--every", "4", "--fps", "5"]) == 0
    with Image.open(run_dir / "animation.gif") as im:
        assert im.n_frames == 5
    assert "animation.gif" in capsys.readouterr().out
    out = tmp_path / "movie.gif"
    assert main(["animate", str(run_dir), "--output", str(out), "--frame", "container", "--flux", "--every", "10"]) == 0
    with Image.open(out) as im:
        assert im.n_frames == 2

    assert main(["export", str(run_dir)]) == 0
    assert len(ase_io.read(run_dir / "trajectory.extxyz", index=":")) == 20
    dump = tmp_path / "t.dump"
    assert main(["export", str(run_dir), "--output", str(dump), "--frame", "container"]) == 0  # format from suffix
    assert len(read_lammps_dump(dump)) == 20
    assert main(["export", str(run_dir), "--format", "lammps"]) == 0
    assert len(read_lammps_dump(run_dir / "trajectory.lammpstrj")) == 20
    assert "20 frames" in capsys.readouterr().out


@pytest.mark.parametrize(
    "argv, message",
    [
        (["animate", "{bare}"], "--trajectory"),
        (["export", "{bare}"], "--trajectory"),
        (["export", "{missing}"], "not a directory"),
        (["animate", "{missing}"], "not a directory"),
        (["animate", "{empty}"], "no finished result"),
        (["export", "{run}", "--format", "pdb"], "pdb"),
        (["export", "{run}", "--output", "{tmp}/t.pdb"], "format"),
        (["animate", "{run}", "--output", "{tmp}/a.avi"], ".gif or .mp4"),
        (["animate", "{run}", "--frame", "moon"], "moon"),
        (["animate", "{run}", "--fps", "0"], "at least 1"),
    ],
)
def test_cli_errors_exit_2(argv, message, run_dir, bare_dir, tmp_path, capsys):
    (tmp_path / "empty").mkdir()
    names = dict(bare=bare_dir, missing=tmp_path / "nope", empty=tmp_path / "empty", run=run_dir, tmp=tmp_path)
    assert main([a.format(**names) for a in argv]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("vibrobed: error:") and message in err
    assert len(err.splitlines()) == 1
    assert not list(tmp_path.glob("t.*")) and not list(tmp_path.glob("a.*"))


def test_draw_frame_draws_on_the_given_axes(ds):
    from matplotlib.collections import EllipseCollection
    from matplotlib.figure import Figure

    from vibrobed.viz.trajectory import draw_frame

    fig = Figure()
    left, right = fig.subplots(1, 2)
    assert draw_frame(ds, 3, ax=right) is right and fig.axes == [left, right]
    (disks,) = [c for c in right.collections if isinstance(c, EllipseCollection)]
    lab = _lab(ds)
    np.testing.assert_allclose(disks.get_offsets(), lab[3])
    assert "N = 20" in right.get_title() and "t = " in right.get_title()
    assert not left.collections and not fig._suptitle
    with pytest.raises(TrajectoryError):
        draw_frame(ds, 10_000, ax=left)
