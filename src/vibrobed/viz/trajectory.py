"""Trajectory frames of a run: export for OVITO / ParaView, and animations.

A run made with ``trajectory_every > 0`` (``vibrobed run --trajectory``) stores frames in
its dataset: ``traj_position`` and ``traj_velocity`` (frame, grain, component) in the
container frame [mm, mm/cs], ``traj_z0`` (frame) [mm], the container's lab-frame
height, and the coordinate ``frame_time`` [cs].

Two views of every frame (``frame=``):

* ``"lab"``: the laboratory; grain heights are z + z0(t), vertical velocities
  v_z + A0 ω cos(ω t), and the box (walls, bottom) moves with z0(t);
* ``"container"``: the box at rest, as the engine integrates it.

Exported files are three-dimensional: x → x, the vertical z → y (upward, so OVITO's
top view and ParaView's default view show the bed upright), and 0 → z. The box is a
slab one diameter thick, centred on the plane of the disks.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

FRAMES = ("lab", "container")
SPECIES = "X"  # ASE's dummy element: a grain, not an atom

# drawing: wall thickness and margin [d0]
_WALL = 0.25
_MARGIN = 0.3


class TrajectoryError(ValueError):
    """The result holds no trajectory, or the request does not fit it."""


# -- reading the dataset -----------------------------------------------------------------
def _as_dataset(obj):
    """A Dataset from a Dataset, a :class:`~vibrobed.runner.results.Result` or a result directory."""
    if isinstance(obj, (str, Path)):
        from vibrobed.runner.results import Result

        obj = Result.load(obj)
    return getattr(obj, "dataset", obj)


class _Frames:
    """The trajectory of one dataset, in the lab or the container frame."""

    def __init__(self, dataset, frame: str = "lab"):
        if frame not in FRAMES:
            raise TrajectoryError(f"frame must be one of {', '.join(FRAMES)}, got {frame!r}")
        ds = _as_dataset(dataset)
        if "traj_position" not in ds or ds.sizes.get("frame", 0) == 0:
            raise TrajectoryError("the result holds no trajectory (run with --trajectory, or trajectory_every > 0)")
        cfg = json.loads(ds.attrs.get("config", "{}"))
        self.summary = json.loads(ds.attrs.get("summary", "{}"))
        self.frame = frame
        self.d0 = float(cfg.get("diameter", 2.0))
        n = ds["traj_position"].shape[1]
        # per-grain radii (a polydisperse bed is drawn to scale); results before 0.3 hold only d0
        self.radii = 0.5 * (np.asarray(ds["grain_diameter"].values, dtype=float) if "grain_diameter" in ds
                            else np.full(n, self.d0))
        self.radius = float(self.radii.max())
        self.omega = (np.asarray(ds["traj_angular_velocity"].values, dtype=float) if "traj_angular_velocity" in ds
                      else None)
        self.width = float(self.summary.get("width_mm") or cfg.get("width", 13.0) * self.d0)
        self.time = np.asarray(ds["frame_time"].values, dtype=float)
        self.z0 = np.asarray(ds["traj_z0"].values, dtype=float)
        pos = np.array(ds["traj_position"].values, dtype=float)  # container frame
        vel = np.array(ds["traj_velocity"].values, dtype=float)
        amplitude = float(self.summary.get("amplitude") or cfg.get("amplitude", 0.0))
        omega = float(self.summary.get("omega") or 0.0)
        if frame == "lab":
            pos[:, :, 1] += self.z0[:, None]
            vel[:, :, 1] += (amplitude * omega * np.cos(omega * self.time))[:, None]
            self.base = self.z0.copy()  # bottom of the box, per frame
        else:
            self.base = np.zeros_like(self.z0)
        self.positions, self.velocities = pos, vel
        self.amplitude = amplitude
        # the box height: the highest grain top over all frames, in whole diameters (at least 2)
        top = float(np.max(ds["traj_position"].values[:, :, 1])) + self.radius
        self.height = self.d0 * max(2.0, math.ceil(top / self.d0 + 0.5))
        self.dt = self.summary.get("dt")
        self.dataset = ds

    @property
    def n_frames(self) -> int:
        return len(self.time)

    @property
    def n_grains(self) -> int:
        return self.positions.shape[1]

    def xyz(self, i: int) -> tuple[np.ndarray, np.ndarray]:
        """Positions and velocities of frame ``i`` as (N, 3): (x, z, 0)."""
        p = np.zeros((self.n_grains, 3))
        v = np.zeros((self.n_grains, 3))
        p[:, :2] = self.positions[i]
        v[:, :2] = self.velocities[i]
        return p, v

    def box(self, i: int) -> tuple[np.ndarray, np.ndarray]:
        """(lo, hi) corners of the box of frame ``i`` in the exported 3D coordinates."""
        lo = np.array([0.0, self.base[i], -self.radius])
        hi = np.array([self.width, self.base[i] + self.height, self.radius])
        return lo, hi

    def step(self, i: int) -> int:
        """The engine's step number of frame ``i`` (time over dt; the frame index if dt is unknown)."""
        dt = self.dt
        return int(round(self.time[i] / dt)) if dt else i


