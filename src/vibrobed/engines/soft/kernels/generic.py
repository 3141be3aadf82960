"""Contacts of any law, with Coulomb friction, rotation and polydispersity.

One pass over the listed pairs and one over the wall candidates apply a contact law:
``law`` is the law's module (:mod:`vibrobed.contact.laws`), and the passes call its
compiled ``pair_coefficients``, ``wall_coefficients`` and ``normal`` (what they compute:
:mod:`vibrobed.contact.law`). ``law`` and the switches ``friction``, ``rotation`` and
``poly`` are compile-time constants of each kernel (its closure); these functions and the
law's are inlined into it, so the compiler folds every branch on them away and no test on
the law sits in the loop.

Geometry (2D, x right, z up, angles counter-clockwise): for a pair (i, j) the unit
normal n points from i to j and the tangent is t = (−n_z, n_x). The surfaces' relative
velocity at the contact is w + (ω_i R_i + ω_j R_j) t with w = v_i − v_j; its normal
part v_n = w·n (> 0 approaching) and tangential part v_t. The force on i is
F = −F_n n + F_t t (on j, −F); its torque spins both grains the same way,
τ_i = R_i F_t, τ_j = R_j F_t. For a wall, n points from the grain to the wall.

Tangential laws: viscous F_t = −γ_t v_t (the paper), or Coulomb with a tangential
spring (Cundall–Strack): ξ ← ξ + v_t dt, F_t = −K_t ξ − γ_t v_t capped at μ |F_n|; when
the cap binds, F_t = ±μ|F_n| and ξ is set back to match it, K_t ξ = −(F_t + γ_t v_t).
ξ (and a law's largest overlap) belongs to the contact: pairs store it per list entry
and carry it over list rebuilds by grain pair (:func:`carry_history`); walls per grain.
Both are symmetric in the pair (v_t and F_t t do not change when i and j swap), so the
physics does not depend on the list's order, nor on when the list is rebuilt.
"""

from __future__ import annotations

import math

import numpy as np

from vibrobed._jit import njit
from vibrobed.engines.soft.kernels.layout import ERR_OVERLAP


@njit(cache=True, error_model="numpy", inline="always")
def tangential(friction, p, vt, fn, gt, ks, xi, mu):
    """(F_t, new ξ): viscous, or Coulomb (coefficient ``mu``) with a spring K_t = kt_ratio · ks."""
    if not friction:
        return -gt * vt, xi
    xi = xi + vt * p.dt
    kt = p.kt_ratio * ks
    ft = -kt * xi - gt * vt
    cap = mu * abs(fn)
    if abs(ft) > cap:
        ft = math.copysign(cap, ft)
        xi = -(ft + gt * vt) / kt
    return ft, xi


@njit(cache=True, error_model="numpy", inline="always")
def generic_pair_forces(law, friction, rotation, poly, hist_on, x, z, vx, vz, om, vscale, ax, az, aw, lists, grains, p,
                        report):
    """Add the pair forces (and torques into ``aw``) over the list; return the contact count.
    ``law`` is the law's module. Listed pairs not in contact have their history reset (the contact ended)."""
    d0 = p.diam
    rad = grains.rad
    inv_m = grains.inv_mass
    inv_i = grains.inv_inertia
    hist = lists.hist
    k0, c0, ct0 = law.pair_coefficients(p, 0.5, 1.0)
    count = 0
    for q in range(lists.n_pairs[0]):
        i = np.uint64(lists.pi[q])
        j = np.uint64(lists.pj[q])
        dx = x[j] - x[i]
        dz = z[j] - z[i]
        r2 = dx * dx + dz * dz
        ri = rad[i] if poly else 0.5 * d0
        rj = rad[j] if poly else 0.5 * d0
        s = ri + rj
        if r2 >= s * s:
            if hist_on:
                hist[0, q] = 0.0
                hist[1, q] = 0.0
            continue
        count += 1
        if r2 < 0.25 * s * s:
            rep = report[0]
            rep.status = ERR_OVERLAP
            rep.grain = i
            rep.other = j
        r = math.sqrt(r2)
        inv_r = 1.0 / r
        nx = dx * inv_r
        nz = dz * inv_r
        wx = (vx[i] - vx[j]) * vscale
        wz = (vz[i] - vz[j]) * vscale
        vn = wx * nx + wz * nz
        vt = -wx * nz + wz * nx
        if rotation:
            vt += (om[i] * ri + om[j] * rj) * vscale
        if poly:
            mi = 1.0 / inv_m[i]
            mj = 1.0 / inv_m[j]
            k, c, ct = law.pair_coefficients(p, mi * mj / (mi + mj), (ri * rj / s) / (0.25 * d0))
        else:
            k, c, ct = k0, c0, ct0
        fn, gt, ks, h1 = law.normal(p, s - r, vn, k, c, ct, hist[1, q] if hist_on else 0.0)
        ft, xi = tangential(friction, p, vt, fn, gt, ks, hist[0, q] if hist_on else 0.0, p.friction)
        if hist_on:
            hist[0, q] = xi
            hist[1, q] = h1
        fx = -fn * nx - ft * nz
        fz = -fn * nz + ft * nx
        if poly:
            ax[i] += fx * inv_m[i]
            az[i] += fz * inv_m[i]
            ax[j] -= fx * inv_m[j]
            az[j] -= fz * inv_m[j]
        else:
            ax[i] += fx
            az[i] += fz
            ax[j] -= fx
            az[j] -= fz
        if rotation:
            aw[i] += ri * ft * (inv_i[i] if poly else inv_i[0])
            aw[j] += rj * ft * (inv_i[j] if poly else inv_i[0])
    return count


