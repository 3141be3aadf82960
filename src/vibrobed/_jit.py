"""Where compiled kernels are cached (numba), set once before any kernel is defined.

numba invalidates a cached function when its own file changes, not when a function it
calls (in another file) does; keying the cache directory on a hash of all kernel
sources (the engines' ``kernels/`` and the contact laws in ``contact/``) makes any change recompile
everything. Modules that define kernels import ``njit`` from here, and ``variant_njit`` for a kernel specialised by
closure.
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


def variant_njit(tag: str, **options):
    """``njit(cache=True, **options)`` for a kernel specialised by closure, named after its specialisation ``tag``.

    numba names a compiled function by its qualified name and a per-process counter, so two processes can give the
    same symbol to two specialisations of one closure (say, a Gear pass with and without rotation); a third
    process that loads both from the cache then calls one body for the other (numba issue #10486). A name per
    specialisation keeps their symbols, and their cache files, apart. Names do not enter the arithmetic."""

    def wrap(fn):
        fn.__name__ = f"{fn.__name__}_{tag}"
        fn.__qualname__ = f"{fn.__qualname__}_{tag}"
        return njit(cache=True, **options)(fn)

    return wrap


__all__ = ["njit", "variant_njit"]
