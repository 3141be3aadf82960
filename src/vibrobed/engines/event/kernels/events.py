"""Compiled kernels of the event-driven hard-disk engine (SPEC §12).

Everything is in the container frame, where every grain feels the same acceleration
``a(t) = −g + A0 ω² sin(ω t)`` vertically and none horizontally. A grain's state is
its reference record ``st[i] = (x, z, vx, vz, t0, sin ω t0, cos ω t0)``; between events
it flies exactly (:func:`flight`):

    x(t)  = x0 + vx τ,                       τ = t − t0
    z(t)  = z0 + vz τ − g τ²/2 − A0 [sin ω t − sin ω t0 − ω τ cos ω t0]
    vz(t) = vz − g τ − A0 ω [cos ω t − cos ω t0]

Pairs move relative to each other on straight lines (the common acceleration cancels), so
a pair's collision time is the smaller root of a quadratic; the side walls are linear in
time; the bottom (and the horizontal edges of the cells) need the first root of
z(t) = level, found by :func:`first_root`, which never misses one (see there).

Event queue: one pending event per grain (time, kind, partner and the partner's
collision counter at prediction time, which invalidates it when the partner has
collided since), in an indexed binary min-heap over grains (ties broken by grain
index). Cells of side ≥ d0 + 2 CELL_MARGIN with cell-crossing events keep each prediction local; a grain
leaves its cell when it is CELL_MARGIN beyond an edge (hysteresis: a grain grazing an edge never flips
between two cells at one instant). The
queue is rebuilt from the state at the start of every :func:`run_events` call, so a run
continued from a saved state repeats the same arithmetic (bit-identical resume).

Parameters ``P`` (float64) and ``IP`` (int64) at the slots named below; ``report``:
[status, pops, grain, other, pair collisions, wall collisions, elastic (TC) collisions
] (int64; events = every event popped, bookkeeping included; the storm cap applies to it),
``rtime[0]`` the time of an error.
"""

from __future__ import annotations

import math

import numpy as np

from vibrobed._jit import njit

# float parameter slots
(P_R, P_D, P_L, P_G, P_A, P_OMEGA, P_TC, P_EPS, P_TAN, P_EPS_B, P_TAN_B, P_EPS_W, P_TAN_W,
 P_CW, P_CH, P_M, P_OVERLAP_TOL, P_SAMPLE_DT, P_HORIZON, P_FTOL, P_HMIN, P_CELL_MARGIN, P_REST) = range(23)
N_P = 23
# int parameter slots
IP_NX, IP_NZ, IP_MAX_EVENTS = range(3)
N_IP = 3
# event kinds
EV_PAIR, EV_BOTTOM, EV_LEFT, EV_RIGHT, EV_CELL_X, EV_CELL_Z, EV_RECHECK, EV_NONE = range(8)
# error codes (report[0])
E_NONE, E_OVERLAP, E_TIME, E_STORM, E_ROOT, E_BELOW = range(6)
ERROR_TEXT = {
    E_OVERLAP: "overlap found (two grains closer than d0 and approaching)",
    E_TIME: "an event time was negative or not finite",
    E_STORM: "event storm: more events than the cap allows (inelastic collapse?)",
    E_ROOT: "the bottom root finder did not converge",
    E_BELOW: "a grain's centre fell below d0/2 above the bottom",
}
# report slots
R_STATUS, R_EVENTS, R_GRAIN, R_OTHER, R_PAIR, R_WALL, R_ELASTIC, R_REST, R_WAKE, R_FIXED = range(10)
N_REPORT = 10
# column of the grain record that marks a resting grain (1.0: at rest on its support, fixed in the container frame)
REST = 7
N_ST = 8
# a grain rests on another when their centres are closer than d (1 + this) and it is the upper one
TOUCH = 1e-6
# relative round-off of a pair's approach rate d·|v| (velocities of size |v| subtracted)
ROUNDOFF = 1e-14
EPS = 2.220446049250313e-16  # float64 machine epsilon
# a flying grain found touching a resting one without approaching it leaves at this × |a| t_c (round-off guard)
SEPARATE = 1e-9
MAX_ROOT_ITER = 100_000


@njit(cache=True, inline="always")
def flight_z(st, i, t, s, c, P):
    """(z, vz) of grain i at time t (s, c = sin ω t, cos ω t); a resting grain stays where it is."""
    if st[i, REST] != 0.0:
        return st[i, 1], 0.0
    tau = t - st[i, 4]
    a = P[P_A]
    w = P[P_OMEGA]
    z = st[i, 1] + st[i, 3] * tau - 0.5 * P[P_G] * tau * tau - a * (s - st[i, 5] - w * tau * st[i, 6])
    vz = st[i, 3] - P[P_G] * tau - a * w * (c - st[i, 6])
    return z, vz


@njit(cache=True)
def flight(st, i, t, P):
    """(x, z, vx, vz) of grain i at time t."""
    w = P[P_OMEGA]
    s = math.sin(w * t)
    c = math.cos(w * t)
    z, vz = flight_z(st, i, t, s, c, P)
    return st[i, 0] + st[i, 2] * (t - st[i, 4]), z, st[i, 2], vz


