"""The hot loop of the event engine (:func:`run_events`): process every event of a chunk in time order.

Everything is in the container frame (:mod:`.flight`). The queue (:mod:`.queue`) holds one pending event per
grain: its time, kind, partner and the partner's collision counter at prediction time, which invalidates it
when the partner has collided since. The queue and the cell lists (:mod:`.cells`) are rebuilt from the state at
the start of every call, so a run continued from a saved state repeats the same arithmetic (bit-identical
resume; docs/event-engine.md, "Event queue and cells").

The call reads its parameters from a one-element ``PARAMS`` array and fills a one-element ``REPORT`` array
(:mod:`.layout`): the status (an ``Error`` value), the events popped (bookkeeping included; the storm cap
``max_events`` applies to it), the collisions by kind and, on an error, the grain, its partner and the time.
(One-element arrays, not the records themselves: numba types an array of records as fast as a float array, a
bare record some 15 µs a call, and the protocol calls this 20 times a period.)
"""

from __future__ import annotations

import math

import numpy as np

from vibrobed._jit import njit
from vibrobed.engines.event.kernels.cells import cell_insert, cell_remove
from vibrobed.engines.event.kernels.flight import accel, first_lift_off, lift_off, move_to, pressed_from, sample
from vibrobed.engines.event.kernels.layout import (
    ERR_BELOW,
    ERR_STORM,
    ERR_TIME,
    EV_BOTTOM,
    EV_CELL_X,
    EV_CELL_Z,
    EV_LEFT,
    EV_NONE,
    EV_PAIR,
    EV_RIGHT,
    SEPARATE,
    ST_REST,
    ST_VX,
    ST_VZ,
    ST_W,
    ST_X,
    ST_Z,
)
from vibrobed.engines.event.kernels.predict import build_queue, predict
from vibrobed.engines.event.kernels.queue import heap_fix
from vibrobed.engines.event.kernels.resting import set_rest, supported, wake_from
from vibrobed.engines.event.kernels.rough import rough_pair, rough_wall


@njit(cache=True)
def _fail(report, code, events, i, j, t):
    """Say where the chunk stopped: the error code, the events popped, the grain, its partner, the time [cs]."""
    rep = report[0]
    rep.status = code
    rep.events = events
    rep.grain = i
    rep.other = j
    rep.time = t


