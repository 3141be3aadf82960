"""Compiled kernels (numba). Nothing outside this package and the contact laws imports numba.

They take NumPy arrays, named records (:mod:`.layout`) and scalars only; see
:mod:`.integrators` for the state layout, the order of one step and the per-model
specialisation (:func:`make_kernels`), :mod:`.forces` for the paper's contact law in
its fast form, :mod:`.generic` for every other model, :mod:`.drive` for the field of
the shaken frame and :mod:`.neighbours` for the cell/Verlet list.
"""

from vibrobed import _jit  # noqa: F401  (sets the kernel cache before any kernel is defined)
from vibrobed.engines.soft.kernels.integrators import INTEGRATORS, OBS_EVERY, TINY, make_kernels  # noqa: E402
from vibrobed.engines.soft.kernels.layout import ERROR_TEXT, REPORT, Error, Grains, Lists, Params, new_lists  # noqa: E402

__all__ = ["ERROR_TEXT", "INTEGRATORS", "OBS_EVERY", "REPORT", "TINY", "Error", "Grains", "Lists", "Params",
           "make_kernels", "new_lists"]