@njit(cache=True)
def move_to(st, i, t, P):
    """Rewrite grain i's reference record at time t (same trajectory)."""
    w = P[P_OMEGA]
    s = math.sin(w * t)
    c = math.cos(w * t)
    z, vz = flight_z(st, i, t, s, c, P)
    st[i, 0] = st[i, 0] + st[i, 2] * (t - st[i, 4])
    st[i, 1] = z
    st[i, 3] = vz
    st[i, 4] = t
    st[i, 5] = s
    st[i, 6] = c


@njit(cache=True, inline="always")
def _safe_step(f, fp, m):
    """The largest h with f + fp h − m h²/2 ≥ 0 on [0, h] (f < 0 counts as 0; inf when it never falls)."""
    fpos = f if f > 0.0 else 0.0
    if fp >= 0.0:
        return (fp + math.sqrt(fp * fp + 2.0 * m * fpos)) / m if m > 0.0 else math.inf
    return 2.0 * fpos / (-fp + math.sqrt(fp * fp + 2.0 * m * fpos))


@njit(cache=True, inline="always")
def _late_tolerance(ftol, hmin, t, P):
    """The root finders' height tolerance, widened where the clock is late: a flight's A0 sin(ω t) term, taken
    between two times near t, carries round-off up to 2 ε A0 ω t (each argument ω t is rounded by up to ε ω t):
    5.5e-13 mm at t = 834 cs in the paper's box, more than the fixed 1e-13 mm. A grain left on the bottom at the
    lift-off then read as dipping below it and was found there again at the same instant, 10⁸ times. The bound
    is taken at the end of the search's horizon; a function of t alone (a resumed run repeats it), and below
    1e-13 mm before t ≈ 147 cs in the paper's box at α = 2. Where it is the larger, the floor of the step is the
    time in which a graze dips that deep, sqrt(8 tol/M): a grain at rest on the level within that round-off
    (f, f' both noise) otherwise crawled at 1e-10 cs a step past the iteration cap."""
    late = 2.0 * EPS * P[P_A] * P[P_OMEGA] * (abs(t) + P[P_HORIZON])
    if late > ftol:
        return late, max(hmin, math.sqrt(8.0 * late / P[P_M]))
    return ftol, hmin


@njit(cache=True)
def first_root(st, i, t_start, level, sgn, t_max, P):
    """First time t in (t_start, t_max] at which sgn·(z_i(t) − level) reaches 0 from above.

    f(t) = sgn·(z(t) − level) ≥ 0 at t_start (up to round-off). Since f'' = sgn·a(t) ≥ −m on the step,
    f(a + h) ≥ f(a) + f'(a) h − m h²/2, which stays ≥ 0 for h ≤ h_safe = (f' + sqrt(f'² + 2 m f))/m:
    stepping by h_safe can never jump over a root. m = M = g + A0ω² bounds it everywhere; over a trial step
    4× the last one, m = max(0, A0ω³ h − sgn·a(a)) is smaller where the acceleration points away from the
    level (a grain at rest on the bottom as the bed lifts off steps out geometrically, not at the floor). Close to a root approached with f' < 0 the
    steps converge quadratically (h_safe ≈ f/|f'|); the search stops at the first point with
    f ≤ FTOL [mm] and f' < 0 (approaching). At a tangency (f ≈ 0 and f' ≈ 0), h_safe → 0: there
    the step is at least HMIN [cs] and a sign change inside it is bisected; a graze that dips and
    returns within HMIN (depth ≤ M HMIN²/8, ≈ 1e-19 mm at the defaults) can be missed.

    Returns (t, status): t = inf when no root lies before t_max; status 1 when the iteration
    cap was reached.
    """
    w = P[P_OMEGA]
    mm = P[P_M]
    jerk = P[P_A] * w * w * w  # |a'(t)| ≤ A0 ω³
    ftol = P[P_FTOL]
    hmin = P[P_HMIN]
    a = t_start
    s = math.sin(w * a)
    c = math.cos(w * a)
    z, vz = flight_z(st, i, a, s, c, P)
    f = sgn * (z - level)
    fp = sgn * vz
    # an approach slower than the round-off of vz is none (a grain left at rest on the level as the bed lifts off)
    vtol = ROUNDOFF * (abs(st[i, 3]) + P[P_G] + P[P_A] * w)
    ftol, hmin = _late_tolerance(ftol, hmin, t_start, P)
    h_last = 0.0
    for _ in range(MAX_ROOT_ITER):
        if f <= ftol and fp < -vtol:
            return a, 0
        h = _safe_step(f, fp, mm)
        # f'' = sgn a(t) ≥ sgn a(a) − A0 ω³ h over a trial step h (4× the last), and ≥ −M always
        h_try = 4.0 * h_last
        if h_try > h:
            m = max(jerk * h_try - sgn * (-P[P_G] + P[P_A] * w * w * s), 0.0)
            if m < mm:
                h = max(h, min(_safe_step(f, fp, m), h_try))  # the bound m holds on [a, a + h_try] only
        if h < hmin:
            h = hmin
        h_last = h
        b = a + h
        if b >= t_max:
            # the bound covers [a, t_max] when h came from it; with the floor, test the end
            if h > hmin:
                return math.inf, 0
            b = t_max
        s = math.sin(w * b)
        c = math.cos(w * b)
        zb, vzb = flight_z(st, i, b, s, c, P)
        fb = sgn * (zb - level)
        if fb < -ftol and f > 0.0:
            # a sign change inside a floor step, deeper than the tolerance: bisect for the crossing (from a
            # contact within round-off, f ≤ 0, that does not approach, or to a dip within the tolerance, which
            # the flight's round-off can fake, the search goes on: an approach is caught by the test above)
            lo, hi = a, b
            for _k in range(200):
                mid = 0.5 * (lo + hi)
                if mid <= lo or mid >= hi:
                    break
                zm, vzm = flight_z(st, i, mid, math.sin(w * mid), math.cos(w * mid), P)
                if sgn * (zm - level) > 0.0:
                    lo = mid
                else:
                    hi = mid
            return lo, 0
        if b >= t_max:
            return math.inf, 0
        a = b
        f = fb
        fp = sgn * vzb
    return a, 1


