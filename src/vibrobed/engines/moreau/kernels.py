"""The hot loop of contact dynamics: Moreau–Jean time steps of rigid disks, contacts solved by Gauss–Seidel.

One step of length h from t = step·h (the container frame: the walls at rest, the uniform acceleration
a(t) = −g + A0 ω² sin ω t; docs/moreau-engine.md):

1. the midpoint q_m = q + (h/2) v⁻; the contacts are the pairs and walls whose gap at q_m is ≤ v_rest h (a slow
   approach to a small gap may close it by the step's end, not more; a fast one waits for a midpoint in contact);
2. each contact's targets from the velocities v⁻ at the step's start: an impact (approach u_n⁻ < −v_rest)
   leaves with u_n⁺ = −ε u_n⁻ and, where it sticks, u_t⁺ = −b u_t⁻ (b: β0 of a Coulomb partner, minus the
   viscous factor of a partner without μ); a slower contact lasts: u_n⁺ = 0, u_t⁺ = 0; a contact that pressed
   the step before is a lasting one too;
3. the free velocities v⁻ + h a(t + h/2), then the impulses (p_n, p_t) of every contact at once, by
   Gauss–Seidel sweeps over the contacts (each contact's local problem is solved exactly: for disks the
   normal and tangential parts of its Delassus matrix are uncoupled), warm-started from the last step's:
   p_n ≥ 0 with u_n⁺ ≥ target (complementary), |p_t| ≤ μ p_n with the slip's target where it sticks;
4. where the impulses raised the kinetic energy above the free velocities' (Newton's law at simultaneous impacts
   can), the step's impacts are solved again plastic (ε = 0, b = 0);
5. q⁺ = q_m + (h/2) v⁺.

A contact's normal n points from its partner to grain i (a wall is the partner), t = (−n_z, n_x); the grain
takes P = p_n n + p_t t at its contact point, the partner −P. With the slip u_t = (v_i − v_j)·t − ω_i R_i − ω_j R_j
both spins change by −R p_t / I. Rotation off: 1/I = 0.
"""

from __future__ import annotations

import math

import numpy as np

from vibrobed._jit import njit

BOTTOM, LEFT, RIGHT = -1, -2, -3  # the partner index of a wall contact
STANDARD_STENCIL = ((0, 0), (1, 0), (-1, 1), (0, 1), (1, 1))

# the parameter vector (float64) the loop takes
(P_H, P_WIDTH, P_GRAV, P_AMP, P_OMEGA, P_VREST, P_TOL, P_ITER, P_OVERLAP, P_CELL,
 P_EPS_PAIR, P_EPS_BOTTOM, P_EPS_SIDE, P_MU_PAIR, P_MU_BOTTOM, P_MU_SIDE, P_B_PAIR, P_B_BOTTOM, P_B_SIDE,
 P_RELAX) = range(20)
N_PARAMS = 20
# the report vector (int64): status, steps done, impacts, Gauss–Seidel sweeps, steps not converged, the grain and
# partner of an error, contacts at the end
(R_STATUS, R_STEPS, R_IMPACTS, R_SWEEPS, R_UNCONVERGED, R_GRAIN, R_OTHER, R_CONTACTS, R_WALLS, R_PLASTIC,
 R_PLASTIC_IMPACTS) = range(11)
N_REPORT = 11
OK, TOO_MANY_CONTACTS, OVERLAP, NOT_FINITE = 0, 201, 202, 203  # disjoint from the other engines' codes


