"""Free flight in the container frame, the frame's acceleration and its lift-off times, the sampled averages.

In the container frame every grain feels the same acceleration ``a(t) = −g + A0 ω² sin(ω t)`` vertically
and none horizontally, so between events grain i flies exactly from its reference record
``st[i] = (x0, z0, vx, vz0, t0, sin ω t0, cos ω t0)`` (columns ``ST_*`` of :mod:`.layout`):

    x(t)  = x0 + vx τ,                       τ = t − t0
    z(t)  = z0 + vz0 τ − g τ²/2 − A0 [sin ω t − sin ω t0 − ω τ cos ω t0]
    vz(t) = vz0 − g τ − A0 ω [cos ω t − cos ω t0]

(docs/event-engine.md, "Free flight and collision times"). A resting grain (``st[i, ST_REST] ≠ 0``) stays
where it is. ``p`` is a ``PARAMS`` record. Every sin ω t and cos ω t takes the reduced phase of :func:`phase`
(the clock: :mod:`vibrobed.engines.event.clock`).
"""

from __future__ import annotations

import math

from vibrobed._jit import njit
from vibrobed.engines.event.kernels.layout import ST_COS, ST_REST, ST_SIN, ST_T0, ST_VX, ST_VZ, ST_X, ST_Z


@njit(cache=True, inline="always")
def phase(t, p):
    """The vibration's phase at t, ω t up to a multiple of 2π: ω (t − t_ref) + φ_ref, with φ_ref = ω t_ref mod 2π
    reduced exactly (:mod:`vibrobed.engines.event.clock`). Its round-off is a few ε · 2π at any t, where that of
    ω t grows with t."""
    return p.omega * (t - p.t_ref) + p.phase_ref


@njit(cache=True, inline="always")
def flight_z(st, i, t, s, c, p):
    """(z [mm], vz [mm/cs]) of grain i at time t (s, c = sin ω t, cos ω t); a resting grain stays where it is."""
    if st[i, ST_REST] != 0.0:
        return st[i, ST_Z], 0.0
    tau = t - st[i, ST_T0]
    a = p.amp
    w = p.omega
    z = st[i, ST_Z] + st[i, ST_VZ] * tau - 0.5 * p.grav * tau * tau - a * (s - st[i, ST_SIN] - w * tau * st[i, ST_COS])
    vz = st[i, ST_VZ] - p.grav * tau - a * w * (c - st[i, ST_COS])
    return z, vz


@njit(cache=True)
def flight(st, i, t, p):
    """(x, z, vx, vz) of grain i at time t [mm, mm/cs]."""
    ph = phase(t, p)
    s = math.sin(ph)
    c = math.cos(ph)
    z, vz = flight_z(st, i, t, s, c, p)
    return st[i, ST_X] + st[i, ST_VX] * (t - st[i, ST_T0]), z, st[i, ST_VX], vz


@njit(cache=True)
def move_to(st, i, t, p):
    """Rewrite grain i's reference record at time t (same trajectory)."""
    ph = phase(t, p)
    s = math.sin(ph)
    c = math.cos(ph)
    z, vz = flight_z(st, i, t, s, c, p)
    st[i, ST_X] = st[i, ST_X] + st[i, ST_VX] * (t - st[i, ST_T0])
    st[i, ST_Z] = z
    st[i, ST_VZ] = vz
    st[i, ST_T0] = t
    st[i, ST_SIN] = s
    st[i, ST_COS] = c


@njit(cache=True)
def accel(t, p):
    """The common acceleration of flying grains in the container frame, a(t) = −g + A0 ω² sin ω t [mm/cs²]."""
    w = p.omega
    return -p.grav + p.amp * w * w * math.sin(phase(t, p))


@njit(cache=True)
def lift_off(k, p):
    """The k-th time [cs] after the clock's reference time at which a(t) turns positive (a resting bed leaves the
    bottom), t_ref + (asin(g/(A0 ω²)) − φ_ref + 2π k)/ω; inf when A0 ω² ≤ g."""
    w = p.omega
    aw = p.amp * w * w
    if not aw > p.grav:
        return math.inf
    return p.t_ref + (math.asin(p.grav / aw) - p.phase_ref + 2.0 * math.pi * k) / w


@njit(cache=True)
def first_lift_off(t, p):
    """(k, time) of the first lift-off after t."""
    w = p.omega
    aw = p.amp * w * w
    if not aw > p.grav:
        return 0, math.inf
    k = int(math.floor((phase(t, p) - math.asin(p.grav / aw)) / (2.0 * math.pi)))
    while lift_off(k, p) <= t:
        k += 1
    return k, lift_off(k, p)


@njit(cache=True)
def pressed_from(t_wake, p):
    """When a(t) turned negative before the lift-off at t_wake: t_wake − (π + 2 asin(g/(A0 ω²)))/ω (a(t) < 0 on
    that interval); −inf when A0 ω² ≤ g (a(t) ≤ −(g − A0 ω²) always). The resting rule holds a grain that lands
    at t only on [pressed_from, t_wake): by the lift-off schedule, not by the sign of a(t) evaluated near its
    zero, whose round-off the lift-off time does not share."""
    w = p.omega
    aw = p.amp * w * w
    if not aw > p.grav:
        return -math.inf
    return t_wake - (math.pi + 2.0 * math.asin(p.grav / aw)) / w


@njit(cache=True)
def sample(st, t, p, obs):
    """Add the grains' mean z [mm], mean v² [mm²/cs²] and |v_cm|² at time t to obs[1:4], and 1 to obs[0]
    (every grain flies up to t)."""
    n = st.shape[0]
    ph = phase(t, p)
    s = math.sin(ph)
    c = math.cos(ph)
    sz = 0.0
    sv2 = 0.0
    svx = 0.0
    svz = 0.0
    for i in range(n):
        z, vz = flight_z(st, i, t, s, c, p)
        vx = st[i, ST_VX]
        sz += z
        sv2 += vx * vx + vz * vz
        svx += vx
        svz += vz
    inv = 1.0 / n
    obs[0] += 1.0
    obs[1] += sz * inv
    obs[2] += sv2 * inv
    obs[3] += (svx * inv) ** 2 + (svz * inv) ** 2