@njit(cache=True, inline="always")
def _gap(st, i, t, xj, zj, P):
    """(G, G', Δz, vz): the gap |r_i(t) − r_j| − d to a resting grain at (xj, zj), its rate, and the height
    difference and vertical speed of i."""
    w = P[P_OMEGA]
    z, vz = flight_z(st, i, t, math.sin(w * t), math.cos(w * t), P)
    dx = st[i, 0] + st[i, 2] * (t - st[i, 4]) - xj
    dz = z - zj
    r = math.sqrt(dx * dx + dz * dz)
    return r - P[P_D], (dx * st[i, 2] + dz * vz) / r, dz, vz


@njit(cache=True)
def pair_root(st, i, xj, zj, t_start, t_max, P):
    """First time in (t_start, t_max] at which flying grain i reaches the resting grain at (xj, zj) while approaching.

    A resting grain does not accelerate in the container frame, so the pair's relative motion is not a straight
    line. The gap G(t) = |r_i(t) − r_j| − d has G'' = (|v|² − (v·n)²)/|Δr| + a(t) n_z ≥ −M |Δz|/d while G ≥ 0
    (no contact yet; n_z = Δz/|Δr|, |a| ≤ M), and over a step h, |Δz| ≤ |Δz(a)| + |vz| h + M h²/2. So G(a + h) ≥
    G + G' h − m h²/2 with m = M min(1, that bound / d), and no root is jumped: the step is the safe one for m,
    and m is taken over a trial step 4× the last one (a grain sliding along the side of a resting one, where
    Δz ≈ 0, steps out geometrically instead of at the floor). Accepted within FTOL; at the floor HMIN a sign
    change is bisected. Returns (t, status): t = inf when no contact before t_max, −1 for an overlap of an
    approaching pair beyond the tolerance; status 1 when the iteration cap was reached.
    """
    mm = P[P_M]
    d = P[P_D]
    ftol = P[P_FTOL]
    hmin = P[P_HMIN]
    a = t_start
    f, fp, dz, vz = _gap(st, i, a, xj, zj, P)
    if f < -P[P_OVERLAP_TOL] and fp < 0.0:
        return -1.0, 0
    vtol = ROUNDOFF * (abs(st[i, 2]) + abs(st[i, 3]) + P[P_G] + P[P_A] * P[P_OMEGA])
    ftol, hmin = _late_tolerance(ftol, hmin, t_start, P)
    h_last = 0.0
    for _ in range(MAX_ROOT_ITER):
        if f <= ftol and fp < -vtol:
            return a, 0
        h = _safe_step(f, fp, mm)
        h_try = 4.0 * h_last
        if h_try > h:
            m = mm * (abs(dz) + abs(vz) * h_try + 0.5 * mm * h_try * h_try) / d
            if m < mm:
                h = max(h, min(_safe_step(f, fp, m), h_try))  # the bound m holds on [a, a + h_try] only
        if h < hmin:
            h = hmin
        h_last = h
        b = a + h
        if b >= t_max:
            if h > hmin:
                return math.inf, 0
            b = t_max
        fb, fpb, dzb, vzb = _gap(st, i, b, xj, zj, P)
        if fb < -ftol and f > 0.0:
            # a sign change inside a floor step, deeper than the tolerance: bisect (see first_root)
            lo, hi = a, b
            for _k in range(200):
                mid = 0.5 * (lo + hi)
                if mid <= lo or mid >= hi:
                    break
                if _gap(st, i, mid, xj, zj, P)[0] > 0.0:
                    lo = mid
                else:
                    hi = mid
            return lo, 0
        if b >= t_max:
            return math.inf, 0
        a = b
        f = fb
        fp = fpb
        dz = dzb
        vz = vzb
    return a, 1