@njit(cache=True)
def find_contacts(xm, rad, width, cell, alert, ci, cj, cnx, cnz, cg):
    """The contacts at the midpoint positions ``xm`` whose gap is at most ``alert``: walls first, then pairs (i < j)
    by cells; fills the contact arrays (``cg``: the gap) and returns their number, −1 when they do not fit, and the
    deepest overlap (−the smallest gap)."""
    n = xm.shape[0]
    cap = ci.shape[0]
    k = 0
    deepest = 0.0
    for i in range(n):
        r = rad[i]
        for side in range(3):
            if side == 0:
                g = xm[i, 1] - r
                nx, nz, who = 0.0, 1.0, BOTTOM
            elif side == 1:
                g = xm[i, 0] - r
                nx, nz, who = 1.0, 0.0, LEFT
            else:
                g = width - xm[i, 0] - r
                nx, nz, who = -1.0, 0.0, RIGHT
            if g <= alert:
                if k >= cap:
                    return -1, deepest
                ci[k], cj[k], cnx[k], cnz[k], cg[k] = i, who, nx, nz, g
                deepest = max(deepest, -g)
                k += 1
    ncx = max(1, int(width / (cell + alert)))
    cw = width / ncx
    zmax = 0.0
    for i in range(n):
        zmax = max(zmax, xm[i, 1])
    ncz = min(int(zmax / cw) + 1, 4 * n + 4)
    head = np.full(ncx * ncz, -1, np.int64)
    nxt = np.full(n, -1, np.int64)
    for i in range(n):
        a = min(max(int(xm[i, 0] / cw), 0), ncx - 1)
        b = min(max(int(xm[i, 1] / cw), 0), ncz - 1)
        c = b * ncx + a
        nxt[i] = head[c]
        head[c] = i
    for b in range(ncz):
        for a in range(ncx):
            i = head[b * ncx + a]
            while i >= 0:
                for da, db in STANDARD_STENCIL:
                    a2, b2 = a + da, b + db
                    if a2 < 0 or a2 >= ncx or b2 >= ncz:
                        continue
                    j = nxt[i] if (da == 0 and db == 0) else head[b2 * ncx + a2]
                    while j >= 0:
                        dx = xm[i, 0] - xm[j, 0]
                        dz = xm[i, 1] - xm[j, 1]
                        s = rad[i] + rad[j]
                        d2 = dx * dx + dz * dz
                        if d2 <= (s + alert) * (s + alert):
                            d = math.sqrt(d2)
                            if k >= cap:
                                return -1, deepest
                            lo, hi = (i, j) if i < j else (j, i)
                            sign = 1.0 if lo == i else -1.0
                            ci[k], cj[k], cg[k] = lo, hi, d - s
                            if d > 0.0:
                                cnx[k], cnz[k] = sign * dx / d, sign * dz / d
                            else:
                                cnx[k], cnz[k] = 0.0, 1.0
                            deepest = max(deepest, s - d)
                            k += 1
                        j = nxt[j]
                i = nxt[i]
    return k, deepest


@njit(cache=True)
def _relative(c, ci, cj, cnx, cnz, v, w, rad):
    """(u_n, u_t) of contact ``c``."""
    i, j = ci[c], cj[c]
    nx, nz = cnx[c], cnz[c]
    dvx, dvz = v[i, 0], v[i, 1]
    spin = w[i] * rad[i]
    if j >= 0:
        dvx -= v[j, 0]
        dvz -= v[j, 1]
        spin += w[j] * rad[j]
    return dvx * nx + dvz * nz, -dvx * nz + dvz * nx - spin


@njit(cache=True)
def _apply(c, pn, pt, ci, cj, cnx, cnz, v, w, rad, invm, invi):
    """Give grain i the impulse P = pn n + pt t at its contact point and its partner −P."""
    i, j = ci[c], cj[c]
    px = pn * cnx[c] - pt * cnz[c]
    pz = pn * cnz[c] + pt * cnx[c]
    v[i, 0] += px * invm[i]
    v[i, 1] += pz * invm[i]
    w[i] -= rad[i] * pt * invi[i]
    if j >= 0:
        v[j, 0] -= px * invm[j]
        v[j, 1] -= pz * invm[j]
        w[j] -= rad[j] * pt * invi[j]


@njit(cache=True)
def gauss_seidel(k, ci, cj, cnx, cnz, tn, tt, mu, pn, pt, v, w, rad, invm, invi, tol, max_sweeps, relax=1.0):
    """Solve the k contacts' impulses (pn, pt: the warm start in, the solution out) for the targets tn, tt; ``v``,
    ``w`` are the free velocities in and v⁺ out. A sweep that found no contact's conditions violated by more than
    ``tol`` [mm/cs] ends the solve (u_n = target where p_n > 0, u_n ≥ target where not; the target slip where
    |p_t| < μ p_n, a slip against p_t where the cone binds). Returns the sweeps taken, negative when ``max_sweeps``
    did not get there. (The impulses of a hyperstatic network are not unique; the velocities are.)"""
    wn = np.empty(k)
    wt = np.empty(k)
    for c in range(k):
        i, j = ci[c], cj[c]
        a = invm[i]
        b = invm[i] + rad[i] * rad[i] * invi[i]
        if j >= 0:
            a += invm[j]
            b += invm[j] + rad[j] * rad[j] * invi[j]
        wn[c] = 1.0 / a
        wt[c] = 1.0 / b
        if pn[c] != 0.0 or pt[c] != 0.0:
            _apply(c, pn[c], pt[c], ci, cj, cnx, cnz, v, w, rad, invm, invi)
    for sweep in range(max_sweeps):
        residual = 0.0  # the largest violation of a contact's conditions before its update [velocity]
        for c in range(k):
            un, ut = _relative(c, ci, cj, cnx, cnz, v, w, rad)
            if pn[c] > 0.0:
                r = abs(un - tn[c])
                if abs(pt[c]) < mu[c] * pn[c]:
                    r = max(r, abs(ut - tt[c]))
                elif pt[c] != 0.0:
                    r = max(r, (ut - tt[c]) * (1.0 if pt[c] > 0.0 else -1.0))
            else:
                r = tn[c] - un
            residual = max(residual, r)
            n_new = max(0.0, pn[c] + relax * (tn[c] - un) * wn[c])
            t_new = pt[c] + relax * (tt[c] - ut) * wt[c]
            if n_new == 0.0:  # no normal impulse, no friction (and inf · 0 is no cap)
                t_new = 0.0
            elif mu[c] < math.inf:
                cap = mu[c] * n_new
                if t_new > cap:
                    t_new = cap
                elif t_new < -cap:
                    t_new = -cap
            dn, dt = n_new - pn[c], t_new - pt[c]
            if dn != 0.0 or dt != 0.0:
                _apply(c, dn, dt, ci, cj, cnx, cnz, v, w, rad, invm, invi)
                pn[c], pt[c] = n_new, t_new
        if residual <= tol:
            return sweep + 1
    return -max_sweeps


