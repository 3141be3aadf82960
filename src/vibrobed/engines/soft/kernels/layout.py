"""Named records shared by Python and the kernels: parameters, lists, report, error codes.

The kernels take these records (numba reads namedtuples of scalars and of arrays, and
structured arrays), never positional slots.

* :class:`Params` — every constant of a step, per unit grain mass m0 (a namedtuple of floats).
* :class:`Lists` — the Verlet pair list, its cell-list scratch, the wall candidates and the
  per-contact history (namedtuple of arrays; counters are 1-element arrays so the kernel
  can update them).
* :class:`Grains` — per-grain radius, inverse mass and inverse moment of inertia.
* ``REPORT`` — the structured dtype a kernel fills after a chunk.
"""

from __future__ import annotations

from collections import namedtuple
from enum import IntEnum

import numpy as np


class Error(IntEnum):
    """Why a kernel stopped (``report.status``)."""

    NONE = 0
    NAN = 1
    SIDE_WALL = 2
    BOTTOM = 3
    OVERLAP = 4
    CAPACITY = 5


ERR_NONE, ERR_NAN, ERR_SIDE_WALL, ERR_BOTTOM, ERR_OVERLAP, ERR_CAPACITY = (int(e) for e in Error)

ERROR_TEXT = {
    Error.NAN: "position became NaN or infinite",
    Error.SIDE_WALL: "went through a lateral wall",
    Error.BOTTOM: "went through the bottom",
    Error.OVERLAP: "overlaps another grain by more than half their contact distance",
    Error.CAPACITY: "has too many neighbours (neighbour-list capacity exceeded; grains collapsed onto each other)",
}

Params = namedtuple(
    "Params",
    [
        "kn",  # pair normal stiffness of a d0 pair [cs⁻², or the law's unit per m0]
        "kn_wall",  # wall normal stiffness of a d0 grain
        "k2_ratio",  # unloading/loading stiffness (Walton–Braun), else 1
        "cn",  # pair normal dashpot constant (the law's meaning)
        "cn_wall",  # bottom normal dashpot constant
        "ct",  # pair tangential dashpot constant
        "ct_wall",  # bottom tangential dashpot constant
        "side_factor",  # lateral walls multiply the normal dashpot by this
        "side_factor_t",  # and the tangential dashpot by this (the paper: side_factor)
        "ct_side",  # the lateral walls' tangential dashpot constant, side_factor_t × ct_wall (see forces.wall_forces)
        "friction",  # Coulomb coefficient μ (0 with the viscous tangential law)
        "side_friction",  # the side walls' Coulomb μ_w (used where the kernel's walls bit 0 is set)
        "bottom_friction",  # the bottom's (bit 1)
        "kt_ratio",  # tangential spring / normal stiffness (Coulomb friction)
        "diam",  # reference diameter d0 [mm]
        "width",  # box width L [mm]
        "skin",  # Verlet skin [mm]
        "cutoff",  # pair-list cutoff: largest diameter + skin [mm]
        "floor",  # lower bound of the normal force: −inf (paper) or 0 (clipped)
        "grav",  # g [mm/cs²]
        "acc_amp",  # A0 ω² [mm/cs²]
        "omega",  # ω [cs⁻¹]
        "dt",  # time step [cs] (the friction spring integrates v_t dt)
    ],
)

Lists = namedtuple(
    "Lists",
    [
        "pi", "pj",  # pair list (int32)
        "n_pairs", "rebuilds", "stale",  # 1-element int64 counters; stale != 0: rebuild before the next step
        "ref",  # (2, N) positions at the last rebuild
        "head", "nxt",  # cell-list scratch
        "buf",  # (4, cap) gathered contacts
        "touching", "mask",  # contact indices (int32), contact flags (uint8)
        "cand", "wall_counts",  # wall candidates (left, right, bottom), their counts (3,)
        "hist",  # (2, cap) per-pair history: tangential spring ξ, largest overlap
        "whist",  # (2, 3, N) per-grain history on the left wall, right wall, bottom
        "okey", "ohist",  # rebuild scratch: keys and history of the old list
    ],
)

Grains = namedtuple("Grains", ["rad", "inv_mass", "inv_inertia"])

REPORT = np.dtype([
    ("status", np.int64), ("step", np.int64), ("grain", np.int64), ("other", np.int64),
    ("pair_contacts", np.int64), ("wall_contacts", np.int64), ("done", np.int64), ("rebuilds", np.int64),
])


def new_lists(n: int, cap_pairs: int, n_cells: int) -> Lists:
    i32 = np.int32
    return Lists(
        pi=np.zeros(cap_pairs, i32), pj=np.zeros(cap_pairs, i32),
        n_pairs=np.zeros(1, np.int64), rebuilds=np.zeros(1, np.int64), stale=np.ones(1, np.int64),
        ref=np.zeros((2, n)), head=np.zeros(n_cells, np.int64), nxt=np.zeros(n, np.int64),
        buf=np.zeros((4, cap_pairs)), touching=np.zeros(cap_pairs, i32), mask=np.zeros(cap_pairs, np.uint8),
        cand=np.zeros(3 * n + 3, i32), wall_counts=np.zeros(3, np.int64),
        hist=np.zeros((2, cap_pairs)), whist=np.zeros((2, 3, n)),
        okey=np.zeros(cap_pairs, np.int64), ohist=np.zeros((2, cap_pairs)),
    )