# -- the heap ---------------------------------------------------------------------------
@njit(cache=True, inline="always")
def _less(evt, a, b):
    ta = evt[a]
    tb = evt[b]
    return ta < tb or (ta == tb and a < b)


@njit(cache=True, inline="always")
def _swap(heap, hpos, a, b):
    """Swap heap slots a and b and keep hpos (grain -> slot) in step."""
    t = heap[a]
    heap[a] = heap[b]
    heap[b] = t
    hpos[heap[a]] = a
    hpos[heap[b]] = b


@njit(cache=True)
def heap_fix(heap, hpos, evt, i, n):
    """Restore the order of the heap (its first n entries) after grain i's event time changed."""
    k = hpos[i]
    # up
    while k > 0:
        p = (k - 1) >> 1
        if _less(evt, heap[k], heap[p]):
            _swap(heap, hpos, k, p)
            k = p
        else:
            break
    # down
    while True:
        l = 2 * k + 1
        if l >= n:
            break
        best = l
        r = l + 1
        if r < n and _less(evt, heap[r], heap[l]):
            best = r
        if _less(evt, heap[best], heap[k]):
            _swap(heap, hpos, k, best)
            k = best
        else:
            break


# -- cells ------------------------------------------------------------------------------
@njit(cache=True)
def cell_insert(head, nxt, prv, cell, i, c):
    cell[i] = c
    prv[i] = -1
    nxt[i] = head[c]
    if head[c] >= 0:
        prv[head[c]] = i
    head[c] = i


@njit(cache=True)
def cell_remove(head, nxt, prv, cell, i):
    c = cell[i]
    if prv[i] >= 0:
        nxt[prv[i]] = nxt[i]
    else:
        head[c] = nxt[i]
    if nxt[i] >= 0:
        prv[nxt[i]] = prv[i]
    nxt[i] = -1
    prv[i] = -1


# -- prediction -------------------------------------------------------------------------
@njit(cache=True)
def pair_time(xi, zi, vxi, vzi, xj, zj, vxj, vzj, d2, tol):
    """Time until grains i and j touch (inf: never); −1 for an overlap beyond ``tol`` [mm²]."""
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
def predict_rest(i, t, st, cx, cz, head, nxt, evt, ekind, epart, ecount, count, P, IP):
    """A resting grain's next event: its first contact with a flying neighbour k, searched up to k's own next
    event (k predicts again then, this grain included, and stays in its cell row until then)."""
    nx = IP[IP_NX]
    nz = IP[IP_NZ]
    xi = st[i, 0]
    zi = st[i, 1]
    horizon = P[P_HORIZON]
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
                if k != i and st[k, REST] == 0.0:
                    t_lim = min(evt[k], t + horizon, t + best)
                    if t_lim > t:
                        tr, stat = pair_root(st, k, xi, zi, t, t_lim, P)
                        if stat:
                            return E_ROOT
                        if tr < 0.0:
                            epart[i] = k
                            return E_OVERLAP
                        if tr < t_lim:
                            best, kind, part, pc = tr - t, EV_PAIR, k, count[k]
                k = nxt[k]
    evt[i] = t + best
    ekind[i] = kind
    epart[i] = part
    ecount[i] = pc
    return E_NONE


