"""Time integrators: fifth-order Gear predictor–corrector and velocity Verlet.

Both run a whole chunk of steps inside one compiled call. The order of one step is

    predict → (rebuild the pair list if a grain moved > skin/2) → forces at the
    predicted positions and velocities → correct → accumulate observables.

The pair list carries over from one chunk to the next (``lists.stale`` set asks for a
rebuild before the first step), so a chunk boundary costs no rebuild; a checkpoint
stores the list (and the contacts' history) with the state, so a run resumed from a
chunk boundary is bit-identical to an uninterrupted one.

State layout ``g[k, c, i]``: derivative order k, component c (0 = x, 1 = z, 2 = the
rotation angle φ when grains rotate), grain i.

* Gear (Allen & Tildesley, App. E): scaled derivatives ``g[k] = dt^k/k! · d^k r/dt^k``
  for k = 0..5. Predictor: the Pascal-triangle Taylor step. Corrector with
  ``Δ = dt²/2 · a(predicted) − g[2]`` and the coefficients for second-order equations
  with velocity-dependent forces, (3/16, 251/360, 1, 11/18, 1/6, 1/60). The angle is
  integrated by the same scheme.
* Velocity Verlet: ``g[0]`` position, ``g[1]`` velocity, ``g[2]`` acceleration, ``g[3]``
  scratch. The dashpots see the explicit velocity estimate ``v + a dt``.

Kernels are specialised per contact model by :func:`make_kernels`: the law's module
(:mod:`vibrobed.contact.laws`) and the friction, rotation and polydispersity switches are
compile-time constants (closure cells); the kernels call the law's compiled functions
through its module, inlined. numba keys its on-disk cache on the pickled closure cells:
a module pickles by its name and bools by value, so the keys are the same in every
process, whereas a compiled function in a cell pickles with a fresh id each time (every
start would recompile and add a cache entry). The paper's model (linear, viscous, equal
disks, no rotation) runs the vectorised passes of :mod:`.forces`; every other combination
the passes of :mod:`.generic`.

Subnormal floats: in free flight and in resting contacts the Gear corrections of the
higher derivatives (and the velocities of a bed at rest) decay geometrically into
subnormal numbers, which are ~100× slower on x86. On x86-64 every kernel runs in the
CPU's flush-to-zero mode (:mod:`.fpenv`), which costs nothing; elsewhere the
corrector flushes |g[k]| below ``TINY`` = 1e-200 (in units of mm) to zero in software,
10²⁰⁰ below any physical scale.

``obs`` accumulates on every OBS_EVERY-th step: [samples, ⟨z⟩, ⟨v²⟩, |v_cm|²] (⟨⟩ = mean over grains).
The kernel fills ``report`` (:data:`.layout.REPORT`) after each chunk.
"""

from __future__ import annotations

from functools import cache
from types import ModuleType, SimpleNamespace

from vibrobed._jit import njit, variant_njit
from vibrobed.contact import registry
from vibrobed.contact.laws import linear as paper_law
from vibrobed.engines.soft.kernels.drive import g_eff
from vibrobed.engines.soft.kernels.forces import classify_escape, inside_box, pair_forces, wall_candidates, wall_forces
from vibrobed.engines.soft.kernels.fpenv import HARDWARE_FTZ, ftz_enter, ftz_exit
from vibrobed.engines.soft.kernels.generic import carry_history, generic_pair_forces, generic_wall_forces, save_history
from vibrobed.engines.soft.kernels.layout import ERR_CAPACITY
from vibrobed.engines.soft.kernels.neighbours import build_pairs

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


@njit(cache=True, error_model="numpy", inline="always")
def _flush(v):
    if SOFT_FLUSH:
        return v if abs(v) >= TINY else 0.0
    return v


