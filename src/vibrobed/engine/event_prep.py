"""Turning a settled soft bed into a hard-disk configuration (no overlaps)."""

from __future__ import annotations

import math

from .._jit import njit


@njit(cache=True)
def separate_kernel(pos, d, width, gap, tol, max_sweeps):
    """Push apart, in sweeps, every pair closer than d + gap − tol and every grain closer than (d + gap)/2 to the
    bottom or a side wall, each grain of a pair by half the shortfall. O(N²) per sweep: meant for the preparation
    of a bed, once. A row of L/d0 grains fits only exactly (the paper's box is 13 d0 wide), so the pairs are
    accepted within ``tol`` [mm]. Returns True when a sweep found nothing to move."""
    n = pos.shape[0]
    target = d + gap
    lo = 0.5 * target
    hi = width - 0.5 * target
    for _ in range(max_sweeps):
        moved = False
        for i in range(n):
            if pos[i, 1] < lo:
                pos[i, 1] = lo
                moved = True
            if pos[i, 0] < lo:
                pos[i, 0] = lo
                moved = True
            if pos[i, 0] > hi:
                pos[i, 0] = hi
                moved = True
        for i in range(n):
            for j in range(i + 1, n):
                dx = pos[j, 0] - pos[i, 0]
                dz = pos[j, 1] - pos[i, 1]
                r2 = dx * dx + dz * dz
                if r2 < (target - tol) * (target - tol):
                    r = math.sqrt(r2)
                    if r == 0.0:
                        dx, dz, r = 0.0, 1.0, 1.0
                    push = 0.5 * (target - r)
                    ux = dx / r
                    uz = dz / r
                    pos[i, 0] -= push * ux
                    pos[i, 1] -= push * uz
                    pos[j, 0] += push * ux
                    pos[j, 1] += push * uz
                    moved = True
        if not moved:
            return True
    return False