# -- export ----------------------------------------------------------------------------------
def export_extxyz(dataset, path, frame: str = "lab") -> Path:
    """Write the trajectory as extended XYZ (one block per frame), through ASE.

    Each block has ``Lattice`` (the box: width × height × d0) and ``Origin`` (its corner;
    in the lab frame it moves with z0), ``Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1``,
    ``Time`` [cs], ``z0`` [mm] and ``pbc="F F F"``. Lengths in mm, velocities in mm/cs; with
    rotation also ``omega:R:3`` (0, 0, ω) [rad/cs], the disks turning in the x–y plane.
    """
    from ase import Atoms
    from ase.io import write

    fr = _Frames(dataset, frame)
    images = []
    for i in range(fr.n_frames):
        p, v = fr.xyz(i)
        lo, hi = fr.box(i)
        atoms = Atoms([SPECIES] * fr.n_grains, positions=p, cell=np.diag(hi - lo), pbc=False)
        atoms.new_array("velo", v)
        atoms.new_array("radius", fr.radii.copy())
        if fr.omega is not None:
            atoms.new_array("omega", np.c_[np.zeros(fr.n_grains), np.zeros(fr.n_grains), fr.omega[i]])
        atoms.info["Origin"] = lo
        atoms.info["Time"] = float(fr.time[i])
        atoms.info["z0"] = float(fr.z0[i])
        atoms.info["frame"] = fr.frame
        images.append(atoms)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    columns = ["symbols", "positions", "velo", "radius"] + (["omega"] if fr.omega is not None else [])
    write(path, images, format="extxyz", columns=columns, write_results=False)
    return path


def export_lammps_dump(dataset, path, frame: str = "lab") -> Path:
    """Write the trajectory as a LAMMPS text dump (``dump custom`` layout).

    Per frame: ``ITEM: TIME`` [cs], ``ITEM: TIMESTEP`` (the engine's step), ``ITEM: NUMBER OF
    ATOMS``, ``ITEM: BOX BOUNDS ff ff ff`` (the box; in the lab frame it moves with z0) and
    ``ITEM: ATOMS id type x y z vx vy vz radius``. Lengths in mm, velocities in mm/cs.
    """
    fr = _Frames(dataset, frame)
    lines: list[str] = []
    ids = np.arange(1, fr.n_grains + 1)
    for i in range(fr.n_frames):
        p, v = fr.xyz(i)
        lo, hi = fr.box(i)
        lines += [
            "ITEM: TIME", f"{fr.time[i]:.10g}",
            "ITEM: TIMESTEP", str(fr.step(i)),
            "ITEM: NUMBER OF ATOMS", str(fr.n_grains),
            "ITEM: BOX BOUNDS ff ff ff",
            *(f"{a:.10g} {b:.10g}" for a, b in zip(lo, hi)),
            "ITEM: ATOMS id type x y z vx vy vz radius",
        ]
        lines += [
            f"{k} 1 {x:.10g} {y:.10g} {z:.10g} {vx:.10g} {vy:.10g} {vz:.10g} {r:.10g}"
            for k, (x, y, z), (vx, vy, vz), r in zip(ids, p, v, fr.radii)
        ]
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