@njit(cache=True, error_model="numpy", inline="always")
def _rebuild(hist_on, x, z, p, lists, grains, report):
    """Rebuild the pair list and the wall candidates; count the rebuild. With per-contact
    history, each contact's history follows it into the new list."""
    n = x.size
    m = save_history(lists, n) if hist_on else 0
    npairs = build_pairs(x, z, p.width, p.cutoff, lists.head, lists.nxt, lists.pi, lists.pj, lists.ref)
    if npairs > lists.pi.size:
        r = report[0]
        r.status = ERR_CAPACITY
        r.grain = 0
        npairs = lists.pi.size
    lists.n_pairs[0] = npairs
    lists.rebuilds[0] += 1
    lists.stale[0] = 0
    if hist_on:
        carry_history(lists, n, m)
    wall_candidates(x, z, grains.rad, p.skin, p.width, lists.cand, lists.wall_counts)


@njit(cache=True, error_model="numpy", inline="always")
def _step_forces(law, paper, friction, rotation, poly, hist_on, walls, x, z, vx, vz, om, vscale, alarm, first, p, lists,
                 grains, acc, report, npc, nw):
    """The force part of one step, after the sweep has set ``acc`` to the field: on an
    alarm classify an escaped or NaN grain (recorded in ``report``), else rebuild the list
    if needed; then wall forces on the candidates and pair forces. Returns (pair
    contacts, wall contacts); on an error the previous counts. ``law``: the law's module;
    ``paper``: it is the paper's (linear) law, whose model without friction, rotation and
    polydispersity runs the passes of :mod:`.forces`; ``hist_on``: the model keeps
    per-pair history (Coulomb friction, or a law that declares a ``HISTORY`` slot); ``walls``: bit 0 the side
    walls, bit 1 the bottom are Coulomb (their history per grain and wall is kept when either is, or ``hist_on``).
    Coulomb walls on the paper's pairs take the generic wall pass beside the fast pair pass."""
    fast = paper and not friction and not rotation and not poly
    wall_hist = hist_on or walls != 0
    if alarm:
        classify_escape(x, z, p.width, report)
    if report[0].status != 0:
        return npc, nw
    if alarm or (first and lists.stale[0] != 0):
        _rebuild(hist_on, x, z, p, lists, grains, report)
    aw = acc[acc.shape[0] - 1]  # the angular row with rotation (unused without)
    if fast and walls == 0:
        nw = wall_forces(x, z, vx, vz, vscale, acc[0], acc[1], lists.cand, lists.wall_counts, p)
    else:
        nw = generic_wall_forces(law, walls, rotation, poly, wall_hist, x, z, vx, vz, om, vscale, acc[0], acc[1], aw,
                                 lists, grains, p)
    if fast:
        npc = pair_forces(x, z, vx, vz, vscale, acc[0], acc[1], lists, p, report)
    else:
        npc = generic_pair_forces(law, friction, rotation, poly, hist_on, x, z, vx, vz, om, vscale, acc[0], acc[1], aw,
                                  lists, grains, p, report)
    return npc, nw


@njit(cache=True, error_model="numpy")
def _report(report, step, npc, nw, done, lists):
    r = report[0]
    r.step = step
    r.pair_contacts = npc
    r.wall_contacts = nw
    r.done = done
    r.rebuilds = lists.rebuilds[0]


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


def _variant_tag(law: ModuleType, friction: bool, rotation: bool, poly: bool, history: bool, walls: int) -> str:
    return f"{law.__name__.rsplit('.', 1)[-1]}_f{int(friction)}r{int(rotation)}p{int(poly)}h{int(history)}w{int(walls)}"


