"""Observables: Taguchi's flux field J̃(r) and convection strength J, and σ.

Each analysis follows one contract: construct with its parameters, ``compute(...)``
(or ``update``) accumulates, results are properties that raise until something was
accumulated.
"""

from __future__ import annotations

import math

import numpy as np


class NotComputedError(RuntimeError):
    """A result was asked for before any sample was accumulated."""


class FluxField:
    """Flux field J̃(r) (paper Eq. 7) and convection strength J (Eq. 8).

    The box is cut into square cells of side ``cell_size`` [mm], indexed by integer
    coordinates (ix, iz) = floor(x / s), floor(z / s) from the bottom-left corner.
    For each sampling interval Δt every grain whose cell changed between t − Δt and
    t adds ½ × (new cell − old cell) — its displacement in integer cell coordinates,
    as Eq. 7 is written — to both its old and its new cell. J̃ is that sum averaged
    over the samples, in cells per sample; ``J = sqrt(Σ_r |J̃(r)|²)``.

    The variant ``field_mm`` / ``J_mm`` adds ½ × the real displacement [mm] instead.

    Parameters
    ----------
    width : box width L [mm]; cells in x run 0 .. ceil(L/s) − 1.
    cell_size : s [mm] (paper: d0).
    """

    def __init__(self, width: float, cell_size: float):
        if not (cell_size > 0 and width > 0):
            raise ValueError("width and cell_size must be > 0")
        self.width = float(width)
        self.cell_size = float(cell_size)
        self.nx = max(1, math.ceil(self.width / self.cell_size - 1e-9))
        self._sum = np.zeros((2, self.nx, 1))
        self._sum_mm = np.zeros((2, self.nx, 1))
        self.samples = 0
        self.crossings = 0

    def cells(self, positions) -> np.ndarray:
        """(N, 2) integer cell coordinates of (N, 2) positions [mm]."""
        p = np.asarray(positions, dtype=np.float64)
        c = np.floor(p / self.cell_size).astype(np.int64)
        c[:, 0] = np.clip(c[:, 0], 0, self.nx - 1)
        c[:, 1] = np.maximum(c[:, 1], 0)
        return c

    def _grow(self, nz: int) -> None:
        if nz > self._sum.shape[2]:
            pad = ((0, 0), (0, 0), (0, nz - self._sum.shape[2]))
            self._sum = np.pad(self._sum, pad)
            self._sum_mm = np.pad(self._sum_mm, pad)

    def update(self, old_positions, new_positions) -> None:
        """Accumulate one sample: the grains' positions at t − Δt and at t [mm]."""
        old = np.asarray(old_positions, dtype=np.float64)
        new = np.asarray(new_positions, dtype=np.float64)
        if old.shape != new.shape or old.ndim != 2 or old.shape[1] != 2:
            raise ValueError("old and new positions must both have shape (N, 2)")
        c_old = self.cells(old)
        c_new = self.cells(new)
        moved = np.any(c_old != c_new, axis=1)
        self.samples += 1
        if not moved.any():
            return
        self.crossings += int(moved.sum())
        self._grow(int(max(c_old[:, 1].max(), c_new[:, 1].max())) + 1)
        half_cells = 0.5 * (c_new[moved] - c_old[moved]).astype(np.float64)
        half_mm = 0.5 * (new[moved] - old[moved])
        for cell in (c_old[moved], c_new[moved]):
            for comp in range(2):
                np.add.at(self._sum[comp], (cell[:, 0], cell[:, 1]), half_cells[:, comp])
                np.add.at(self._sum_mm[comp], (cell[:, 0], cell[:, 1]), half_mm[:, comp])

    def _need(self) -> None:
        if self.samples == 0:
            raise NotComputedError("no flux sample accumulated yet")

    @property
    def field(self) -> np.ndarray:
        """J̃ as an array (2, nx, nz): components (x, z) per cell [cells per sample]."""
        self._need()
        return self._sum / self.samples

    @property
    def field_mm(self) -> np.ndarray:
        """The real-displacement variant of J̃ [mm per sample]."""
        self._need()
        return self._sum_mm / self.samples

    @property
    def J(self) -> float:
        """Convection strength ``J = sqrt(Σ_r |J̃(r)|²)`` (Eq. 8) [cells per sample]."""
        return float(np.sqrt(np.sum(self.field**2)))

    @property
    def J_mm(self) -> float:
        return float(np.sqrt(np.sum(self.field_mm**2)))

    def cell_centres(self) -> tuple[np.ndarray, np.ndarray]:
        """Cell-centre coordinates (x [nx], z [nz]) [mm]."""
        nz = self._sum.shape[2]
        return (np.arange(self.nx) + 0.5) * self.cell_size, (np.arange(nz) + 0.5) * self.cell_size

    def state(self) -> dict:
        return {"sum": self._sum.copy(), "sum_mm": self._sum_mm.copy(), "samples": self.samples, "crossings": self.crossings}

    def set_state(self, s: dict) -> None:
        self._sum = np.array(s["sum"], dtype=np.float64)
        self._sum_mm = np.array(s["sum_mm"], dtype=np.float64)
        self.samples = int(s["samples"])
        self.crossings = int(s["crossings"])


def detachment_ratio(h_cm: float, h_cm0: float, width: float, n: int, diameter: float, v0: float, t_c: float) -> float:
    """σ = (h_cm − h_cm0) L / (N d0 v0 t_c) (paper Eq. 10): free-flight time over t_c."""
    if v0 <= 0 or t_c <= 0:
        return math.nan
    return (h_cm - h_cm0) * width / (n * diameter * v0 * t_c)


def block_sums(blocks: list[FluxField], whole: FluxField) -> tuple[np.ndarray, np.ndarray]:
    """The blocks' flux sums on the whole field's cell grid, (B, 2, nx, nz) [cells], and their samples (B,)."""
    nz = whole.state()["sum"].shape[2]
    out = np.zeros((len(blocks), 2, whole.nx, nz))
    for i, b in enumerate(blocks):
        s = b.state()["sum"]
        out[i, :, :, : s.shape[2]] = s
    return out, np.array([b.samples for b in blocks], dtype=np.float64)
