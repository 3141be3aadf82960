"""Where compiled kernels are cached (numba), set once before any kernel is defined.

numba invalidates a cached function when its own file changes, not when a function it
calls (in another file) does; keying the cache directory on a hash of all kernel
sources (the engines' ``kernels/`` and the contact laws in ``contact/``) makes any change recompile
everything. Modules that define kernels import ``njit`` from here.
"""

import hashlib
import os
from pathlib import Path

import numba
from numba import njit

_ROOT = Path(__file__).parent


def _cache_dir() -> str:
    h = hashlib.sha256()
    for folder in ("engines", "contact"):
        for f in sorted((_ROOT / folder).rglob("*.py")):
            h.update(f.read_bytes())
    base = os.environ.get("NUMBA_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache"), "vibrobed", "numba"
    )
    return os.path.join(base, h.hexdigest()[:16])


numba.config.CACHE_DIR = _cache_dir()

__all__ = ["njit"]