def _make_gear_pass(do_correct: bool, do_predict: bool, do_obs: bool, rotation: bool):
    """Compile one specialisation of the per-grain sweep (the flags must be
    compile-time constants, or the loop does not vectorise)."""

    @variant_njit(f"c{int(do_correct)}p{int(do_predict)}o{int(do_obs)}r{int(rotation)}", error_model="numpy",
                   fastmath=FASTMATH)
    def gear_pass(g, acc, ref, h2, inv_dt, geff, p, obs):
        """One vectorised sweep over the grains: correct (from ``acc``), accumulate the
        observables (if ``do_obs``), predict the next step, and set ``acc`` to the field
        there (walls and pairs add to it).

        Returns the alarm: raised when a grain moved more than skin/2 since the list was
        built, or is out of the box or NaN; the caller then tells which
        (:func:`.forces.classify_escape`).
        """
        n = g.shape[2]
        width = p.width
        half_skin2 = (0.5 * p.skin) ** 2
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
        if rotation:  # the angle in a loop of its own: in the one above it stops the vectoriser (3.6× slower)
            for i in range(n):
                a0, a1, a2, a3, a4, a5 = g[0, 2, i], g[1, 2, i], g[2, 2, i], g[3, 2, i], g[4, 2, i], g[5, 2, i]
                if do_correct:
                    a0, a1, a2, a3, a4, a5 = _gear_correct(a0, a1, a2, a3, a4, a5, h2 * acc[2, i] - a2)
                if do_predict:
                    a0, a1, a2, a3, a4, a5 = _gear_predict(a0, a1, a2, a3, a4, a5)
                    acc[2, i] = 0.0
                g[0, 2, i], g[1, 2, i], g[2, 2, i], g[3, 2, i], g[4, 2, i], g[5, 2, i] = a0, a1, a2, a3, a4, a5
        if do_obs:
            _add_sample(obs, n, sz, sv2, svx, svz, inv_dt)
        return alarm

    return gear_pass


def _make_verlet_pass(do_kick: bool, do_drift: bool, do_obs: bool, rotation: bool):
    """Compile one specialisation of the velocity-Verlet sweep (compile-time flags).

    Between chunks g[1] is the velocity and g[2] the acceleration at the current step;
    inside a chunk g[1] holds the half-step velocity, and the closing kick of step s and
    the half kick and drift of step s + 1 run in one sweep, as for Gear.
    """

    @variant_njit(f"k{int(do_kick)}d{int(do_drift)}o{int(do_obs)}r{int(rotation)}", error_model="numpy",
                   fastmath=FASTMATH)
    def verlet_pass(g, acc, ref, dt, geff, p, obs):
        """Kick with ``acc`` (if ``do_kick``; observables if ``do_obs``), then half kick
        and drift (if ``do_drift``): positions, the velocity estimate ``v + a dt`` for
        the dashpots in g[3], the field g_eff in ``acc``. Returns the alarm (as for the
        Gear sweep)."""
        n = g.shape[2]
        hdt = 0.5 * dt
        width = p.width
        half_skin2 = (0.5 * p.skin) ** 2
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
        if rotation:  # the angle in a loop of its own, as for Gear (keeps the loop above vectorised)
            for i in range(n):
                aa = acc[2, i] if do_kick else g[2, 2, i]
                w = _flush(g[1, 2, i] + hdt * aa) if do_kick else g[1, 2, i]
                if do_drift:
                    w = w + hdt * aa
                    g[0, 2, i] += dt * w
                    g[3, 2, i] = w + hdt * aa
                    acc[2, i] = 0.0
                else:
                    g[2, 2, i] = aa
                g[1, 2, i] = w
        if do_obs:
            _add_sample(obs, n, sz, sv2, svx, svz, 1.0)
        return alarm

    return verlet_pass


_G = {rot: [_make_gear_pass(c, pr, o, rot) for c, pr, o in
            ((False, True, False), (True, True, False), (True, True, True), (True, False, True), (True, False, False))]
      for rot in (False, True)}
_V = {rot: [_make_verlet_pass(k, d, o, rot) for k, d, o in
            ((False, True, False), (True, True, False), (True, True, True), (True, False, False), (True, False, True))]
      for rot in (False, True)}
# module-level names: kernels reach the passes as globals, never through closure cells; the five Gear
# passes without rotation are public (GEAR_*), for profilers of a step (benchmarks/speed/profile_step.py)
(GEAR_PREDICT, GEAR_CORRECT_PREDICT, GEAR_CORRECT_OBS_PREDICT, GEAR_CORRECT_OBS, GEAR_CORRECT) = _G[False]
(_PREDICT_R, _CORRECT_PREDICT_R, _CORRECT_OBS_PREDICT_R, _CORRECT_OBS_R, _CORRECT_R) = _G[True]
(_V_DRIFT, _V_KICK_DRIFT, _V_KICK_OBS_DRIFT, _V_KICK, _V_KICK_OBS) = _V[False]
(_V_DRIFT_R, _V_KICK_DRIFT_R, _V_KICK_OBS_DRIFT_R, _V_KICK_R, _V_KICK_OBS_R) = _V[True]