@njit(cache=True)
def run_events(st, tlast, count, cx, cz, t_now, t_end, max_events, sample_k, params, obs, report):
    """Process every event up to t_end, sample the averages at k·p.sample_dt on the way, and fly
    every grain to t_end. ``sample_k[0]``: index of the next sample time (updated); ``params[0]``: the
    run's ``PARAMS`` record p; ``report[0]``: the chunk's ``REPORT`` (zeroed here first); more than
    ``max_events`` events popped stop the chunk (an event storm).

    The queue and the cell lists are built here from the state (every grain's record at t_now
    and its cell cx, cz), so the call depends on the state alone.

    Resting contacts (p.resting ≠ 0; docs/event-engine.md, "Resting contacts"): while a(t) < 0, a grain that hits the bottom or a resting grain below it (or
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
    p = params[0]
    rep = report[0]
    rep.status = 0
    rep.events = 0
    rep.grain = -1
    rep.other = -1
    rep.pair = 0
    rep.wall = 0
    rep.elastic = 0
    rep.rest = 0
    rep.wake = 0
    rep.fixed = 0
    rep.time = t_now
    nx = p.nx
    nz = p.nz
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
    code, g = build_queue(t_now, st, cx, cz, head, nxt, evt, ekind, epart, ecount, count, rbuf, heap, hpos, p)
    if code:
        _fail(report, code, 0, g, epart[g], t_now)
        return
    tc = p.tc
    sdt = p.sample_dt
    r = p.radius
    rest_on = p.resting != 0
    n_rest = 0
    for i in range(n):
        if st[i, ST_REST] != 0.0:
            n_rest += 1
    kw, t_wake = first_lift_off(t_now, p)
    t_press = pressed_from(t_wake, p)  # a(t) < 0 on [t_press, t_wake): where a grain may come to rest
    pops = 0
    while True:
        i = heap[0]
        te = evt[i]
        if n_rest > 0 and t_wake <= t_end and t_wake <= te:
            # lift-off: every resting grain starts flying, at rest
            while sdt > 0.0 and sample_k[0] * sdt <= t_wake:
                sample(st, sample_k[0] * sdt, p, obs)
                sample_k[0] += 1
            t_now = t_wake
            for q in range(n):
                if st[q, ST_REST] != 0.0:
                    move_to(st, q, t_wake, p)
                    st[q, ST_REST] = 0.0
                    count[q] += 1
            n_rest = 0
            rep.wake += 1
            code, g = build_queue(t_wake, st, cx, cz, head, nxt, evt, ekind, epart, ecount, count, rbuf, heap, hpos, p)
            if code:
                _fail(report, code, pops, g, epart[g], t_wake)
                return
            kw += 1
            t_wake = lift_off(kw, p)
            t_press = pressed_from(t_wake, p)
            continue
        if not te <= t_end:
            break
        if te < t_now - 1e-12 * (1.0 + abs(t_now)) or not math.isfinite(te):
            _fail(report, ERR_TIME, pops, i, epart[i], te)
            return
        while t_wake <= te:  # no grain rests: the next lift-off that matters is after now
            kw += 1
            t_wake = lift_off(kw, p)
            t_press = pressed_from(t_wake, p)
        while sdt > 0.0 and sample_k[0] * sdt <= te:
            sample(st, sample_k[0] * sdt, p, obs)
            sample_k[0] += 1
        t_now = te
        pops += 1
        if pops > max_events:
            _fail(report, ERR_STORM, pops, i, epart[i], te)
            return
        kind = ekind[i]
        if kind == EV_PAIR:
            j = epart[i]
            if count[j] != ecount[i]:
                code = predict(i, te, st, cx, cz, head, nxt, evt, ekind, epart, ecount, count, rbuf, p)
                if code:
                    _fail(report, code, pops, i, epart[i], te)
                    return
                heap_fix(heap, hpos, evt, i, n)
                continue
            move_to(st, i, te, p)
            move_to(st, j, te, p)
            dx = st[j, ST_X] - st[i, ST_X]
            dz = st[j, ST_Z] - st[i, ST_Z]
            dist = math.sqrt(dx * dx + dz * dz)
            nxv = dx / dist
            nzv = dz / dist
            dvx = st[j, ST_VX] - st[i, ST_VX]
            dvz = st[j, ST_VZ] - st[i, ST_VZ]
            vn = dvx * nxv + dvz * nzv
            elastic = te - tlast[i] < tc or te - tlast[j] < tc
            if elastic:
                eps = 1.0
                ft = 1.0
            else:
                eps = p.eps_pair
                ft = p.tan_pair
            nw = 0
            if st[i, ST_REST] != 0.0 or st[j, ST_REST] != 0.0:
                # a flying grain f against a resting grain s: comes to rest on it, or wakes it
                s_ = i if st[i, ST_REST] != 0.0 else j
                f_ = j if s_ == i else i
                up = nzv if s_ == i else -nzv  # vertical component of the normal from s to f
                u_reb = eps * (-vn if vn < 0.0 else 0.0)
                acc = accel(te, p)
                pressed = te >= t_press  # a(t) < 0 by the lift-off schedule (t_wake > te here)
                slow = pressed and 2.0 * u_reb < -acc * tc
                # held: from below, or within |a| t_c² of the bottom or a resting grain below, or wedged (a second
                # collision at this same instant: a grain squeezed between resting ones, a zero-time cascade)
                held = pressed and (up > 0.0 or te <= tlast[f_] or supported(f_, s_, -acc * tc * tc, st, cx, cz, head, nxt, p))
                fixed = slow and not held
                if fixed or (held and (slow or elastic)):
                    if fixed:
                        # a slow, unsupported grain against the side or the underside of the resting bed: it
                        # bounces off it as off a fixed obstacle (the bed is held by its load)
                        ux = nxv if s_ == i else -nxv  # the normal from s to f
                        uz = nzv if s_ == i else -nzv
                        vfn = st[f_, ST_VX] * ux + st[f_, ST_VZ] * uz
                        tfx = st[f_, ST_VX] - vfn * ux
                        tfz = st[f_, ST_VZ] - vfn * uz
                        # an immovable partner: the reduced mass is m0, as at the bottom (same spring and dashpot)
                        e_fix = 1.0 if elastic else p.eps_bottom
                        if p.mu_pair >= 0.0 and vfn < 0.0:  # rough: the pair's μ, β0 of a disk on a fixed partner
                            rvx, rvz, rw = rough_wall(st[f_, ST_VX], st[f_, ST_VZ], st[f_, ST_W], -ux, -uz, r, 1.0,
                                                      p.inertia, e_fix, 0.0 if elastic else p.mu_pair, p.beta_bottom)
                            vfn2 = rvx * ux + rvz * uz
                            tfx = rvx - vfn2 * ux
                            tfz = rvz - vfn2 * uz
                            st[f_, ST_W] = rw
                        else:
                            f_fix = 1.0 if elastic else p.tan_bottom
                            vfn2 = -e_fix * vfn if vfn < 0.0 else vfn
                            if vfn < 0.0:
                                tfx *= f_fix
                                tfz *= f_fix
                        # an approach within round-off (the same contact would be found again at once): leave along
                        # the normal at least at a speed far below the TC scale
                        vfn2 = max(vfn2, SEPARATE * (-acc) * tc)
                        st[f_, ST_VX] = vfn2 * ux + tfx
                        st[f_, ST_VZ] = vfn2 * uz + tfz
                        rep.fixed += 1
                    else:
                        set_rest(st, f_)
                        n_rest += 1
                        rep.rest += 1
                    tlast[i] = te
                    tlast[j] = te
                    count[f_] += 1
                    rep.pair += 1
                    if elastic:
                        rep.elastic += 1
                    for g in (f_, s_):
                        code = predict(g, te, st, cx, cz, head, nxt, evt, ekind, epart, ecount, count, rbuf, p)
                        if code:
                            _fail(report, code, pops, g, epart[g], te)
                            return
                        heap_fix(heap, hpos, evt, g, n)
                    continue
                nw = wake_from(s_, te, st, count, cx, cz, head, nxt, woken, p)
                n_rest -= nw
                count[s_] -= 1  # counted once below with the collision
            if elastic:
                rep.elastic += 1
            if vn < 0.0 and p.mu_pair >= 0.0:  # rough disks: ε, μ and β0 with rotation (elastic: smooth)
                (st[i, ST_VX], st[i, ST_VZ], st[i, ST_W], st[j, ST_VX], st[j, ST_VZ], st[j, ST_W]) = rough_pair(
                    st[i, ST_VX], st[i, ST_VZ], st[i, ST_W], st[j, ST_VX], st[j, ST_VZ], st[j, ST_W], nxv, nzv, r,
                    1.0, p.inertia, eps, 0.0 if elastic else p.mu_pair, p.beta_pair)
            elif vn < 0.0:
                tx = dvx - vn * nxv
                tz = dvz - vn * nzv
                # change of the relative velocity; equal masses share it equally
                cx_ = -(1.0 + eps) * vn * nxv + (ft - 1.0) * tx
                cz_ = -(1.0 + eps) * vn * nzv + (ft - 1.0) * tz
                st[j, ST_VX] += 0.5 * cx_
                st[j, ST_VZ] += 0.5 * cz_
                st[i, ST_VX] -= 0.5 * cx_
                st[i, ST_VZ] -= 0.5 * cz_
            tlast[i] = te
            tlast[j] = te
            count[i] += 1
            count[j] += 1
            rep.pair += 1
            for g in (i, j):
                code = predict(g, te, st, cx, cz, head, nxt, evt, ekind, epart, ecount, count, rbuf, p)
                if code:
                    _fail(report, code, pops, g, epart[g], te)
                    return
                heap_fix(heap, hpos, evt, g, n)
            for m in range(1, nw):  # the grains that rested on the woken one (every flying grain predicted first)
                g = woken[m]
                code = predict(g, te, st, cx, cz, head, nxt, evt, ekind, epart, ecount, count, rbuf, p)
                if code:
                    _fail(report, code, pops, g, epart[g], te)
                    return
                heap_fix(heap, hpos, evt, g, n)
        elif kind == EV_BOTTOM or kind == EV_LEFT or kind == EV_RIGHT:
            move_to(st, i, te, p)
            elastic = te - tlast[i] < tc
            if elastic:
                rep.elastic += 1
            if kind == EV_BOTTOM:
                if st[i, ST_Z] < r - p.overlap_tol:
                    _fail(report, ERR_BELOW, pops, i, -1, te)
                    return
                if st[i, ST_VZ] < 0.0 and p.mu_bottom >= 0.0:
                    st[i, ST_VX], st[i, ST_VZ], st[i, ST_W] = rough_wall(
                        st[i, ST_VX], st[i, ST_VZ], st[i, ST_W], 0.0, -1.0, r, 1.0, p.inertia,
                        1.0 if elastic else p.eps_bottom, 0.0 if elastic else p.mu_bottom, p.beta_bottom)
                elif st[i, ST_VZ] < 0.0:
                    st[i, ST_VZ] = -st[i, ST_VZ] if elastic else -p.eps_bottom * st[i, ST_VZ]
                    if not elastic:
                        st[i, ST_VX] *= p.tan_bottom
                if rest_on:
                    acc = accel(te, p)
                    if te >= t_press and (elastic or 2.0 * st[i, ST_VZ] < -acc * tc):
                        set_rest(st, i)
                        n_rest += 1
                        rep.rest += 1
            else:
                hit = (kind == EV_LEFT and st[i, ST_VX] < 0.0) or (kind == EV_RIGHT and st[i, ST_VX] > 0.0)
                if hit and p.mu_side >= 0.0:
                    st[i, ST_VX], st[i, ST_VZ], st[i, ST_W] = rough_wall(
                        st[i, ST_VX], st[i, ST_VZ], st[i, ST_W], -1.0 if kind == EV_LEFT else 1.0, 0.0, r, 1.0,
                        p.inertia, 1.0 if elastic else p.eps_side, 0.0 if elastic else p.mu_side, p.beta_side)
                elif hit:
                    st[i, ST_VX] = -st[i, ST_VX] if elastic else -p.eps_side * st[i, ST_VX]
                    if not elastic:
                        st[i, ST_VZ] *= p.tan_side
            tlast[i] = te
            count[i] += 1
            rep.wall += 1
            code = predict(i, te, st, cx, cz, head, nxt, evt, ekind, epart, ecount, count, rbuf, p)
            if code:
                _fail(report, code, pops, i, epart[i], te)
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
            code = predict(i, te, st, cx, cz, head, nxt, evt, ekind, epart, ecount, count, rbuf, p)
            if code:
                _fail(report, code, pops, i, epart[i], te)
                return
            heap_fix(heap, hpos, evt, i, n)
    while sdt > 0.0 and sample_k[0] * sdt <= t_end:
        sample(st, sample_k[0] * sdt, p, obs)
        sample_k[0] += 1
    for i in range(n):
        move_to(st, i, t_end, p)
    rep.events = pops
