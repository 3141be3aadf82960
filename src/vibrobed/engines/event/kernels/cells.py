"""Cell lists of the event engine: square cells of side ≥ d + 2 × cell_margin, one doubly linked list each.

``head[c]`` is the first grain of cell c = cz · nx + cx, ``nxt``/``prv`` link the grains of a cell, ``cell[i]``
is grain i's cell. A grain changes cell by a cell-crossing event when it is ``cell_margin`` [mm] beyond an edge
(hysteresis: a grain grazing an edge never flips between two cells at one instant), so every prediction looks at
the 3 × 3 cells around a grain only (docs/event-engine.md, "Event queue and cells").
"""

from __future__ import annotations

import math

from vibrobed._jit import njit
from vibrobed.engines.event.kernels.layout import ST_X, ST_Z


@njit(cache=True)
def cell_insert(head, nxt, prv, cell, i, c):
    """Put grain i at the head of cell c's list."""
    cell[i] = c
    prv[i] = -1
    nxt[i] = head[c]
    if head[c] >= 0:
        prv[head[c]] = i
    head[c] = i


@njit(cache=True)
def cell_remove(head, nxt, prv, cell, i):
    """Take grain i out of its cell's list."""
    c = cell[i]
    if prv[i] >= 0:
        nxt[prv[i]] = nxt[i]
    else:
        head[c] = nxt[i]
    if nxt[i] >= 0:
        prv[nxt[i]] = prv[i]
    nxt[i] = -1
    prv[i] = -1


@njit(cache=True)
def place_in_cells(st, cx, cz, head, nxt, prv, cell, p):
    """Put every grain in the cell of its position (cx = ⌊x/cell_w⌋, cz = ⌊z/cell_h⌋, clamped to the grid)."""
    nx = p.nx
    nz = p.nz
    head[:] = -1
    for i in range(st.shape[0]):
        ix = int(math.floor(st[i, ST_X] / p.cell_w))
        iz = int(math.floor(st[i, ST_Z] / p.cell_h))
        ix = min(max(ix, 0), nx - 1)
        iz = min(max(iz, 0), nz - 1)
        cx[i] = ix
        cz[i] = iz
        cell_insert(head, nxt, prv, cell, i, iz * nx + ix)
