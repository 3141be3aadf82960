"""Root finders that never jump over a root: the bottom and the cell edges (:func:`first_root`), and a flying
grain against a resting one (:func:`pair_root`).

Both step by the safe step of a lower bound with a bounded second derivative: where f'' ≥ −m on a step,
f(a + h) ≥ f + f' h − m h²/2, which stays ≥ 0 for h ≤ h_safe = (f' + sqrt(f'² + 2 m f))/m
(docs/event-engine.md, "Free flight and collision times"). ``p`` is a ``PARAMS`` record (:mod:`.layout`).
"""

from __future__ import annotations

import math

from vibrobed._jit import njit
from vibrobed.engines.event.kernels.flight import flight_z, phase
from vibrobed.engines.event.kernels.layout import MAX_ROOT_ITER, ROOT_DIP, ROUNDOFF, ST_T0, ST_VX, ST_VZ, ST_X


@njit(cache=True, inline="always")
def _safe_step(f, fp, m):
    """The largest h with f + fp h − m h²/2 ≥ 0 on [0, h] (f < 0 counts as 0; inf when it never falls)."""
    fpos = f if f > 0.0 else 0.0
    if fp >= 0.0:
        return (fp + math.sqrt(fp * fp + 2.0 * m * fpos)) / m if m > 0.0 else math.inf
    return 2.0 * fpos / (-fp + math.sqrt(fp * fp + 2.0 * m * fpos))


@njit(cache=True, inline="always")
def _step_level(f, ftol, dip):
    """The level the safe step keeps the search above: f itself, or, in contact within the tolerance but not
    approaching (a grain left on the level at the lift-off, or sliding along a resting one), min(f, 0) − dip below
    it, so that the step grows geometrically instead of crawling at the floor."""
    return f if f > ftol else max(f, 0.0) + dip


@njit(cache=True)
def first_root(st, i, t_start, level, sgn, t_max, p):
    """First time t in (t_start, t_max] at which sgn·(z_i(t) − level) reaches 0 from above.

    f(t) = sgn·(z(t) − level) ≥ 0 at t_start (up to round-off). Since f'' = sgn·a(t) ≥ −m on the step,
    f(a + h) ≥ f(a) + f'(a) h − m h²/2, which stays ≥ 0 for h ≤ h_safe = (f' + sqrt(f'² + 2 m f))/m:
    stepping by h_safe can never jump over a root. m = M = g + A0ω² bounds it everywhere; over a trial step
    4× the last one, m = max(0, A0ω³ h − sgn·a(a)) is smaller where the acceleration points away from the
    level (a grain at rest on the bottom as the bed lifts off steps out geometrically, not at the floor). Close to a root approached with f' < 0 the
    steps converge quadratically (h_safe ≈ f/|f'|); the search stops at the first point with
    f ≤ root_tol [mm] and f' < 0 (approaching). At a tangency (f ≈ 0 and f' ≈ 0), h_safe → 0: there
    the step is at least root_min_step [cs] and a sign change inside it is bisected; a graze that dips and
    returns within that step (depth ≤ M h_min²/8, ≈ 1e-19 mm at the defaults) can be missed.

    Returns (t, status): t = inf when no root lies before t_max; status 1 when the iteration
    cap was reached.
    """
    w = p.omega
    mm = p.acc_bound
    jerk = p.amp * w * w * w  # |a'(t)| ≤ A0 ω³
    ftol = p.root_tol
    hmin = p.root_min_step
    dip = ROOT_DIP * ftol
    a = t_start
    ph = phase(a, p)
    s = math.sin(ph)
    c = math.cos(ph)
    z, vz = flight_z(st, i, a, s, c, p)
    f = sgn * (z - level)
    fp = sgn * vz
    # an approach slower than the round-off of vz is none (a grain left at rest on the level as the bed lifts off)
    vtol = ROUNDOFF * (abs(st[i, ST_VZ]) + p.grav + p.amp * w)
    h_last = 0.0
    for _ in range(MAX_ROOT_ITER):
        if f <= ftol and fp < -vtol:
            return a, 0
        fs = _step_level(f, ftol, dip)
        h = _safe_step(fs, fp, mm)
        # f'' = sgn a(t) ≥ sgn a(a) − A0 ω³ h over a trial step h (4× the last), and ≥ −M always
        h_try = 4.0 * h_last
        if h_try > h:
            m = max(jerk * h_try - sgn * (-p.grav + p.amp * w * w * s), 0.0)
            if m < mm:
                h = max(h, min(_safe_step(fs, fp, m), h_try))  # the bound m holds on [a, a + h_try] only
        if h < hmin:
            h = hmin
        h_last = h
        b = a + h
        if b >= t_max:
            # the bound covers [a, t_max] when h came from it; with the floor, test the end
            if h > hmin:
                return math.inf, 0
            b = t_max
        ph = phase(b, p)
        s = math.sin(ph)
        c = math.cos(ph)
        zb, vzb = flight_z(st, i, b, s, c, p)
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
                ph = phase(mid, p)
                zm, vzm = flight_z(st, i, mid, math.sin(ph), math.cos(ph), p)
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
def resting_gap(st, i, t, xj, zj, p):
    """(G, G', Δz, vz): the gap G = |r_i(t) − r_j| − d [mm] of flying grain i to a resting grain at (xj, zj),
    its rate G' [mm/cs], and the height difference Δz = z_i − zj and vertical speed of i."""
    ph = phase(t, p)
    z, vz = flight_z(st, i, t, math.sin(ph), math.cos(ph), p)
    dx = st[i, ST_X] + st[i, ST_VX] * (t - st[i, ST_T0]) - xj
    dz = z - zj
    r = math.sqrt(dx * dx + dz * dz)
    return r - p.diam, (dx * st[i, ST_VX] + dz * vz) / r, dz, vz


