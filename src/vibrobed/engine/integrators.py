"""Time integrators: fifth-order Gear predictor–corrector and velocity Verlet.

Both run a whole chunk of steps inside one compiled call. The order of one step is

    predict → (rebuild the pair list if a grain moved > skin/2) → forces at the
    predicted positions and velocities → correct → accumulate observables.

The pair list is always rebuilt at the start of a chunk, so that the summation order
of forces depends only on the state at chunk boundaries: a run resumed from a chunk
boundary is bit-identical to an uninterrupted one.

State layout ``g[k, c, i]``: derivative order k, component c (0 = x, 1 = z), grain i.

* Gear (Allen & Tildesley, App. E): scaled derivatives ``g[k] = dt^k/k! · d^k r/dt^k``
  for k = 0..5. Predictor: the Pascal-triangle Taylor step. Corrector with
  ``Δ = dt²/2 · a(predicted) − g[2]`` and the coefficients for second-order equations
  with velocity-dependent forces, (3/16, 251/360, 1, 11/18, 1/6, 1/60).
* Velocity Verlet: ``g[0]`` position, ``g[1]`` velocity, ``g[2]`` acceleration, ``g[3]``
  scratch. The dashpots see the explicit velocity estimate ``v + a dt``.

Subnormal floats: in free flight and in resting contacts the Gear corrections of the
higher derivatives (and the velocities of a bed at rest) decay geometrically into
subnormal numbers, which are ~100× slower on x86. The corrector flushes |g[k]| below
``TINY`` = 1e-200 (in units of mm) to zero; that is 10²⁰⁰ below any physical scale.

``obs`` accumulates per step: [steps, ⟨z⟩, ⟨v²⟩, |v_cm|²] (⟨⟩ = mean over grains).
``info`` returns [status, step, grain, grain2, pair contacts, wall contacts,
steps done, list rebuilds].
"""

from __future__ import annotations

import math

from numba import njit

from .forces import (
    ERR_CAPACITY,
    P_ACC_AMP,
    P_DIAM,
    P_G,
    P_OMEGA,
    P_SKIN,
    P_WIDTH,
    pair_forces,
    wall_and_field,
)
from .neighbours import build_pairs, max_displacement_sq

TINY = 1.0e-200
GEAR_C0 = 3.0 / 16.0
GEAR_C1 = 251.0 / 360.0
GEAR_C3 = 11.0 / 18.0
GEAR_C4 = 1.0 / 6.0
GEAR_C5 = 1.0 / 60.0

I_STATUS, I_STEP, I_GRAIN, I_GRAIN2, I_PAIR_CONTACTS, I_WALL_CONTACTS, I_DONE, I_REBUILDS = range(8)
N_INFO = 8


@njit(cache=True, inline="always")
def _flush(v):
    return v if abs(v) >= TINY else 0.0


@njit(cache=True)
def _rebuild(x, z, prm, nl_i, nl_j, nl_n, ref, head, nxt, err):
    cutoff = prm[P_DIAM] + prm[P_SKIN]
    n = build_pairs(x, z, prm[P_WIDTH], cutoff, head, nxt, nl_i, nl_j, ref)
    if n > nl_i.size:
        err[0] = ERR_CAPACITY
        err[1] = 0
        n = nl_i.size
    nl_n[0] = n
    nl_n[1] += 1


@njit(cache=True)
def evaluate(x, z, vx, vz, vscale, ax, az, t, prm, nl_i, nl_j, nl_n, ref, head, nxt, err, force_rebuild):
    """Accelerations at time t for the given positions and velocities.

    Rebuilds the pair list first if asked or if a grain moved more than skin/2.
    Returns (pair contacts, wall contacts).
    """
    half_skin = 0.5 * prm[P_SKIN]
    if force_rebuild or max_displacement_sq(x, z, ref) > half_skin * half_skin:
        _rebuild(x, z, prm, nl_i, nl_j, nl_n, ref, head, nxt, err)
    geff = -prm[P_G] + prm[P_ACC_AMP] * math.sin(prm[P_OMEGA] * t)
    nw = wall_and_field(x, z, vx, vz, vscale, ax, az, geff, prm, err)
    if err[0] != 0:
        return 0, nw
    npc = pair_forces(x, z, vx, vz, vscale, ax, az, nl_i, nl_j, nl_n[0], prm, err)
    return npc, nw


@njit(cache=True)
def _report(info, err, step, npc, nw, done):
    info[0] = err[0]
    info[1] = step
    info[2] = err[1]
    info[3] = err[2]
    info[4] = npc
    info[5] = nw
    info[6] = done


