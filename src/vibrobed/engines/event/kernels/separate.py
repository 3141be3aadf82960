"""Turning a settled soft bed into a hard-disk configuration (no overlaps)."""

from __future__ import annotations

import math

import numpy as np

from vibrobed._jit import njit


@njit(cache=True)
def _cells(pos, side, head, nxt, nx, nz):
    """Bin the grains into square cells of ``side`` [mm] (linked lists ``head``/``nxt``; clamped at the edges)."""
    head[:] = -1
    for i in range(pos.shape[0]):
        cx = min(max(int(math.floor(pos[i, 0] / side)), 0), nx - 1)
        cz = min(max(int(math.floor(pos[i, 1] / side)), 0), nz - 1)
        c = cz * nx + cx
        nxt[i] = head[c]
        head[c] = i


@njit(cache=True)
def separate_kernel(pos, d, width, gap, tol, max_sweeps):
    """Push apart, in sweeps, every pair closer than d + gap − tol and every grain closer than (d + gap)/2 to the
    bottom or a side wall, each grain of a pair by half the shortfall. A row of L/d0 grains fits only exactly
    (the paper's box is 13 d0 wide), so the pairs are accepted within ``tol`` [mm]. Returns True when a sweep
    found nothing to move.

    Each sweep visits the pairs in the order of the plain double loop (i ascending, then j > i ascending), but
    only those in the 3 × 3 cells around i: cells of side d + gap + margin, binned at the start of the sweep, find
    every pair that can be closer than d + gap while no grain has moved more than margin/2 since. A grain that
    moves further ends the sweep's use of the cells: the rest of the sweep compares every pair, as the double loop
    does. So the result is the double loop's, at O(N) per sweep for a settled bed."""
    n = pos.shape[0]
    target = d + gap
    lo = 0.5 * target
    hi = width - 0.5 * target
    margin = 0.1 * target
    side = target + margin
    nx = max(1, int(math.floor(width / side)))
    side_x = width / nx if width / nx >= side else side
    head = np.empty(1, np.int64)
    nxt = np.empty(n, np.int64)
    ref = np.empty((n, 2))
    cand = np.empty(n, np.int64)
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
        ztop = 0.0
        for i in range(n):
            ztop = max(ztop, pos[i, 1])
        nz = int(math.floor(ztop / side_x)) + 1
        if head.size < nx * nz:
            head = np.empty(nx * nz, np.int64)
        _cells(pos, side_x, head, nxt, nx, nz)
        ref[:, :] = pos
        cells_ok = True
        for i in range(n):
            # the candidates j > i, ascending: from the cells while they hold; once a grain has moved too far,
            # every j after the last one compared (the double loop's own order)
            m = 0
            if cells_ok:
                cx = min(max(int(math.floor(ref[i, 0] / side_x)), 0), nx - 1)
                cz = min(max(int(math.floor(ref[i, 1] / side_x)), 0), nz - 1)
                for jz in range(max(cz - 1, 0), min(cz + 2, nz)):
                    for jx in range(max(cx - 1, 0), min(cx + 2, nx)):
                        j = head[jz * nx + jx]
                        while j >= 0:
                            if j > i:
                                k = m
                                while k > 0 and cand[k - 1] > j:  # insertion: keep ascending
                                    cand[k] = cand[k - 1]
                                    k -= 1
                                cand[k] = j
                                m += 1
                            j = nxt[j]
            q = 0
            j = i
            while True:
                if cells_ok:
                    if q >= m:
                        break
                    j = cand[q]
                    q += 1
                else:
                    j += 1
                    if j >= n:
                        break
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
                    for g in (i, j):
                        ddx = pos[g, 0] - ref[g, 0]
                        ddz = pos[g, 1] - ref[g, 1]
                        if ddx * ddx + ddz * ddz > 0.25 * margin * margin:
                            cells_ok = False
        if not moved:
            return True
    return False
