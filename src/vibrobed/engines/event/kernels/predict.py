"""Prediction: a grain's next event (a collision, a wall, a cell crossing, or a recheck after the horizon).

A flying pair moves relative to itself on a straight line (the common acceleration cancels), so its collision
time is the smaller root of |Δr + Δv τ|² = d² (:func:`pair_time`), taken only while the pair approaches; the side
walls and the vertical cell edges are linear in time; the bottom, the horizontal cell edges and a resting
neighbour are root searches (:mod:`.roots`). Every search looks at the 3 × 3 cells around the grain only
(docs/event-engine.md, "Free flight and collision times" and "Event queue and cells"). ``p`` is a ``PARAMS``
record (:mod:`.layout`); every function returns an ``ERR_*`` code.
"""

from __future__ import annotations

import math

from vibrobed._jit import njit
from vibrobed.engines.event.kernels.flight import flight, flight_z, phase
from vibrobed.engines.event.kernels.layout import (
    ERR_NONE,
    ERR_OVERLAP,
    ERR_ROOT,
    ERR_TIME,
    EV_BOTTOM,
    EV_CELL_X,
    EV_CELL_Z,
    EV_LEFT,
    EV_NONE,
    EV_PAIR,
    EV_RECHECK,
    EV_RIGHT,
    ROUNDOFF,
    ST_REST,
    ST_T0,
    ST_VX,
    ST_X,
    ST_Z,
)
from vibrobed.engines.event.kernels.queue import heap_fix
from vibrobed.engines.event.kernels.roots import first_root, pair_root


@njit(cache=True)
def pair_time(xi, zi, vxi, vzi, xj, zj, vxj, vzj, d2, tol):
    """Time [cs] until grains i and j touch (inf: never); −1 for an overlap beyond ``tol`` [mm²]."""
    dx = xj - xi
    dz = zj - zi
    dvx = vxj - vxi
    dvz = vzj - vzi
    b = dx * dvx + dz * dvz
    cc = dx * dx + dz * dz - d2
    if cc <= 0.0:
        # in contact (within round-off): an approach only beyond the round-off of b, or the same pair would
        # be found touching again and again at one instant (two grains that rest on each other and fly off
        # together at the lift-off, then are nudged)
        if b >= -ROUNDOFF * math.sqrt(d2) * (abs(vxi) + abs(vzi) + abs(vxj) + abs(vzj)):
            return math.inf
        if cc < -tol:
            return -1.0
        return 0.0
    if b >= 0.0:
        return math.inf
    vv = dvx * dvx + dvz * dvz
    disc = b * b - vv * cc
    if disc <= 0.0:
        return math.inf
    return cc / (-b + math.sqrt(disc))


@njit(cache=True)
def predict_rest(i, t, st, cx, cz, head, nxt, evt, ekind, epart, ecount, count, p):
    """A resting grain's next event: its first contact with a flying neighbour k, searched up to k's own next
    event (k predicts again then, this grain included, and stays in its cell row until then)."""
    nx = p.nx
    nz = p.nz
    xi = st[i, ST_X]
    zi = st[i, ST_Z]
    horizon = p.horizon
    best = math.inf
    kind = EV_NONE
    part = -1
    pc = 0
    for ddz in range(-1, 2):
        jz = cz[i] + ddz
        if jz < 0 or jz >= nz:
            continue
        for ddx in range(-1, 2):
            jx = cx[i] + ddx
            if jx < 0 or jx >= nx:
                continue
            k = head[jz * nx + jx]
            while k >= 0:
                if k != i and st[k, ST_REST] == 0.0:
                    t_lim = min(evt[k], t + horizon, t + best)
                    if t_lim > t:
                        tr, stat = pair_root(st, k, xi, zi, t, t_lim, p)
                        if stat:
                            return ERR_ROOT
                        if tr < 0.0:
                            epart[i] = k
                            return ERR_OVERLAP
                        if tr < t_lim:
                            best, kind, part, pc = tr - t, EV_PAIR, k, count[k]
                k = nxt[k]
    evt[i] = t + best
    ekind[i] = kind
    epart[i] = part
    ecount[i] = pc
    return ERR_NONE


