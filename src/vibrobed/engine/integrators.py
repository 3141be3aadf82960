"""Time integrators: fifth-order Gear predictor–corrector and velocity Verlet.

Both run a whole chunk of steps inside one compiled call. The order of one step is

    predict → (rebuild the pair list if a grain moved > skin/2) → forces at the
    predicted positions and velocities → correct → accumulate observables.

The pair list carries over from one chunk to the next (``nl_n[5]`` set asks for a
rebuild before the first step), so a chunk boundary costs no rebuild; a checkpoint
stores the list with the state, so a run resumed from a chunk boundary is
bit-identical to an uninterrupted one.

State layout ``g[k, c, i]``: derivative order k, component c (0 = x, 1 = z), grain i.

* Gear (Allen & Tildesley, App. E): scaled derivatives ``g[k] = dt^k/k! · d^k r/dt^k``
  for k = 0..5. Predictor: the Pascal-triangle Taylor step. Corrector with
  ``Δ = dt²/2 · a(predicted) − g[2]`` and the coefficients for second-order equations
  with velocity-dependent forces, (3/16, 251/360, 1, 11/18, 1/6, 1/60).
* Velocity Verlet: ``g[0]`` position, ``g[1]`` velocity, ``g[2]`` acceleration, ``g[3]``
  scratch. The dashpots see the explicit velocity estimate ``v + a dt``.

Subnormal floats: in free flight and in resting contacts the Gear corrections of the
higher derivatives (and the velocities of a bed at rest) decay geometrically into
subnormal numbers, which are ~100× slower on x86. On x86-64 every kernel runs in the
CPU's flush-to-zero mode (:mod:`.fpenv`), which costs nothing; elsewhere the
corrector flushes |g[k]| below ``TINY`` = 1e-200 (in units of mm) to zero in software,
10²⁰⁰ below any physical scale.

``obs`` accumulates on every OBS_EVERY-th step: [samples, ⟨z⟩, ⟨v²⟩, |v_cm|²] (⟨⟩ = mean over grains).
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
    classify_escape,
    inside_box,
    pair_forces,
    wall_candidates,
    wall_forces,
)
from .fpenv import HARDWARE_FTZ, ftz_enter, ftz_exit
from .neighbours import build_pairs

TINY = 1.0e-200
SOFT_FLUSH = not HARDWARE_FTZ  # a compile-time constant of the kernels
# The time averages (⟨z⟩, ⟨v²⟩, |v_cm|²) are sampled on every OBS_EVERY-th step (by the
# global step number, so chunking never changes which): with dt = t_c/50 that is
# thousands of samples per period, and it keeps the accumulation off most sweeps.
OBS_EVERY = 8
# Reassociation and FMA contraction let the per-grain sweep vectorise, reductions
# included; no 'nnan'/'ninf', so NaN and escape checks stay valid. Deterministic
# for a given build.
FASTMATH = {"reassoc", "contract", "nsz", "arcp"}
GEAR_C0 = 3.0 / 16.0
GEAR_C1 = 251.0 / 360.0
GEAR_C3 = 11.0 / 18.0
GEAR_C4 = 1.0 / 6.0
GEAR_C5 = 1.0 / 60.0

I_STATUS, I_STEP, I_GRAIN, I_GRAIN2, I_PAIR_CONTACTS, I_WALL_CONTACTS, I_DONE, I_REBUILDS = range(8)
N_INFO = 8


@njit(cache=True, error_model="numpy", inline="always")
def _flush(v):
    if SOFT_FLUSH:
        return v if abs(v) >= TINY else 0.0
    return v


@njit(cache=True, error_model="numpy")
def _rebuild(x, z, prm, nl_i, nl_j, nl_n, ref, head, nxt, cidx, err):
    """Rebuild the pair list (``nl_n[0]`` pairs) and the wall candidates (``cidx[2]``,
    counts in ``nl_n[2:5]``); count the rebuild in ``nl_n[1]``."""
    cutoff = prm[P_DIAM] + prm[P_SKIN]
    n = build_pairs(x, z, prm[P_WIDTH], cutoff, head, nxt, nl_i, nl_j, ref)
    if n > nl_i.size:
        err[0] = ERR_CAPACITY
        err[1] = 0
        n = nl_i.size
    nl_n[0] = n
    nl_n[1] += 1
    nl_n[5] = 0
    wall_candidates(x, z, prm, cidx[2], nl_n[2:5])


@njit(cache=True, error_model="numpy", inline="always")
def _step_forces(x, z, vx, vz, vscale, alarm, first, prm, nl_i, nl_j, nl_n, ref, head, nxt, buf, cidx, acc, err, npc, nw):
    """The force part of one step, after the sweep has set ``acc`` to the field: on an
    alarm classify an escaped or NaN grain (recorded in ``err``), else rebuild the list
    if needed; then wall forces on the candidates and pair forces. Returns (pair
    contacts, wall contacts); on an error the previous counts."""
    if alarm:
        classify_escape(x, z, prm[P_WIDTH], err)
    if err[0] != 0:
        return npc, nw
    if alarm or (first and nl_n[5] != 0):
        _rebuild(x, z, prm, nl_i, nl_j, nl_n, ref, head, nxt, cidx, err)
    nw = wall_forces(x, z, vx, vz, vscale, acc[0], acc[1], cidx[2], nl_n[2:5], prm)
    npc = pair_forces(x, z, vx, vz, vscale, acc[0], acc[1], nl_i, nl_j, nl_n[0], prm, err, buf, cidx)
    return npc, nw


@njit(cache=True, error_model="numpy")
def _report(info, err, step, npc, nw, done):
    info[0] = err[0]
    info[1] = step
    info[2] = err[1]
    info[3] = err[2]
    info[4] = npc
    info[5] = nw
    info[6] = done


@njit(cache=True, error_model="numpy", inline="always")
def _add_sample(obs, n, sz, sv2, svx, svz, vscale):
    """Add one sample to ``obs`` from the sweep's sums over n grains of z, v², v_x, v_z
    (velocities times ``vscale`` are in mm/cs: 1/dt for Gear's scaled derivatives)."""
    inv_n = 1.0 / n
    vx_cm = svx * inv_n * vscale
    vz_cm = svz * inv_n * vscale
    obs[0] += 1.0
    obs[1] += sz * inv_n
    obs[2] += sv2 * inv_n * vscale * vscale
    obs[3] += vx_cm * vx_cm + vz_cm * vz_cm


@njit(cache=True, error_model="numpy", inline="always")
def _gear_correct(r0, r1, r2, r3, r4, r5, d):
    return (
        r0 + GEAR_C0 * d,
        _flush(r1 + GEAR_C1 * d),
        r2 + d,
        _flush(r3 + GEAR_C3 * d),
        _flush(r4 + GEAR_C4 * d),
        _flush(r5 + GEAR_C5 * d),
    )


@njit(cache=True, error_model="numpy", inline="always")
def _gear_predict(r0, r1, r2, r3, r4, r5):
    return (
        r0 + r1 + r2 + r3 + r4 + r5,
        r1 + 2.0 * r2 + 3.0 * r3 + 4.0 * r4 + 5.0 * r5,
        r2 + 3.0 * r3 + 6.0 * r4 + 10.0 * r5,
        r3 + 4.0 * r4 + 10.0 * r5,
        r4 + 5.0 * r5,
        r5,
    )


def _make_gear_pass(do_correct: bool, do_predict: bool, do_obs: bool):
    """Compile one specialisation of the per-grain sweep (the flags must be
    compile-time constants, or the loop does not vectorise)."""

    @njit(cache=True, error_model="numpy", fastmath=FASTMATH)
    def gear_pass(g, acc, ref, h2, inv_dt, geff, prm, obs):
        """One vectorised sweep over the grains: correct (from ``acc``), accumulate the
        observables (if ``do_obs``), predict the next step, and set ``acc`` to gravity +
        wall forces there.

        Returns (wall contacts, alarm): the alarm is raised when a grain moved more
        than skin/2 since the list was built, or is out of the box or NaN; the caller
        then tells which (:func:`.forces.classify_escape`).
        """
        n = g.shape[2]
        width = prm[P_WIDTH]
        half_skin2 = (0.5 * prm[P_SKIN]) ** 2
        alarm = False
        sz = 0.0
        sv2 = 0.0
        svx = 0.0
        svz = 0.0
        for i in range(n):
            x0, x1, x2, x3, x4, x5 = g[0, 0, i], g[1, 0, i], g[2, 0, i], g[3, 0, i], g[4, 0, i], g[5, 0, i]
            z0, z1, z2, z3, z4, z5 = g[0, 1, i], g[1, 1, i], g[2, 1, i], g[3, 1, i], g[4, 1, i], g[5, 1, i]
            if do_correct:
                x0, x1, x2, x3, x4, x5 = _gear_correct(x0, x1, x2, x3, x4, x5, h2 * acc[0, i] - x2)
                z0, z1, z2, z3, z4, z5 = _gear_correct(z0, z1, z2, z3, z4, z5, h2 * acc[1, i] - z2)
                if do_obs:
                    sz += z0
                    sv2 += x1 * x1 + z1 * z1
                    svx += x1
                    svz += z1
            if do_predict:
                x0, x1, x2, x3, x4, x5 = _gear_predict(x0, x1, x2, x3, x4, x5)
                z0, z1, z2, z3, z4, z5 = _gear_predict(z0, z1, z2, z3, z4, z5)
                acc[0, i] = 0.0  # the field; walls (candidates only) and pairs add to it
                acc[1, i] = geff
                ddx = x0 - ref[0, i]
                ddz = z0 - ref[1, i]
                # NaN compares false, so "not within" also catches a NaN grain
                within = (ddx * ddx + ddz * ddz <= half_skin2) & inside_box(x0, z0, width)
                alarm |= not within
            g[0, 0, i], g[1, 0, i], g[2, 0, i], g[3, 0, i], g[4, 0, i], g[5, 0, i] = x0, x1, x2, x3, x4, x5
            g[0, 1, i], g[1, 1, i], g[2, 1, i], g[3, 1, i], g[4, 1, i], g[5, 1, i] = z0, z1, z2, z3, z4, z5
        if do_obs:
            _add_sample(obs, n, sz, sv2, svx, svz, inv_dt)
        return alarm

    return gear_pass


_PREDICT = _make_gear_pass(False, True, False)
_CORRECT_PREDICT = _make_gear_pass(True, True, False)
_CORRECT_OBS_PREDICT = _make_gear_pass(True, True, True)
_CORRECT_OBS = _make_gear_pass(True, False, True)
_CORRECT = _make_gear_pass(True, False, False)


@njit(cache=True, error_model="numpy")
def gear5_run(g, n_steps, step0, dt, prm, nl_i, nl_j, nl_n, ref, head, nxt, buf, cidx, acc, obs, info):
    """Advance the scaled Gear state ``g`` (6, 2, N) by ``n_steps`` steps of ``dt``.

    The corrector of step s and the predictor of step s + 1 run in one fused sweep over
    the grains; wall forces (candidates only) and pair forces follow.
    """
    old = ftz_enter()
    _gear5_steps(g, n_steps, step0, dt, prm, nl_i, nl_j, nl_n, ref, head, nxt, buf, cidx, acc, obs, info)
    ftz_exit(old)


@njit(cache=True, error_model="numpy")
def _gear5_steps(g, n_steps, step0, dt, prm, nl_i, nl_j, nl_n, ref, head, nxt, buf, cidx, acc, obs, info):
    inv_dt = 1.0 / dt
    h2 = 0.5 * dt * dt
    err = info[1:4].copy()
    err[:] = 0
    acc_amp = prm[P_ACC_AMP]
    omega = prm[P_OMEGA]
    grav = prm[P_G]
    x = g[0, 0]
    z = g[0, 1]
    npc = 0
    nw = 0
    t = (step0 + 1) * dt
    alarm = _PREDICT(g, acc, ref, h2, inv_dt, -grav + acc_amp * math.sin(omega * t), prm, obs)
    for s in range(n_steps):
        step = step0 + s + 1
        npc, nw = _step_forces(x, z, g[1, 0], g[1, 1], inv_dt, alarm, s == 0, prm, nl_i, nl_j, nl_n, ref, head,
                               nxt, buf, cidx, acc, err, npc, nw)
        if err[0] != 0:
            _report(info, err, step, npc, nw, s)
            info[7] = nl_n[1]
            return
        sample = step % OBS_EVERY == 0
        if s < n_steps - 1:
            geff = -grav + acc_amp * math.sin(omega * ((step + 1) * dt))
            if sample:
                alarm = _CORRECT_OBS_PREDICT(g, acc, ref, h2, inv_dt, geff, prm, obs)
            else:
                alarm = _CORRECT_PREDICT(g, acc, ref, h2, inv_dt, geff, prm, obs)
        elif sample:
            _CORRECT_OBS(g, acc, ref, h2, inv_dt, 0.0, prm, obs)
        else:
            _CORRECT(g, acc, ref, h2, inv_dt, 0.0, prm, obs)
    _report(info, err, step0 + n_steps, npc, nw, n_steps)
    info[7] = nl_n[1]


@njit(cache=True, error_model="numpy")
def verlet_run(g, n_steps, step0, dt, prm, nl_i, nl_j, nl_n, ref, head, nxt, buf, cidx, acc, obs, info):
    """Advance the velocity-Verlet state ``g`` (6, 2, N) by ``n_steps`` steps."""
    old = ftz_enter()
    _verlet_steps(g, n_steps, step0, dt, prm, nl_i, nl_j, nl_n, ref, head, nxt, buf, cidx, acc, obs, info)
    ftz_exit(old)


def _make_verlet_pass(do_kick: bool, do_drift: bool, do_obs: bool):
    """Compile one specialisation of the velocity-Verlet sweep (compile-time flags).

    Between chunks g[1] is the velocity and g[2] the acceleration at the current step;
    inside a chunk g[1] holds the half-step velocity, and the closing kick of step s and
    the half kick and drift of step s + 1 run in one sweep, as for Gear.
    """

    @njit(cache=True, error_model="numpy", fastmath=FASTMATH)
    def verlet_pass(g, acc, ref, dt, geff, prm, obs):
        """Kick with ``acc`` (if ``do_kick``; observables if ``do_obs``), then half kick
        and drift (if ``do_drift``): positions, the velocity estimate ``v + a dt`` for
        the dashpots in g[3], the field g_eff in ``acc``. Returns the alarm (as for the
        Gear sweep)."""
        n = g.shape[2]
        hdt = 0.5 * dt
        width = prm[P_WIDTH]
        half_skin2 = (0.5 * prm[P_SKIN]) ** 2
        alarm = False
        sz = 0.0
        sv2 = 0.0
        svx = 0.0
        svz = 0.0
        for i in range(n):
            x = g[0, 0, i]
            z = g[0, 1, i]
            if do_kick:
                ax = acc[0, i]
                az = acc[1, i]
                vx = _flush(g[1, 0, i] + hdt * ax)
                vz = _flush(g[1, 1, i] + hdt * az)
                if do_obs:
                    sz += z
                    sv2 += vx * vx + vz * vz
                    svx += vx
                    svz += vz
            else:
                ax = g[2, 0, i]
                az = g[2, 1, i]
                vx = g[1, 0, i]
                vz = g[1, 1, i]
            if do_drift:
                vx = vx + hdt * ax
                vz = vz + hdt * az
                x = x + dt * vx
                z = z + dt * vz
                g[0, 0, i] = x
                g[0, 1, i] = z
                g[3, 0, i] = vx + hdt * ax
                g[3, 1, i] = vz + hdt * az
                acc[0, i] = 0.0
                acc[1, i] = geff
                ddx = x - ref[0, i]
                ddz = z - ref[1, i]
                within = (ddx * ddx + ddz * ddz <= half_skin2) & inside_box(x, z, width)
                alarm |= not within
            else:
                g[2, 0, i] = ax
                g[2, 1, i] = az
            g[1, 0, i] = vx
            g[1, 1, i] = vz
        if do_obs:
            _add_sample(obs, n, sz, sv2, svx, svz, 1.0)
        return alarm

    return verlet_pass


_V_DRIFT = _make_verlet_pass(False, True, False)
_V_KICK_DRIFT = _make_verlet_pass(True, True, False)
_V_KICK_OBS_DRIFT = _make_verlet_pass(True, True, True)
_V_KICK = _make_verlet_pass(True, False, False)
_V_KICK_OBS = _make_verlet_pass(True, False, True)


@njit(cache=True, error_model="numpy")
def _verlet_steps(g, n_steps, step0, dt, prm, nl_i, nl_j, nl_n, ref, head, nxt, buf, cidx, acc, obs, info):
    err = info[1:4].copy()
    err[:] = 0
    acc_amp = prm[P_ACC_AMP]
    omega = prm[P_OMEGA]
    grav = prm[P_G]
    x = g[0, 0]
    z = g[0, 1]
    npc = 0
    nw = 0
    alarm = _V_DRIFT(g, acc, ref, dt, -grav + acc_amp * math.sin(omega * ((step0 + 1) * dt)), prm, obs)
    for s in range(n_steps):
        step = step0 + s + 1
        npc, nw = _step_forces(x, z, g[3, 0], g[3, 1], 1.0, alarm, s == 0, prm, nl_i, nl_j, nl_n, ref, head,
                               nxt, buf, cidx, acc, err, npc, nw)
        if err[0] != 0:
            _report(info, err, step, npc, nw, s)
            info[7] = nl_n[1]
            return
        sample = step % OBS_EVERY == 0
        if s < n_steps - 1:
            geff = -grav + acc_amp * math.sin(omega * ((step + 1) * dt))
            if sample:
                alarm = _V_KICK_OBS_DRIFT(g, acc, ref, dt, geff, prm, obs)
            else:
                alarm = _V_KICK_DRIFT(g, acc, ref, dt, geff, prm, obs)
        elif sample:
            _V_KICK_OBS(g, acc, ref, dt, 0.0, prm, obs)
        else:
            _V_KICK(g, acc, ref, dt, 0.0, prm, obs)
    _report(info, err, step0 + n_steps, npc, nw, n_steps)
    info[7] = nl_n[1]


@njit(cache=True, error_model="numpy")
def accelerations_at(x, z, vx, vz, t, prm, nl_i, nl_j, nl_n, ref, head, nxt, buf, cidx, acc, info):
    """One force evaluation (fresh pair list) for initialising an integrator."""
    err = info[1:4].copy()
    err[:] = 0
    old = ftz_enter()
    geff = -prm[P_G] + prm[P_ACC_AMP] * math.sin(prm[P_OMEGA] * t)
    acc[0, :] = 0.0
    acc[1, :] = geff
    # as after an alarm: classify an escaped or NaN grain, else build the list
    npc, nw = _step_forces(x, z, vx, vz, 1.0, True, True, prm, nl_i, nl_j, nl_n, ref, head, nxt, buf, cidx, acc, err, 0, 0)
    ftz_exit(old)
    _report(info, err, 0, npc, nw, 0)
    info[7] = nl_n[1]
