"""O(N) neighbour search: a cell list that builds a Verlet (pair) list with a skin.

The pair list holds every pair closer than ``d0 + skin``; it stays valid until some
grain has moved more than ``skin/2`` since the build. Cells are squares of side at
least ``d0 + skin`` spanning the box width and the grains' current height range.
When the grains spread so high that the grid would exceed the capacity of
``head``, the vertical cell index is clamped into the top row: clamping is
1-Lipschitz, so two grains in neighbouring true cells stay in neighbouring
(or the same) clamped cells and no pair is lost; the only cost is a crowded top row
of a dilute gas.

Pairs come out in a fixed order determined by the positions alone, so a run is
reproducible bit for bit whenever lists are built at the same steps.
"""

from __future__ import annotations

import math

from vibrobed._jit import njit


@njit(cache=True, error_model="numpy", inline="always")
def _cell_index(f, n):
    """floor(f) clamped to 0 .. n − 1, with NaN and ±inf mapped into range."""
    if not f > 0.0:
        return 0
    if f >= n - 1:
        return n - 1
    return int(f)


@njit(cache=True, error_model="numpy")
def build_pairs(x, z, width, cutoff, head, nxt, pi, pj, ref):
    """Fill (pi, pj) with the pairs closer than ``cutoff``; store reference positions.

    Returns the number of pairs found; a value above ``pi.size`` means the capacity
    was exceeded (only the first ``pi.size`` were stored).
    """
    n = x.size
    ncx = max(1, int(width / cutoff))
    hx = width / ncx
    zmin = math.inf
    zmax = -math.inf
    for i in range(n):  # finite heights only: a NaN must not reach a cell index
        if abs(z[i]) < 1e12:
            zmin = min(zmin, z[i])
            zmax = max(zmax, z[i])
    if zmin > zmax:
        zmin = zmax = 0.0
    cap = head.size
    ncz = min(int((zmax - zmin) / cutoff) + 1, max(1, cap // ncx))
    for c in range(ncx * ncz):
        head[c] = -1
    for i in range(n):
        cx = _cell_index(x[i] / hx, ncx)
        cz = _cell_index((z[i] - zmin) / cutoff, ncz)
        c = cz * ncx + cx
        nxt[i] = head[c]
        head[c] = i
        ref[0, i] = x[i]
        ref[1, i] = z[i]
    cut2 = cutoff * cutoff
    npairs = 0
    cap_pairs = pi.size
    for cz in range(ncz):
        for cx in range(ncx):
            i = head[cz * ncx + cx]
            while i >= 0:
                xi = x[i]
                zi = z[i]
                # same cell (later in the chain), then the half stencil:
                # (+1, 0), (−1, +1), (0, +1), (+1, +1)
                for s in range(5):
                    if s == 0:
                        j = nxt[i]
                    else:
                        ox = 1 if s == 1 else s - 3
                        oz = 0 if s == 1 else 1
                        qx = cx + ox
                        qz = cz + oz
                        if qx < 0 or qx >= ncx or qz >= ncz:
                            continue
                        j = head[qz * ncx + qx]
                    while j >= 0:
                        dx = x[j] - xi
                        dz = z[j] - zi
                        if dx * dx + dz * dz < cut2:
                            if npairs < cap_pairs:
                                pi[npairs] = i
                                pj[npairs] = j
                            npairs += 1
                        j = nxt[j]
                i = nxt[i]
    return npairs
