"""Compiled kernels (numba). Nothing outside this package imports numba.

They take NumPy arrays and scalars only; see :mod:`.integrators` for the state
layout and the order of one step, :mod:`.forces` for the contact law and
:mod:`.neighbours` for the cell/Verlet list.
"""

import hashlib
import os
from pathlib import Path

import numba


def _cache_dir() -> str:
    """Compiled kernels are cached per version of the kernel sources.

    numba invalidates a cached function when its own file changes, not when a
    function it calls (in another file) does; keying the cache directory on a hash
    of all engine sources makes any change recompile everything.
    """
    h = hashlib.sha256()
    for f in sorted(Path(__file__).parent.glob("*.py")):
        h.update(f.read_bytes())
    base = os.environ.get("NUMBA_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache"), "vibrobed", "numba"
    )
    return os.path.join(base, h.hexdigest()[:16])


numba.config.CACHE_DIR = _cache_dir()

from .forces import N_PRM, P_ACC_AMP, P_CLIP, P_DIAM, P_DN, P_DT, P_G, P_K, P_OMEGA, P_SKIN, P_WALL, P_WIDTH  # noqa: E402
from .integrators import N_INFO, TINY, accelerations_at, gear5_run, verlet_run  # noqa: E402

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