def _make_gear_run(law: ModuleType, paper: bool, friction: bool, rotation: bool, poly: bool, history: bool, walls: int):
    @variant_njit(_variant_tag(law, friction, rotation, poly, history, walls), error_model="numpy")
    def run(g, n_steps, step0, p, lists, grains, acc, obs, report):
        """Advance the scaled Gear state ``g`` by ``n_steps`` steps of ``p.dt``.

        The corrector of step s and the predictor of step s + 1 run in one fused sweep over
        the grains; wall forces (candidates only) and pair forces follow.
        """
        old = ftz_enter()
        dt = p.dt
        inv_dt = 1.0 / dt
        h2 = 0.5 * dt * dt
        ref = lists.ref
        x = g[0, 0]
        z = g[0, 1]
        om = g[1, g.shape[1] - 1]
        npc = 0
        nw = 0
        geff = g_eff(p, (step0 + 1) * dt)
        if rotation:
            alarm = _PREDICT_R(g, acc, ref, h2, inv_dt, geff, p, obs)
        else:
            alarm = GEAR_PREDICT(g, acc, ref, h2, inv_dt, geff, p, obs)
        for s in range(n_steps):
            step = step0 + s + 1
            npc, nw = _step_forces(law, paper, friction, rotation, poly, history, walls, x, z, g[1, 0], g[1, 1], om, inv_dt, alarm, s == 0,
                                   p, lists, grains, acc, report, npc, nw)
            if report[0].status != 0:
                _report(report, step, npc, nw, s, lists)
                ftz_exit(old)
                return
            sample = step % OBS_EVERY == 0
            if s < n_steps - 1:
                geff = g_eff(p, (step + 1) * dt)
                if rotation:
                    if sample:
                        alarm = _CORRECT_OBS_PREDICT_R(g, acc, ref, h2, inv_dt, geff, p, obs)
                    else:
                        alarm = _CORRECT_PREDICT_R(g, acc, ref, h2, inv_dt, geff, p, obs)
                elif sample:
                    alarm = GEAR_CORRECT_OBS_PREDICT(g, acc, ref, h2, inv_dt, geff, p, obs)
                else:
                    alarm = GEAR_CORRECT_PREDICT(g, acc, ref, h2, inv_dt, geff, p, obs)
            elif rotation:
                if sample:
                    _CORRECT_OBS_R(g, acc, ref, h2, inv_dt, 0.0, p, obs)
                else:
                    _CORRECT_R(g, acc, ref, h2, inv_dt, 0.0, p, obs)
            elif sample:
                GEAR_CORRECT_OBS(g, acc, ref, h2, inv_dt, 0.0, p, obs)
            else:
                GEAR_CORRECT(g, acc, ref, h2, inv_dt, 0.0, p, obs)
        _report(report, step0 + n_steps, npc, nw, n_steps, lists)
        ftz_exit(old)

    return run