@njit(cache=True, error_model="numpy", inline="always")
def generic_wall_forces(law, walls, rotation, poly, hist_on, x, z, vx, vz, om, vscale, ax, az, aw, lists, grains, p):
    """Add the wall forces of law module ``law`` on the candidates (left, right, bottom); return the contact count.

    Left wall: n = (−1, 0), t = (0, −1); right: n = (1, 0), t = (0, 1); bottom:
    n = (0, −1), t = (1, 0). The lateral walls multiply the normal dashpot by ``side_factor``, the
    tangential one by ``side_factor_t``. ``walls`` (compile-time): bit 0 the side walls' tangential law is
    Coulomb with ``p.side_friction``, bit 1 the bottom's with ``p.bottom_friction``; else the viscous dashpot."""
    side_c = (walls & 1) != 0
    bottom_c = (walls & 2) != 0
    d0 = p.diam
    rad = grains.rad
    inv_m = grains.inv_mass
    inv_i = grains.inv_inertia
    whist = lists.whist
    cand = lists.cand
    counts = lists.wall_counts
    k0, c0, ct0 = law.wall_coefficients(p, 1.0, 1.0)
    n_left = counts[0]
    n_side = n_left + counts[1]
    n_all = n_side + counts[2]
    nw = 0
    for q in range(n_all):
        i = np.uint64(cand[q])
        w = 0 if q < n_left else (1 if q < n_side else 2)
        ri = rad[i] if poly else 0.5 * d0
        ux = vx[i] * vscale
        uz = vz[i] * vscale
        if w == 0:
            d = ri - x[i]
            vn = -ux
            vt = -uz
        elif w == 1:
            d = x[i] - (p.width - ri)
            vn = ux
            vt = uz
        else:
            d = ri - z[i]
            vn = -uz
            vt = ux
        if d <= 0.0:
            if hist_on:
                whist[0, w, i] = 0.0
                whist[1, w, i] = 0.0
            continue
        nw += 1
        if rotation:
            vt += om[i] * ri * vscale
        if poly:
            k, c, ct = law.wall_coefficients(p, 1.0 / inv_m[i], ri / (0.5 * d0))
        else:
            k, c, ct = k0, c0, ct0
        if w < 2:
            c *= p.side_factor
            ct *= p.side_factor_t
        fn, gt, ks, h1 = law.normal(p, d, vn, k, c, ct, whist[1, w, i] if hist_on else 0.0)
        xi0 = whist[0, w, i] if hist_on else 0.0
        if w < 2:
            ft, xi = tangential(side_c, p, vt, fn, gt, ks, xi0, p.side_friction)
        else:
            ft, xi = tangential(bottom_c, p, vt, fn, gt, ks, xi0, p.bottom_friction)
        if hist_on:
            whist[0, w, i] = xi
            whist[1, w, i] = h1
        if w == 0:
            fx = fn
            fz = -ft
        elif w == 1:
            fx = -fn
            fz = ft
        else:
            fx = ft
            fz = fn
        im = inv_m[i] if poly else 1.0
        ax[i] += fx * im
        az[i] += fz * im
        if rotation:
            aw[i] += ri * ft * (inv_i[i] if poly else inv_i[0])
    return nw


@njit(cache=True, error_model="numpy")
def save_history(lists, n):
    """Before a rebuild: keep the history of the old list's contacts, keyed by grain pair
    (key min·N + max). Returns how many.

    Neither slot depends on the order in which the list stores a pair: swapping i and j
    flips both w = v_i − v_j and n, so v_t = −w_x n_z + w_z n_x, and with it ξ, is unchanged."""
    m = 0
    for q in range(lists.n_pairs[0]):
        h0 = lists.hist[0, q]
        h1 = lists.hist[1, q]
        if h0 != 0.0 or h1 != 0.0:
            i = np.int64(lists.pi[q])
            j = np.int64(lists.pj[q])
            lists.okey[m] = i * n + j if i < j else j * n + i
            lists.ohist[0, m] = h0
            lists.ohist[1, m] = h1
            m += 1
    return m


@njit(cache=True, error_model="numpy")
def carry_history(lists, n, m):
    """After a rebuild: give each new list entry the history its grain pair had, zero for new
    pairs. A contact thus keeps its history whatever order the rebuilt list puts it in."""
    order = np.argsort(lists.okey[:m])
    keys = lists.okey[:m][order]
    for q in range(lists.n_pairs[0]):
        lists.hist[0, q] = 0.0
        lists.hist[1, q] = 0.0
        if m == 0:
            continue
        i = np.int64(lists.pi[q])
        j = np.int64(lists.pj[q])
        key = i * n + j if i < j else j * n + i
        a = np.searchsorted(keys, key)
        if a < m and keys[a] == key:
            src = order[a]
            lists.hist[0, q] = lists.ohist[0, src]
            lists.hist[1, q] = lists.ohist[1, src]
