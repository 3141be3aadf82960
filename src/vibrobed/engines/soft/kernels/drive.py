"""The vibration as the container frame sees it: one uniform, time-dependent field.

In the frame of a box moving as z0(t) = A0 sin(ω t) every grain feels
g_eff(t) = −g + A0 ω² sin(ω t) (vertical); evaluated here only.
"""

import math

from vibrobed._jit import njit


@njit(cache=True, error_model="numpy", inline="always")
def g_eff(p, t):
    """Vertical acceleration of the container frame at time ``t`` [mm/cs²] (``p``: :class:`.layout.Params`)."""
    return -p.grav + p.acc_amp * math.sin(p.omega * t)