@njit(cache=True)
def pair_root(st, i, xj, zj, t_start, t_max, p):
    """First time in (t_start, t_max] at which flying grain i reaches the resting grain at (xj, zj) while approaching.

    A resting grain does not accelerate in the container frame, so the pair's relative motion is not a straight
    line. The gap G(t) = |r_i(t) − r_j| − d has G'' = (|v|² − (v·n)²)/|Δr| + a(t) n_z ≥ −M |Δz|/d while G ≥ 0
    (no contact yet; n_z = Δz/|Δr|, |a| ≤ M), and over a step h, |Δz| ≤ |Δz(a)| + |vz| h + M h²/2. So G(a + h) ≥
    G + G' h − m h²/2 with m = M min(1, that bound / d), and no root is jumped: the step is the safe one for m,
    and m is taken over a trial step 4× the last one (a grain sliding along the side of a resting one, where
    Δz ≈ 0, steps out geometrically instead of at the floor). Accepted within root_tol; at the floor root_min_step
    a sign change is bisected. Returns (t, status): t = inf when no contact before t_max, −1 for an overlap of an
    approaching pair beyond the tolerance; status 1 when the iteration cap was reached.
    """
    mm = p.acc_bound
    d = p.diam
    ftol = p.root_tol
    hmin = p.root_min_step
    dip = ROOT_DIP * ftol
    a = t_start
    f, fp, dz, vz = resting_gap(st, i, a, xj, zj, p)
    if f < -p.overlap_tol and fp < 0.0:
        return -1.0, 0
    vtol = ROUNDOFF * (abs(st[i, ST_VX]) + abs(st[i, ST_VZ]) + p.grav + p.amp * p.omega)
    h_last = 0.0
    for _ in range(MAX_ROOT_ITER):
        if f <= ftol and fp < -vtol:
            return a, 0
        fs = _step_level(f, ftol, dip)
        h = _safe_step(fs, fp, mm)
        h_try = 4.0 * h_last
        if h_try > h:
            m = mm * (abs(dz) + abs(vz) * h_try + 0.5 * mm * h_try * h_try) / d
            if m < mm:
                h = max(h, min(_safe_step(fs, fp, m), h_try))  # the bound m holds on [a, a + h_try] only
        if h < hmin:
            h = hmin
        h_last = h
        b = a + h
        if b >= t_max:
            if h > hmin:
                return math.inf, 0
            b = t_max
        fb, fpb, dzb, vzb = resting_gap(st, i, b, xj, zj, p)
        if fb < -ftol and f > 0.0:
            # a sign change inside a floor step, deeper than the tolerance: bisect (see first_root)
            lo, hi = a, b
            for _k in range(200):
                mid = 0.5 * (lo + hi)
                if mid <= lo or mid >= hi:
                    break
                if resting_gap(st, i, mid, xj, zj, p)[0] > 0.0:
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