@njit(cache=True)
def gear5_run(g, n_steps, step0, dt, prm, nl_i, nl_j, nl_n, ref, head, nxt, acc, obs, info):
    """Advance the scaled Gear state ``g`` (6, 2, N) by ``n_steps`` steps of ``dt``."""
    n = g.shape[2]
    inv_dt = 1.0 / dt
    h2 = 0.5 * dt * dt
    err = info[1:4].copy()
    err[:] = 0
    ax = acc[0]
    az = acc[1]
    inv_n = 1.0 / n
    npc = 0
    nw = 0
    for s in range(n_steps):
        step = step0 + s + 1
        t = step * dt
        for c in range(2):
            for i in range(n):
                r1 = g[1, c, i]
                r2 = g[2, c, i]
                r3 = g[3, c, i]
                r4 = g[4, c, i]
                r5 = g[5, c, i]
                g[0, c, i] += r1 + r2 + r3 + r4 + r5
                g[1, c, i] = r1 + 2.0 * r2 + 3.0 * r3 + 4.0 * r4 + 5.0 * r5
                g[2, c, i] = r2 + 3.0 * r3 + 6.0 * r4 + 10.0 * r5
                g[3, c, i] = r3 + 4.0 * r4 + 10.0 * r5
                g[4, c, i] = r4 + 5.0 * r5
        npc, nw = evaluate(
            g[0, 0], g[0, 1], g[1, 0], g[1, 1], inv_dt, ax, az, t,
            prm, nl_i, nl_j, nl_n, ref, head, nxt, err, s == 0,
        )
        if err[0] != 0:
            _report(info, err, step, npc, nw, s)
            info[7] = nl_n[1]
            return
        sz = 0.0
        sv2 = 0.0
        svx = 0.0
        svz = 0.0
        for c in range(2):
            for i in range(n):
                d = h2 * acc[c, i] - g[2, c, i]
                g[0, c, i] += GEAR_C0 * d
                v = _flush(g[1, c, i] + GEAR_C1 * d)
                g[1, c, i] = v
                g[2, c, i] += d
                g[3, c, i] = _flush(g[3, c, i] + GEAR_C3 * d)
                g[4, c, i] = _flush(g[4, c, i] + GEAR_C4 * d)
                g[5, c, i] = _flush(g[5, c, i] + GEAR_C5 * d)
                sv2 += v * v
                if c == 0:
                    svx += v
                else:
                    svz += v
                    sz += g[0, 1, i]
        vx_cm = svx * inv_n * inv_dt
        vz_cm = svz * inv_n * inv_dt
        obs[0] += 1.0
        obs[1] += sz * inv_n
        obs[2] += sv2 * inv_n * inv_dt * inv_dt
        obs[3] += vx_cm * vx_cm + vz_cm * vz_cm
    _report(info, err, step0 + n_steps, npc, nw, n_steps)
    info[7] = nl_n[1]


@njit(cache=True)
def verlet_run(g, n_steps, step0, dt, prm, nl_i, nl_j, nl_n, ref, head, nxt, acc, obs, info):
    """Advance the velocity-Verlet state ``g`` (6, 2, N) by ``n_steps`` steps."""
    n = g.shape[2]
    hdt = 0.5 * dt
    err = info[1:4].copy()
    err[:] = 0
    ax = acc[0]
    az = acc[1]
    inv_n = 1.0 / n
    npc = 0
    nw = 0
    for s in range(n_steps):
        step = step0 + s + 1
        t = step * dt
        for c in range(2):
            for i in range(n):
                a = g[2, c, i]
                vh = g[1, c, i] + hdt * a
                g[1, c, i] = vh
                g[0, c, i] += dt * vh
                g[3, c, i] = vh + hdt * a
        npc, nw = evaluate(
            g[0, 0], g[0, 1], g[3, 0], g[3, 1], 1.0, ax, az, t,
            prm, nl_i, nl_j, nl_n, ref, head, nxt, err, s == 0,
        )
        if err[0] != 0:
            _report(info, err, step, npc, nw, s)
            info[7] = nl_n[1]
            return
        sz = 0.0
        sv2 = 0.0
        svx = 0.0
        svz = 0.0
        for c in range(2):
            for i in range(n):
                a = acc[c, i]
                g[2, c, i] = a
                v = _flush(g[1, c, i] + hdt * a)
                g[1, c, i] = v
                sv2 += v * v
                if c == 0:
                    svx += v
                else:
                    svz += v
                    sz += g[0, 1, i]
        obs[0] += 1.0
        obs[1] += sz * inv_n
        obs[2] += sv2 * inv_n
        obs[3] += (svx * inv_n) ** 2 + (svz * inv_n) ** 2
    _report(info, err, step0 + n_steps, npc, nw, n_steps)
    info[7] = nl_n[1]


@njit(cache=True)
def accelerations_at(x, z, vx, vz, t, prm, nl_i, nl_j, nl_n, ref, head, nxt, acc, info):
    """One force evaluation (fresh pair list) for initialising an integrator."""
    err = info[1:4].copy()
    err[:] = 0
    npc, nw = evaluate(x, z, vx, vz, 1.0, acc[0], acc[1], t, prm, nl_i, nl_j, nl_n, ref, head, nxt, err, True)
    _report(info, err, 0, npc, nw, 0)
    info[7] = nl_n[1]