@njit(cache=True)
def predict(i, t, st, cx, cz, head, nxt, evt, ekind, epart, ecount, count, rbuf, p):
    """Find grain i's next event after t (state of every grain valid at t). Returns an error code.

    A flying grain's pairs with flying grains are roots of a quadratic; with resting grains, :func:`pair_root`,
    searched last, up to the earliest event already found (so the grain stays in its cell row). A resting grain
    has no event of its own but its contacts with the flying neighbours (:func:`predict_rest`). ``rbuf``: scratch
    for the resting neighbours (N)."""
    if st[i, ST_REST] != 0.0:
        return predict_rest(i, t, st, cx, cz, head, nxt, evt, ekind, epart, ecount, count, p)
    nx = p.nx
    nz = p.nz
    cw = p.cell_w
    ch = p.cell_h
    mg = p.cell_margin
    r = p.radius
    xi, zi, vxi, vzi = flight(st, i, t, p)
    best = math.inf
    kind = EV_NONE
    part = -1
    pc = 0
    ix = cx[i]
    iz = cz[i]
    # horizontal cell crossing and side walls (linear in time)
    if vxi > 0.0:
        if ix < nx - 1:
            dt = ((ix + 1) * cw + mg - xi) / vxi
            if dt < best:
                best, kind, part = dt, EV_CELL_X, 1
        else:
            dt = (p.width - r - xi) / vxi
            if dt < best:
                best, kind, part = dt, EV_RIGHT, -1
    elif vxi < 0.0:
        if ix > 0:
            dt = (ix * cw - mg - xi) / vxi
            if dt < best:
                best, kind, part = dt, EV_CELL_X, -1
        else:
            dt = (r - xi) / vxi
            if dt < best:
                best, kind, part = dt, EV_LEFT, -1
    if best < 0.0:
        best = 0.0
    # pairs in the 3 × 3 neighbouring cells
    d2 = p.diam * p.diam
    tol2 = 2.0 * p.diam * p.overlap_tol
    ph = phase(t, p)
    s = math.sin(ph)
    c = math.cos(ph)
    n_rest = 0
    for ddz in range(-1, 2):
        jz = iz + ddz
        if jz < 0 or jz >= nz:
            continue
        for ddx in range(-1, 2):
            jx = ix + ddx
            if jx < 0 or jx >= nx:
                continue
            j = head[jz * nx + jx]
            while j >= 0:
                if j != i and st[j, ST_REST] != 0.0:
                    rbuf[n_rest] = j  # searched below, in this order, once the vertical events bound the search
                    n_rest += 1
                elif j != i:
                    zj, vzj = flight_z(st, j, t, s, c, p)
                    xj = st[j, ST_X] + st[j, ST_VX] * (t - st[j, ST_T0])
                    dt = pair_time(xi, zi, vxi, vzi, xj, zj, st[j, ST_VX], vzj, d2, tol2)
                    if dt < 0.0:
                        epart[i] = j
                        return ERR_OVERLAP
                    if dt < best:
                        best, kind, part, pc = dt, EV_PAIR, j, count[j]
                j = nxt[j]
    # vertical: the bottom (row 0) and the cell edges, by the root finder, no further than best
    horizon = p.horizon
    t_lim = t + (best if best < horizon else horizon)
    if iz == 0:
        tb, stat = first_root(st, i, t, r, 1.0, t_lim, p)
        if stat:
            return ERR_ROOT
        if tb < t_lim:
            best, kind, part = tb - t, EV_BOTTOM, -1
            t_lim = tb
    else:
        tb, stat = first_root(st, i, t, iz * ch - mg, 1.0, t_lim, p)
        if stat:
            return ERR_ROOT
        if tb < t_lim:
            best, kind, part = tb - t, EV_CELL_Z, -1
            t_lim = tb
    if iz < nz - 1:
        tb, stat = first_root(st, i, t, (iz + 1) * ch + mg, -1.0, t_lim, p)
        if stat:
            return ERR_ROOT
        if tb < t_lim:
            best, kind, part = tb - t, EV_CELL_Z, 1
            t_lim = tb
    # resting neighbours: the grain accelerates towards them, so a root search, up to the earliest event so far
    for m in range(n_rest):
        j = rbuf[m]
        tr, stat = pair_root(st, i, st[j, ST_X], st[j, ST_Z], t, t_lim, p)
        if stat:
            return ERR_ROOT
        if tr < 0.0:
            epart[i] = j
            return ERR_OVERLAP
        if tr < t_lim:
            best, kind, part, pc = tr - t, EV_PAIR, j, count[j]
            t_lim = tr
    if best > horizon:
        best, kind, part = horizon, EV_RECHECK, -1
    if not best >= 0.0:
        return ERR_TIME
    evt[i] = t + best
    ekind[i] = kind
    epart[i] = part
    ecount[i] = pc
    return ERR_NONE


@njit(cache=True)
def build_queue(t, st, cx, cz, head, nxt, evt, ekind, epart, ecount, count, rbuf, heap, hpos, p):
    """Predict every grain's next event at t (flying grains first: a resting grain's search stops at its
    flying neighbours' events) and order the heap. Returns (error code, grain)."""
    n = st.shape[0]
    for sweep in range(2):
        for i in range(n):
            if (st[i, ST_REST] != 0.0) == (sweep == 1):
                code = predict(i, t, st, cx, cz, head, nxt, evt, ekind, epart, ecount, count, rbuf, p)
                if code:
                    return code, i
    for k in range(n):
        heap[k] = k
        hpos[k] = k
    for k in range(n):  # insert one by one
        heap_fix(heap, hpos, evt, k, k + 1)
    return ERR_NONE, -1