@njit(cache=True)
def predict(i, t, st, cx, cz, head, nxt, evt, ekind, epart, ecount, count, rbuf, P, IP):
    """Find grain i's next event after t (state of every grain valid at t). Returns an error code.

    A flying grain's pairs with flying grains are roots of a quadratic; with resting grains, :func:`pair_root`,
    searched last, up to the earliest event already found (so the grain stays in its cell row). A resting grain
    has no event of its own but its contacts with the flying neighbours (:func:`predict_rest`)."""
    if st[i, REST] != 0.0:
        return predict_rest(i, t, st, cx, cz, head, nxt, evt, ekind, epart, ecount, count, P, IP)
    nx = IP[IP_NX]
    nz = IP[IP_NZ]
    cw = P[P_CW]
    ch = P[P_CH]
    mg = P[P_CELL_MARGIN]
    r = P[P_R]
    xi, zi, vxi, vzi = flight(st, i, t, P)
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
            dt = (P[P_L] - r - xi) / vxi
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
    d2 = P[P_D] * P[P_D]
    tol2 = 2.0 * P[P_D] * P[P_OVERLAP_TOL]
    w = P[P_OMEGA]
    s = math.sin(w * t)
    c = math.cos(w * t)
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
                if j != i and st[j, REST] != 0.0:
                    rbuf[n_rest] = j  # searched below, in this order, once the vertical events bound the search
                    n_rest += 1
                elif j != i:
                    zj, vzj = flight_z(st, j, t, s, c, P)
                    xj = st[j, 0] + st[j, 2] * (t - st[j, 4])
                    dt = pair_time(xi, zi, vxi, vzi, xj, zj, st[j, 2], vzj, d2, tol2)
                    if dt < 0.0:
                        epart[i] = j
                        return E_OVERLAP
                    if dt < best:
                        best, kind, part, pc = dt, EV_PAIR, j, count[j]
                j = nxt[j]
    # vertical: the bottom (row 0) and the cell edges, by the root finder, no further than best
    horizon = P[P_HORIZON]
    t_lim = t + (best if best < horizon else horizon)
    if iz == 0:
        tb, stat = first_root(st, i, t, r, 1.0, t_lim, P)
        if stat:
            return E_ROOT
        if tb < t_lim:
            best, kind, part = tb - t, EV_BOTTOM, -1
            t_lim = tb
    else:
        tb, stat = first_root(st, i, t, iz * ch - mg, 1.0, t_lim, P)
        if stat:
            return E_ROOT
        if tb < t_lim:
            best, kind, part = tb - t, EV_CELL_Z, -1
            t_lim = tb
    if iz < nz - 1:
        tb, stat = first_root(st, i, t, (iz + 1) * ch + mg, -1.0, t_lim, P)
        if stat:
            return E_ROOT
        if tb < t_lim:
            best, kind, part = tb - t, EV_CELL_Z, 1
            t_lim = tb
    # resting neighbours: the grain accelerates towards them, so a root search, up to the earliest event so far
    for m in range(n_rest):
        j = rbuf[m]
        tr, stat = pair_root(st, i, st[j, 0], st[j, 1], t, t_lim, P)
        if stat:
            return E_ROOT
        if tr < 0.0:
            epart[i] = j
            return E_OVERLAP
        if tr < t_lim:
            best, kind, part, pc = tr - t, EV_PAIR, j, count[j]
            t_lim = tr
    if best > horizon:
        best, kind, part = horizon, EV_RECHECK, -1
    if not best >= 0.0:
        return E_TIME
    evt[i] = t + best
    ekind[i] = kind
    epart[i] = part
    ecount[i] = pc
    return E_NONE


@njit(cache=True)
def sample(st, t, P, obs):
    """Add the grains' mean z, mean v² and |v_cm|² at time t to obs (every grain flies up to t)."""
    n = st.shape[0]
    w = P[P_OMEGA]
    s = math.sin(w * t)
    c = math.cos(w * t)
    sz = 0.0
    sv2 = 0.0
    svx = 0.0
    svz = 0.0
    for i in range(n):
        z, vz = flight_z(st, i, t, s, c, P)
        vx = st[i, 2]
        sz += z
        sv2 += vx * vx + vz * vz
        svx += vx
        svz += vz
    inv = 1.0 / n
    obs[0] += 1.0
    obs[1] += sz * inv
    obs[2] += sv2 * inv
    obs[3] += (svx * inv) ** 2 + (svz * inv) ** 2


@njit(cache=True)
def place_in_cells(st, cx, cz, head, nxt, prv, cell, P, IP):
    """Put every grain in its cell (from its position); cx, cz are kept where already consistent."""
    nx = IP[IP_NX]
    nz = IP[IP_NZ]
    head[:] = -1
    for i in range(st.shape[0]):
        ix = int(math.floor(st[i, 0] / P[P_CW]))
        iz = int(math.floor(st[i, 1] / P[P_CH]))
        ix = min(max(ix, 0), nx - 1)
        iz = min(max(iz, 0), nz - 1)
        cx[i] = ix
        cz[i] = iz
        cell_insert(head, nxt, prv, cell, i, iz * nx + ix)


@njit(cache=True)
def _fail(report, rtime, code, events, i, j, t):
    report[R_STATUS] = code
    report[R_EVENTS] = events
    report[R_GRAIN] = i
    report[R_OTHER] = j
    rtime[0] = t


@njit(cache=True)
def accel(t, P):
    """The common acceleration of flying grains in the container frame, a(t) = −g + A0 ω² sin ω t."""
    w = P[P_OMEGA]
    return -P[P_G] + P[P_A] * w * w * math.sin(w * t)


@njit(cache=True)
def lift_off(k, P):
    """The k-th time at which a(t) turns positive (a resting bed leaves the bottom); inf when A0 ω² ≤ g."""
    w = P[P_OMEGA]
    aw = P[P_A] * w * w
    if not aw > P[P_G]:
        return math.inf
    return (math.asin(P[P_G] / aw) + 2.0 * math.pi * k) / w


@njit(cache=True)
def first_lift_off(t, P):
    """(k, time) of the first lift-off after t."""
    w = P[P_OMEGA]
    aw = P[P_A] * w * w
    if not aw > P[P_G]:
        return 0, math.inf
    k = int(math.floor((w * t - math.asin(P[P_G] / aw)) / (2.0 * math.pi)))
    while lift_off(k, P) <= t:
        k += 1
    return k, lift_off(k, P)


@njit(cache=True)
def set_rest(st, i):
    """Grain i comes to rest where it is (fixed in the container frame)."""
    st[i, 2] = 0.0
    st[i, 3] = 0.0
    st[i, REST] = 1.0


