"""Resting contacts: a grain comes to rest on its support, wakes with it, and is found held from below.

A resting grain is fixed in the container frame, its velocity zero: the t_c → 0 limit of a soft contact that
does not open, whose viscous tangential friction (D_t ∝ 1/t_c) stops the sliding as well. The rules of when a
grain comes to rest, bounces off the resting bed or wakes it are in
:func:`~vibrobed.engines.event.kernels.loop.run_events` (docs/event-engine.md, "Resting contacts").
``p`` is a ``PARAMS`` record (:mod:`.layout`).
"""

from __future__ import annotations

from vibrobed._jit import njit
from vibrobed.engines.event.kernels.flight import move_to
from vibrobed.engines.event.kernels.layout import ST_REST, ST_VX, ST_VZ, ST_W, ST_X, ST_Z, TOUCH


@njit(cache=True)
def set_rest(st, i):
    """Grain i comes to rest where it is (fixed in the container frame)."""
    st[i, ST_VX] = 0.0
    st[i, ST_VZ] = 0.0
    st[i, ST_W] = 0.0
    st[i, ST_REST] = 1.0


@njit(cache=True)
def wake_from(q0, t, st, count, cx, cz, head, nxt, woken, p):
    """Grain q0 (resting) starts flying at rest, and so does every resting grain that rests on it, on them, …
    (centres closer than d (1 + TOUCH) + M t_c², the upper one resting on the lower). Returns how many woke (in
    ``woken``)."""
    nx = p.nx
    nz = p.nz
    # the farthest a grain can rest from its support: TOUCH, or the gap |a| t_c² within which it counts as held
    lim = (p.diam * (1.0 + TOUCH) + p.acc_bound * p.tc * p.tc) ** 2
    move_to(st, q0, t, p)
    st[q0, ST_REST] = 0.0
    count[q0] += 1
    woken[0] = q0
    nw = 1
    m = 0
    while m < nw:
        q = woken[m]
        m += 1
        for ddz in range(0, 2):
            jz = cz[q] + ddz
            if jz >= nz:
                continue
            for ddx in range(-1, 2):
                jx = cx[q] + ddx
                if jx < 0 or jx >= nx:
                    continue
                k = head[jz * nx + jx]
                while k >= 0:
                    if st[k, ST_REST] != 0.0 and st[k, ST_Z] > st[q, ST_Z]:
                        dx = st[k, ST_X] - st[q, ST_X]
                        dz = st[k, ST_Z] - st[q, ST_Z]
                        if dx * dx + dz * dz < lim:
                            move_to(st, k, t, p)  # its record at t, still at rest
                            st[k, ST_REST] = 0.0
                            count[k] += 1
                            woken[nw] = k
                            nw += 1
                    k = nxt[k]
    return nw


@njit(cache=True)
def supported(f, s, gap, st, cx, cz, head, nxt, p):
    """Whether flying grain f is held from below: within ``gap`` [mm] of the bottom, or of a resting grain other
    than s below it."""
    if st[f, ST_Z] - p.radius <= gap:
        return True
    nx = p.nx
    lim = (p.diam + gap) ** 2
    for ddz in range(-1, 1):
        jz = cz[f] + ddz
        if jz < 0:
            continue
        for ddx in range(-1, 2):
            jx = cx[f] + ddx
            if jx < 0 or jx >= nx:
                continue
            k = head[jz * nx + jx]
            while k >= 0:
                if k != s and k != f and st[k, ST_REST] != 0.0 and st[k, ST_Z] < st[f, ST_Z]:
                    dx = st[k, ST_X] - st[f, ST_X]
                    dz = st[k, ST_Z] - st[f, ST_Z]
                    if dx * dx + dz * dz < lim:
                        return True
                k = nxt[k]
    return False
