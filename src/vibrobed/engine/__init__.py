"""Compiled kernels (numba). Nothing outside this package imports numba.

They take NumPy arrays and scalars only; see :mod:`.integrators` for the state
layout and the order of one step, :mod:`.forces` for the contact law and
:mod:`.neighbours` for the cell/Verlet list.
"""

from .forces import N_PRM, P_ACC_AMP, P_CLIP, P_DIAM, P_DN, P_DT, P_G, P_K, P_OMEGA, P_SKIN, P_WALL, P_WIDTH
from .integrators import N_INFO, TINY, accelerations_at, gear5_run, verlet_run

INTEGRATORS = {"gear5": gear5_run, "verlet": verlet_run}

__all__ = [
    "INTEGRATORS",
    "N_INFO",
    "N_PRM",
    "P_ACC_AMP",
    "P_CLIP",
    "P_DIAM",
    "P_DN",
    "P_DT",
    "P_G",
    "P_K",
    "P_OMEGA",
    "P_SKIN",
    "P_WALL",
    "P_WIDTH",
    "TINY",
    "accelerations_at",
    "gear5_run",
    "verlet_run",
]