@njit(cache=True)
def _energy(v, w, invm, invi):
    """Kinetic energy, translation and rotation (1/I = 0: none)."""
    e = 0.0
    for i in range(v.shape[0]):
        e += (v[i, 0] * v[i, 0] + v[i, 1] * v[i, 1]) / invm[i]
        if invi[i] > 0.0:
            e += w[i] * w[i] / invi[i]
    return 0.5 * e


@njit(cache=True)
def run_steps(x, v, w, rad, invm, invi, par, step0, n_steps, obs, keep_keys, keep_pn, keep_pt, n_keep, report):
    """Advance ``n_steps`` Moreau–Jean steps from step ``step0`` (t = step·h), adding one sample per step to ``obs``
    ([samples, Σ⟨z⟩, Σ⟨v²⟩, Σ|v_cm|²]). ``keep_*``: the last step's contacts (sorted keys, impulses) in and out,
    ``n_keep[0]`` how many. ``report`` (R_*) out."""
    n = x.shape[0]
    h = par[P_H]
    width = par[P_WIDTH]
    cap = keep_keys.shape[0]
    ci = np.empty(cap, np.int64)
    cj = np.empty(cap, np.int64)
    cnx = np.empty(cap)
    cnz = np.empty(cap)
    cg = np.empty(cap)
    tn = np.empty(cap)
    tt = np.empty(cap)
    mu = np.empty(cap)
    pn = np.empty(cap)
    pt = np.empty(cap)
    keys = np.empty(cap, np.int64)
    impact = np.zeros(cap, np.bool_)
    pn0 = np.empty(cap)
    pt0 = np.empty(cap)
    v0 = np.empty_like(v)
    w0 = np.empty_like(w)
    xm = np.empty_like(x)
    for r in range(N_REPORT):
        report[r] = 0
    max_sweeps = int(par[P_ITER])
    for s in range(n_steps):
        t_mid = (step0 + s + 0.5) * h
        acc = -par[P_GRAV] + par[P_AMP] * par[P_OMEGA] ** 2 * math.sin(par[P_OMEGA] * t_mid)
        for i in range(n):
            xm[i, 0] = x[i, 0] + 0.5 * h * v[i, 0]
            xm[i, 1] = x[i, 1] + 0.5 * h * v[i, 1]
        k, deepest = find_contacts(xm, rad, width, par[P_CELL], par[P_VREST] * h, ci, cj, cnx, cnz, cg)
        if k < 0:
            report[R_STATUS] = TOO_MANY_CONTACTS
            return
        if deepest > par[P_OVERLAP]:
            report[R_STATUS] = OVERLAP
            for c in range(k):  # name the deepest contact
                if -cg[c] >= deepest:
                    report[R_GRAIN], report[R_OTHER] = ci[c], cj[c]
            return
        m = 0
        n_impacts = 0
        for c in range(k):  # the targets, from the velocities at the step's start; keep the contacts that act
            un, ut = _relative(c, ci, cj, cnx, cnz, v, w, rad)
            if cg[c] > 0.0 and un < -par[P_VREST]:
                continue  # a fast approach meets its contact at a later step's midpoint: an impact there
            j = cj[c]
            if j >= 0:
                eps, mc, b = par[P_EPS_PAIR], par[P_MU_PAIR], par[P_B_PAIR]
            elif j == BOTTOM:
                eps, mc, b = par[P_EPS_BOTTOM], par[P_MU_BOTTOM], par[P_B_BOTTOM]
            else:
                eps, mc, b = par[P_EPS_SIDE], par[P_MU_SIDE], par[P_B_SIDE]
            key = ci[c] * (n + 3) + j + 3
            p_n, p_t = 0.0, 0.0  # the warm start: the last step's impulses of the same contact
            if n_keep[0] > 0:
                q = np.searchsorted(keep_keys[:n_keep[0]], key)
                if q < n_keep[0] and keep_keys[q] == key:
                    p_n, p_t = keep_pn[q], keep_pt[q]
            ci[m], cj[m], cnx[m], cnz[m], cg[m], mu[m] = ci[c], j, cnx[c], cnz[c], cg[c], mc
            keys[m], pn[m], pt[m] = key, p_n, p_t
            impact[m] = False
            if cg[c] > 0.0:  # a slow approach to a gap: it may close the gap by the step's end, not more
                tn[m] = -2.0 * cg[c] / h
                tt[m] = 0.0
            elif un < -par[P_VREST] and p_n == 0.0:  # an impact: a contact that did not press the last step
                tn[m] = -eps * un
                tt[m] = -b * ut
                impact[m] = True
                n_impacts += 1
            else:
                # a lasting contact keeps its overlap (an impact's h u/2 at most): a target that opened it would be
                # infeasible for a row jammed between the walls (13 d0 in a box 13 d0 wide), and the solve would diverge
                tn[m] = 0.0
                tt[m] = 0.0
            m += 1
        k = m
        for i in range(n):
            v[i, 1] += h * acc
        if n_impacts:  # keep the free state: the solve may have to be redone
            v0[:, :] = v
            w0[:] = w
            pn0[:k] = pn[:k]
            pt0[:k] = pt[:k]
        sweeps = gauss_seidel(k, ci, cj, cnx, cnz, tn, tt, mu, pn, pt, v, w, rad, invm, invi, par[P_TOL], max_sweeps,
                              par[P_RELAX])
        if n_impacts and _energy(v, w, invm, invi) > _energy(v0, w0, invm, invi) * (1.0 + 1e-12):
            # Newton's law at simultaneous impacts made energy (it can, where their normals are coupled): this step's
            # impacts are solved plastic (ε = 0, b = 0), which dissipates
            v[:, :] = v0
            w[:] = w0
            for c in range(k):
                pn[c], pt[c] = pn0[c], pt0[c]
                if impact[c]:
                    tn[c], tt[c] = 0.0, 0.0
            more = gauss_seidel(k, ci, cj, cnx, cnz, tn, tt, mu, pn, pt, v, w, rad, invm, invi, par[P_TOL], max_sweeps,
                               par[P_RELAX])
            sweeps = (abs(sweeps) + abs(more)) * (1 if more > 0 else -1)
            report[R_PLASTIC] += 1
            report[R_PLASTIC_IMPACTS] += n_impacts
        else:
            report[R_IMPACTS] += n_impacts
        if sweeps < 0:
            report[R_UNCONVERGED] += 1
            sweeps = -sweeps
        report[R_SWEEPS] += sweeps
        order = np.argsort(keys[:k])
        for m in range(k):
            keep_keys[m] = keys[order[m]]
            keep_pn[m] = pn[order[m]]
            keep_pt[m] = pt[order[m]]
        n_keep[0] = k
        sz = 0.0
        sv2 = 0.0
        svx = 0.0
        svz = 0.0
        for i in range(n):
            x[i, 0] = xm[i, 0] + 0.5 * h * v[i, 0]
            x[i, 1] = xm[i, 1] + 0.5 * h * v[i, 1]
            sz += x[i, 1]
            sv2 += v[i, 0] * v[i, 0] + v[i, 1] * v[i, 1]
            svx += v[i, 0]
            svz += v[i, 1]
        if not (math.isfinite(sz) and math.isfinite(sv2)):
            report[R_STATUS] = NOT_FINITE
            return
        obs[0] += 1.0
        obs[1] += sz / n
        obs[2] += sv2 / n
        obs[3] += (svx / n) ** 2 + (svz / n) ** 2
        report[R_STEPS] += 1
    walls = 0  # the contacts of the last step
    for c in range(n_keep[0]):
        if cj[c] < 0:
            walls += 1
    report[R_CONTACTS] = n_keep[0] - walls
    report[R_WALLS] = walls