@njit(cache=True)
def wake_from(q0, t, st, count, cx, cz, head, nxt, woken, P, IP):
    """Grain q0 (resting) starts flying at rest, and so does every resting grain that rests on it, on them, …
    (centres closer than d (1 + TOUCH), the upper one resting on the lower). Returns how many woke (in
    ``woken``)."""
    nx = IP[IP_NX]
    nz = IP[IP_NZ]
    # the farthest a grain can rest from its support: TOUCH, or the gap |a| t_c² within which it counts as held
    lim = (P[P_D] * (1.0 + TOUCH) + P[P_M] * P[P_TC] * P[P_TC]) ** 2
    move_to(st, q0, t, P)
    st[q0, REST] = 0.0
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
                    if st[k, REST] != 0.0 and st[k, 1] > st[q, 1]:
                        dx = st[k, 0] - st[q, 0]
                        dz = st[k, 1] - st[q, 1]
                        if dx * dx + dz * dz < lim:
                            move_to(st, k, t, P)  # its record at t, still at rest
                            st[k, REST] = 0.0
                            count[k] += 1
                            woken[nw] = k
                            nw += 1
                    k = nxt[k]
    return nw


@njit(cache=True)
def supported(f, s, gap, st, cx, cz, head, nxt, P, IP):
    """Whether flying grain f is held from below: within ``gap`` [mm] of the bottom, or of a resting grain other
    than s below it."""
    if st[f, 1] - P[P_R] <= gap:
        return True
    nx = IP[IP_NX]
    lim = (P[P_D] + gap) ** 2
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
                if k != s and k != f and st[k, REST] != 0.0 and st[k, 1] < st[f, 1]:
                    dx = st[k, 0] - st[f, 0]
                    dz = st[k, 1] - st[f, 1]
                    if dx * dx + dz * dz < lim:
                        return True
                k = nxt[k]
    return False


@njit(cache=True)
def build_queue(t, st, cx, cz, head, nxt, evt, ekind, epart, ecount, count, rbuf, heap, hpos, P, IP):
    """Predict every grain's next event at t (flying grains first: a resting grain's search stops at its
    flying neighbours' events) and order the heap. Returns (error code, grain)."""
    n = st.shape[0]
    for sweep in range(2):
        for i in range(n):
            if (st[i, REST] != 0.0) == (sweep == 1):
                code = predict(i, t, st, cx, cz, head, nxt, evt, ekind, epart, ecount, count, rbuf, P, IP)
                if code:
                    return code, i
    for k in range(n):
        heap[k] = k
        hpos[k] = k
    for k in range(n):  # insert one by one
        heap_fix(heap, hpos, evt, k, k + 1)
    return E_NONE, -1