# -- animation ---------------------------------------------------------------------------------
class _Scene:
    """One figure (or the given ``ax``) showing a frame of the bed; :meth:`show` moves it to another frame."""

    def __init__(self, fr: _Frames, overlay_flux: bool = False, dpi: int = 100, ax=None):
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.collections import EllipseCollection
        from matplotlib.figure import Figure
        from matplotlib.patches import Polygon

        self.fr = fr
        d0, L, H = fr.d0, fr.width, fr.height
        w = _WALL * d0
        m = _MARGIN * d0
        lab = fr.frame == "lab"
        zlo = (float(np.min(fr.base)) if lab else 0.0) - w - m
        top = float(np.max(fr.positions[:, :, 1])) + fr.radius
        zhi = max(top, float(np.max(fr.base)) + H) + m
        xlo, xhi = -w - m, L + w + m
        # figure: about 5 inches on its longer side, plus room for the title and labels
        span_x, span_z = xhi - xlo, zhi - zlo
        own = ax is None
        if own:
            scale = 5.0 / max(span_x, span_z)
            fig = Figure(figsize=(max(3.0, span_x * scale + 1.2), max(3.0, span_z * scale + 1.3)), dpi=dpi)
            FigureCanvasAgg(fig)
            ax = fig.add_subplot()
        else:
            fig = ax.figure
        ax.set_xlim(xlo, xhi)
        ax.set_ylim(zlo, zhi)
        ax.set_aspect("equal")
        ax.set_xlabel("x [mm]")
        ax.set_ylabel("z [mm] (lab frame)" if lab else "z [mm] (container frame)")
        s = fr.summary
        parts = [f"N = {fr.n_grains}", f"L = {L:g} mm"]
        if s.get("alpha") is not None:
            parts.append(f"α = {s['alpha']:g}")
        if s.get("t_c") is not None:
            parts.append(f"$t_c$ = {s['t_c']:.3g} cs")
        if s.get("eps") is not None:
            parts.append(f"ε = {s['eps']:.3g}")
        if own:
            fig.suptitle(", ".join(parts), fontsize=10)
        # on the user's axes the parameters go into the axes title, above time and z0
        self._title_head = "" if own else ", ".join(parts) + "\n"
        self.label = ax.set_title("", fontsize=9, family="monospace")
        # the box: a U-shaped wall polygon, drawn outside 0 <= x <= L, z >= bottom
        self._box = np.array([(-w, H), (-w, -w), (L + w, -w), (L + w, H), (L, H), (L, 0.0), (0.0, 0.0), (0.0, H)])
        self.walls = Polygon(self._box, closed=True, facecolor="0.35", edgecolor="none", zorder=1)
        ax.add_patch(self.walls)
        # disks of true diameter, coloured by their height in the first frame (to see mixing)
        z_first = fr.positions[0, :, 1] - fr.base[0]
        colours = _layer_colours(z_first, d0)
        self.disks = EllipseCollection(
            2.0 * fr.radii, 2.0 * fr.radii, np.zeros(fr.n_grains), units="xy",
            offsets=fr.positions[0], offset_transform=ax.transData, facecolors=colours,
            edgecolors="k", linewidths=0.4, zorder=2,
        )
        ax.add_collection(self.disks)
        self.quiver = None
        if overlay_flux:
            self._add_flux(ax)
        if own:
            fig.tight_layout()
        self.fig, self.ax = fig, ax

    def _add_flux(self, ax) -> None:
        ds = self.fr.dataset
        if "flux" not in ds:
            raise TrajectoryError("the result holds no flux field to overlay")
        cx = np.asarray(ds["cell_x"].values, dtype=float)
        cz = np.asarray(ds["cell_z"].values, dtype=float)
        flux = np.asarray(ds["flux"].transpose("component", "cell_x", "cell_z").values, dtype=float)
        X, Z = np.meshgrid(cx, cz, indexing="ij")
        self._cells = np.column_stack([X.ravel(), Z.ravel()])
        U, V = flux[0].ravel(), flux[1].ravel()
        big = float(np.max(np.hypot(U, V))) if U.size else 0.0
        empty = np.hypot(U, V) <= 1e-3 * big  # no arrow (not even a dot) where no grain crossed
        U, V = np.ma.masked_where(empty, U), np.ma.masked_where(empty, V)
        cell = float(cx[1] - cx[0]) if cx.size > 1 else self.fr.d0
        # the longest arrow spans 0.9 of a cell
        scale = big / (0.9 * cell) if big > 0 else 1.0
        self.quiver = ax.quiver(
            self._cells[:, 0], self._cells[:, 1] + self.fr.base[0], U, V, angles="xy", scale_units="xy",
            scale=scale, color="crimson", width=0.006, pivot="middle", zorder=3,
        )
        ax.text(0.98, 0.99, r"arrows: flux field $\tilde{J}$", transform=ax.transAxes, ha="right", va="top",
                fontsize=8, color="crimson", zorder=4)

    def show(self, i: int) -> None:
        fr = self.fr
        base = fr.base[i]
        self.walls.set_xy(self._box + np.array([0.0, base]))
        self.disks.set_offsets(fr.positions[i])
        if self.quiver is not None:
            xy = self._cells + np.array([0.0, base])
            self.quiver.XY = xy
            self.quiver.set_offsets(xy)
        period = fr.summary.get("period")
        phase = f" = {fr.time[i] / period:5.2f} T" if period else ""
        self.label.set_text(f"{self._title_head}t = {fr.time[i]:7.3f} cs{phase}, z0 = {fr.z0[i]:+6.3f} mm")

    def show_frame(self, index: int) -> None:
        """:meth:`show` for a user's frame index (negative counts from the end), checked."""
        n = self.fr.n_frames
        if not -n <= index < n:
            raise TrajectoryError(f"frame index {index} out of range (the trajectory has {n} frames)")
        self.show(index % n)