def _make_verlet_run(law: ModuleType, paper: bool, friction: bool, rotation: bool, poly: bool, history: bool, walls: int):
    @variant_njit(_variant_tag(law, friction, rotation, poly, history, walls), error_model="numpy")
    def run(g, n_steps, step0, p, lists, grains, acc, obs, report):
        """Advance the velocity-Verlet state ``g`` by ``n_steps`` steps."""
        old = ftz_enter()
        dt = p.dt
        ref = lists.ref
        x = g[0, 0]
        z = g[0, 1]
        om = g[3, g.shape[1] - 1]
        npc = 0
        nw = 0
        geff = g_eff(p, (step0 + 1) * dt)
        if rotation:
            alarm = _V_DRIFT_R(g, acc, ref, dt, geff, p, obs)
        else:
            alarm = _V_DRIFT(g, acc, ref, dt, geff, p, obs)
        for s in range(n_steps):
            step = step0 + s + 1
            npc, nw = _step_forces(law, paper, friction, rotation, poly, history, walls, x, z, g[3, 0], g[3, 1], om, 1.0, alarm, s == 0,
                                   p, lists, grains, acc, report, npc, nw)
            if report[0].status != 0:
                _report(report, step, npc, nw, s, lists)
                ftz_exit(old)
                return
            sample = step % OBS_EVERY == 0
            if s < n_steps - 1:
                geff = g_eff(p, (step + 1) * dt)
                if rotation:
                    if sample:
                        alarm = _V_KICK_OBS_DRIFT_R(g, acc, ref, dt, geff, p, obs)
                    else:
                        alarm = _V_KICK_DRIFT_R(g, acc, ref, dt, geff, p, obs)
                elif sample:
                    alarm = _V_KICK_OBS_DRIFT(g, acc, ref, dt, geff, p, obs)
                else:
                    alarm = _V_KICK_DRIFT(g, acc, ref, dt, geff, p, obs)
            elif rotation:
                if sample:
                    _V_KICK_OBS_R(g, acc, ref, dt, 0.0, p, obs)
                else:
                    _V_KICK_R(g, acc, ref, dt, 0.0, p, obs)
            elif sample:
                _V_KICK_OBS(g, acc, ref, dt, 0.0, p, obs)
            else:
                _V_KICK(g, acc, ref, dt, 0.0, p, obs)
        _report(report, step0 + n_steps, npc, nw, n_steps, lists)
        ftz_exit(old)

    return run


def _make_accelerations(law: ModuleType, paper: bool, friction: bool, rotation: bool, poly: bool, history: bool, walls: int):
    @variant_njit(_variant_tag(law, friction, rotation, poly, history, walls), error_model="numpy")
    def accelerations_at(g, vel, t, p, lists, grains, acc, report):
        """One force evaluation (fresh pair list) at time ``t`` for initialising an integrator;
        ``vel`` holds the velocities (mm/cs; the angular one last with rotation)."""
        old = ftz_enter()
        acc[:, :] = 0.0
        acc[1, :] = g_eff(p, t)
        om = vel[vel.shape[0] - 1]
        # as after an alarm: classify an escaped or NaN grain, else build the list
        npc, nw = _step_forces(law, paper, friction, rotation, poly, history, walls, g[0, 0], g[0, 1], vel[0], vel[1], om, 1.0, True, True,
                               p, lists, grains, acc, report, 0, 0)
        ftz_exit(old)
        _report(report, 0, npc, nw, 0, lists)

    return accelerations_at


def make_kernels(law: ModuleType | str | int, friction: bool, rotation: bool, poly: bool, history: bool,
                 walls: int = -1) -> SimpleNamespace:
    """The compiled kernels of one contact model: ``gear5``, ``verlet`` (each
    ``run(g, n_steps, step0, params, lists, grains, acc, obs, report)``) and
    ``accelerations_at``. ``law``: the law's module, its name or its index in
    :data:`~vibrobed.contact.registry.LAW_NAMES`; ``walls``: the walls' tangential laws
    (:attr:`vibrobed.contact.model.ContactModel.wall_modes`; default: as the pairs). Compiled on first use,
    then cached on disk."""
    if not isinstance(law, ModuleType):
        law = registry.law(registry.LAW_NAMES[law] if isinstance(law, int) else law).module
    if walls < 0:
        walls = 3 if friction else 0
    return _kernels(law, bool(friction), bool(rotation), bool(poly), bool(history), int(walls))


@cache
def _kernels(law: ModuleType, friction: bool, rotation: bool, poly: bool, history: bool, walls: int) -> SimpleNamespace:
    key = (law, law is paper_law, friction, rotation, poly, history, walls)
    return SimpleNamespace(gear5=_make_gear_run(*key), verlet=_make_verlet_run(*key),
                           accelerations_at=_make_accelerations(*key))


INTEGRATORS = ("gear5", "verlet")