@njit(cache=True)
def run_events(st, tlast, count, cx, cz, t_now, t_end, sample_k, P, IP, obs, report, rtime):
    """Process every event up to t_end, sample the averages at k·SAMPLE_DT on the way, and fly
    every grain to t_end. ``sample_k[0]``: index of the next sample time (updated).

    The queue and the cell lists are built here from the state (every grain's record at t_now
    and its cell cx, cz), so the call depends on the state alone.

    Resting contacts (P_REST ≠ 0): while a(t) < 0, a grain that hits the bottom or a resting grain below it (or
    beside it, while held from below) comes to rest there when the contact is a lasting one: its rebound would
    bring it back within t_c (2 u'/|a| < t_c, u' the rebound speed), or the TC rule flags the impact (the grain
    collided less than t_c ago). A resting grain is fixed in the container frame (the t_c → 0 limit of a soft
    contact that never opens; its viscous friction, ∝ 1/t_c, stops the sliding too). A slow grain that is not
    held bounces off the resting bed as off an immovable partner (the bottom's rules: reduced mass m0); any other
    impact wakes the resting grain, and every resting grain that rests on it, before the collision. Every
    resting grain starts flying, at rest, at the lift-off
    time, where a(t) turns positive (the whole resting bed leaves the bottom together).
    """
    n = st.shape[0]
    nx = IP[IP_NX]
    nz = IP[IP_NZ]
    head = np.full(nx * nz, -1, np.int64)
    nxt = np.full(n, -1, np.int64)
    prv = np.full(n, -1, np.int64)
    cell = np.zeros(n, np.int64)
    for i in range(n):
        cell_insert(head, nxt, prv, cell, i, cz[i] * nx + cx[i])
    evt = np.full(n, math.inf)
    ekind = np.full(n, EV_NONE, np.int64)
    epart = np.full(n, -1, np.int64)
    ecount = np.zeros(n, np.int64)
    heap = np.arange(n)
    hpos = np.arange(n)
    woken = np.zeros(n, np.int64)
    rbuf = np.zeros(n, np.int64)  # predict: the resting neighbours of the grain it predicts
    code, g = build_queue(t_now, st, cx, cz, head, nxt, evt, ekind, epart, ecount, count, rbuf, heap, hpos, P, IP)
    if code:
        _fail(report, rtime, code, 0, g, epart[g], t_now)
        return
    tc = P[P_TC]
    sdt = P[P_SAMPLE_DT]
    r = P[P_R]
    max_events = IP[IP_MAX_EVENTS]
    rest_on = P[P_REST] != 0.0
    n_rest = 0
    for i in range(n):
        if st[i, REST] != 0.0:
            n_rest += 1
    kw, t_wake = first_lift_off(t_now, P)
    pops = 0
    while True:
        i = heap[0]
        te = evt[i]
        if n_rest > 0 and t_wake <= t_end and t_wake <= te:
            # lift-off: every resting grain starts flying, at rest
            while sdt > 0.0 and sample_k[0] * sdt <= t_wake:
                sample(st, sample_k[0] * sdt, P, obs)
                sample_k[0] += 1
            t_now = t_wake
            for q in range(n):
                if st[q, REST] != 0.0:
                    move_to(st, q, t_wake, P)
                    st[q, REST] = 0.0
                    count[q] += 1
            n_rest = 0
            report[R_WAKE] += 1
            code, g = build_queue(t_wake, st, cx, cz, head, nxt, evt, ekind, epart, ecount, count, rbuf, heap, hpos, P, IP)
            if code:
                _fail(report, rtime, code, pops, g, epart[g], t_wake)
                return
            kw += 1
            t_wake = lift_off(kw, P)
            continue
        if not te <= t_end:
            break
        if te < t_now - 1e-12 * (1.0 + abs(t_now)) or not math.isfinite(te):
            _fail(report, rtime, E_TIME, pops, i, epart[i], te)
            return
        while t_wake <= te:  # no grain rests: the next lift-off that matters is after now
            kw += 1
            t_wake = lift_off(kw, P)
        while sdt > 0.0 and sample_k[0] * sdt <= te:
            sample(st, sample_k[0] * sdt, P, obs)
            sample_k[0] += 1
        t_now = te
        pops += 1
        if pops > max_events:
            _fail(report, rtime, E_STORM, pops, i, epart[i], te)
            return
        kind = ekind[i]
        if kind == EV_PAIR:
            j = epart[i]
            if count[j] != ecount[i]:
                code = predict(i, te, st, cx, cz, head, nxt, evt, ekind, epart, ecount, count, rbuf, P, IP)
                if code:
                    _fail(report, rtime, code, pops, i, epart[i], te)
                    return
                heap_fix(heap, hpos, evt, i, n)
                continue
            move_to(st, i, te, P)
            move_to(st, j, te, P)
            dx = st[j, 0] - st[i, 0]
            dz = st[j, 1] - st[i, 1]
            dist = math.sqrt(dx * dx + dz * dz)
            nxv = dx / dist
            nzv = dz / dist
            dvx = st[j, 2] - st[i, 2]
            dvz = st[j, 3] - st[i, 3]
            vn = dvx * nxv + dvz * nzv
            elastic = te - tlast[i] < tc or te - tlast[j] < tc
            if elastic:
                eps = 1.0
                ft = 1.0
            else:
                eps = P[P_EPS]
                ft = P[P_TAN]
            nw = 0
            if st[i, REST] != 0.0 or st[j, REST] != 0.0:
                # a flying grain f against a resting grain s: comes to rest on it, or wakes it
                s_ = i if st[i, REST] != 0.0 else j
                f_ = j if s_ == i else i
                up = nzv if s_ == i else -nzv  # vertical component of the normal from s to f
                u_reb = eps * (-vn if vn < 0.0 else 0.0)
                acc = accel(te, P)
                pressed = acc < -ROUNDOFF * P[P_M]  # a(t) < 0 beyond round-off (not at the lift-off itself)
                slow = pressed and 2.0 * u_reb < -acc * tc
                # held: from below, or within |a| t_c² of the bottom or a resting grain below, or wedged (a second
                # collision at this same instant: a grain squeezed between resting ones, a zero-time cascade)
                held = pressed and (up > 0.0 or te <= tlast[f_] or supported(f_, s_, -acc * tc * tc, st, cx, cz, head, nxt, P, IP))
                fixed = slow and not held
                if fixed or (held and (slow or elastic)):
                    if fixed:
                        # a slow, unsupported grain against the side or the underside of the resting bed: it
                        # bounces off it as off a fixed obstacle (the bed is held by its load)
                        ux = nxv if s_ == i else -nxv  # the normal from s to f
                        uz = nzv if s_ == i else -nzv
                        vfn = st[f_, 2] * ux + st[f_, 3] * uz
                        tfx = st[f_, 2] - vfn * ux
                        tfz = st[f_, 3] - vfn * uz
                        # an immovable partner: the reduced mass is m0, as at the bottom (same spring and dashpot)
                        e_fix = 1.0 if elastic else P[P_EPS_B]
                        f_fix = 1.0 if elastic else P[P_TAN_B]
                        vfn2 = -e_fix * vfn if vfn < 0.0 else vfn
                        if vfn < 0.0:
                            tfx *= f_fix
                            tfz *= f_fix
                        # an approach within round-off (the same contact would be found again at once): leave along
                        # the normal at least at a speed far below the TC scale
                        vfn2 = max(vfn2, SEPARATE * (-acc) * tc)
                        st[f_, 2] = vfn2 * ux + tfx
                        st[f_, 3] = vfn2 * uz + tfz
                        report[R_FIXED] += 1
                    else:
                        set_rest(st, f_)
                        n_rest += 1
                        report[R_REST] += 1
                    tlast[i] = te
                    tlast[j] = te
                    count[f_] += 1
                    report[R_PAIR] += 1
                    if elastic:
                        report[R_ELASTIC] += 1
                    for g in (f_, s_):
                        code = predict(g, te, st, cx, cz, head, nxt, evt, ekind, epart, ecount, count, rbuf, P, IP)
                        if code:
                            _fail(report, rtime, code, pops, g, epart[g], te)
                            return
                        heap_fix(heap, hpos, evt, g, n)
                    continue
                nw = wake_from(s_, te, st, count, cx, cz, head, nxt, woken, P, IP)
                n_rest -= nw
                count[s_] -= 1  # counted once below with the collision
            if elastic:
                report[R_ELASTIC] += 1
            if vn < 0.0:
                tx = dvx - vn * nxv
                tz = dvz - vn * nzv
                # change of the relative velocity; equal masses share it equally
                cx_ = -(1.0 + eps) * vn * nxv + (ft - 1.0) * tx
                cz_ = -(1.0 + eps) * vn * nzv + (ft - 1.0) * tz
                st[j, 2] += 0.5 * cx_
                st[j, 3] += 0.5 * cz_
                st[i, 2] -= 0.5 * cx_
                st[i, 3] -= 0.5 * cz_
            tlast[i] = te
            tlast[j] = te
            count[i] += 1
            count[j] += 1
            report[R_PAIR] += 1
            for g in (i, j):
                code = predict(g, te, st, cx, cz, head, nxt, evt, ekind, epart, ecount, count, rbuf, P, IP)
                if code:
                    _fail(report, rtime, code, pops, g, epart[g], te)
                    return
                heap_fix(heap, hpos, evt, g, n)
            for m in range(1, nw):  # the grains that rested on the woken one (every flying grain predicted first)
                g = woken[m]
                code = predict(g, te, st, cx, cz, head, nxt, evt, ekind, epart, ecount, count, rbuf, P, IP)
                if code:
                    _fail(report, rtime, code, pops, g, epart[g], te)
                    return
                heap_fix(heap, hpos, evt, g, n)
        elif kind == EV_BOTTOM or kind == EV_LEFT or kind == EV_RIGHT:
            move_to(st, i, te, P)
            elastic = te - tlast[i] < tc
            if elastic:
                report[R_ELASTIC] += 1
            if kind == EV_BOTTOM:
                if st[i, 1] < r - P[P_OVERLAP_TOL]:
                    _fail(report, rtime, E_BELOW, pops, i, -1, te)
                    return
                if st[i, 3] < 0.0:
                    st[i, 3] = -st[i, 3] if elastic else -P[P_EPS_B] * st[i, 3]
                    if not elastic:
                        st[i, 2] *= P[P_TAN_B]
                if rest_on:
                    acc = accel(te, P)
                    if acc < -ROUNDOFF * P[P_M] and (elastic or 2.0 * st[i, 3] < -acc * tc):
                        set_rest(st, i)
                        n_rest += 1
                        report[R_REST] += 1
            else:
                if (kind == EV_LEFT and st[i, 2] < 0.0) or (kind == EV_RIGHT and st[i, 2] > 0.0):
                    st[i, 2] = -st[i, 2] if elastic else -P[P_EPS_W] * st[i, 2]
                    if not elastic:
                        st[i, 3] *= P[P_TAN_W]
            tlast[i] = te
            count[i] += 1
            report[R_WALL] += 1
            code = predict(i, te, st, cx, cz, head, nxt, evt, ekind, epart, ecount, count, rbuf, P, IP)
            if code:
                _fail(report, rtime, code, pops, i, epart[i], te)
                return
            heap_fix(heap, hpos, evt, i, n)
        else:
            if kind == EV_CELL_X or kind == EV_CELL_Z:
                cell_remove(head, nxt, prv, cell, i)
                if kind == EV_CELL_X:
                    cx[i] = min(max(cx[i] + epart[i], 0), nx - 1)
                else:
                    cz[i] = min(max(cz[i] + epart[i], 0), nz - 1)
                cell_insert(head, nxt, prv, cell, i, cz[i] * nx + cx[i])
            code = predict(i, te, st, cx, cz, head, nxt, evt, ekind, epart, ecount, count, rbuf, P, IP)
            if code:
                _fail(report, rtime, code, pops, i, epart[i], te)
                return
            heap_fix(heap, hpos, evt, i, n)
    while sdt > 0.0 and sample_k[0] * sdt <= t_end:
        sample(st, sample_k[0] * sdt, P, obs)
        sample_k[0] += 1
    for i in range(n):
        move_to(st, i, t_end, P)
    report[R_EVENTS] = pops