def _layer_colours(z: np.ndarray, d0: float):
    """Colours banding the grains by layer (height in diameters) in the first frame."""
    from matplotlib import colormaps

    cmap = colormaps["tab10"]
    layer = np.floor(np.clip(z, 0.0, None) / d0).astype(int)
    return [cmap(k % 10) for k in layer]


def _frame_indices(n: int, every: int) -> range:
    if every < 1:
        raise TrajectoryError(f"every must be at least 1, got {every}")
    return range(0, n, every)


def _gif_writer_class():
    from matplotlib import animation

    class GifWriter(animation.PillowWriter):
        """Pillow's GIF writer, holding each frame as a 256-colour image (a quarter of the memory)."""

        def grab_frame(self, **savefig_kwargs):
            super().grab_frame(**savefig_kwargs)
            self._frames[-1] = self._frames[-1].convert("RGB").quantize(colors=256)

    return GifWriter


def animate(dataset, path, frame: str = "lab", fps: int = 20, overlay_flux: bool = False, every: int = 1,
            dpi: int = 100) -> Path:
    """Render the shaken bed as an animation (``.gif`` via Pillow, ``.mp4`` via ffmpeg).

    Disks of true diameter, coloured by their layer in the first frame; the container's
    walls and bottom (at z0(t) in the lab frame); time and z0 in a corner; with
    ``overlay_flux`` the J̃ field as arrows at the cell centres, moving with the box.
    ``every`` keeps every k-th stored frame. Returns the written path.
    """
    from matplotlib import animation

    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".gif", ".mp4"):
        raise TrajectoryError(f"animation file must end in .gif or .mp4, got {path.name!r}")
    if fps < 1:
        raise TrajectoryError(f"fps must be at least 1, got {fps}")
    fr = _Frames(dataset, frame)
    indices = _frame_indices(fr.n_frames, every)
    if suffix == ".gif":
        writer = _gif_writer_class()(fps=fps)
    else:
        if not animation.writers.is_available("ffmpeg"):
            raise TrajectoryError("writing .mp4 needs ffmpeg on the PATH (not found); write a .gif instead")
        writer = animation.FFMpegWriter(fps=fps, codec="libx264", extra_args=["-pix_fmt", "yuv420p"])
    scene = _Scene(fr, overlay_flux=overlay_flux, dpi=dpi)
    path.parent.mkdir(parents=True, exist_ok=True)
    with writer.saving(scene.fig, str(path), dpi):
        for i in indices:
            scene.show(i)
            writer.grab_frame()
    return path


def draw_frame(dataset, index: int = 0, ax=None, frame: str = "lab", overlay_flux: bool = False):
    """Draw frame ``index`` of a stored trajectory on ``ax`` (a new figure if None); returns the axes.

    The same picture as one frame of :func:`animate`: disks of true diameter coloured by
    their layer in the first frame, the box (at z0(t) in the lab frame), time and z0.
    """
    scene = _Scene(_Frames(dataset, frame), overlay_flux=overlay_flux, ax=ax)
    scene.show_frame(index)
    return scene.ax


def snapshot(dataset, path, index: int = 0, frame: str = "lab", overlay_flux: bool = False, dpi: int = 100) -> Path:
    """Save one frame of the animation as an image (PNG, PDF, ... by the suffix of ``path``)."""
    scene = _Scene(_Frames(dataset, frame), overlay_flux=overlay_flux, dpi=dpi)
    scene.show_frame(index)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    scene.fig.savefig(path, dpi=dpi)
    return path
