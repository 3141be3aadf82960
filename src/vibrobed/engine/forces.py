"""Contact forces of the linear spring–dashpot model with viscous tangential friction.

Paper Eqs. 1–3, per unit grain mass (so ``K`` means K/m0 [cs⁻²] and the dashpots
D_n, D_t [cs⁻¹] act on velocities directly). For a pair (i, j) with overlap
``δ = d0 − r_ij > 0``, unit normal ``n`` from i to j, tangent ``t = (−n_z, n_x)``,
and relative velocity ``w = v_i − v_j`` (no rotation, so it is the relative
velocity of the surfaces), the acceleration of i is

    a_i = −(K δ + D_n w·n) n − D_t (w·t) t,        a_j = −a_i.

The normal force is not clipped at zero unless ``clip`` is set (SPEC §3).

Walls are the lateral planes x = 0 and x = L and the bottom z = 0, all at rest in
the container frame in which the engine integrates; the lateral walls dissipate with
D̃ = wall_factor × D, the bottom with D. The time-dependent gravity of that frame,
``g_eff(t) = −g + A0 ω² sin(ω t)``, enters as a uniform acceleration.

Error codes written to ``err[0]`` (with the grain(s) in ``err[1:3]``):
1 NaN/inf, 2 grain through a lateral wall, 3 grain through the bottom,
4 pair overlap above d0/2, 5 neighbour-list capacity exceeded.
"""

from __future__ import annotations

import math

from numba import njit

# indices into the packed parameter array ``prm``
P_K, P_DN, P_DT, P_WALL, P_DIAM, P_WIDTH, P_G, P_ACC_AMP, P_OMEGA, P_CLIP, P_SKIN = range(11)
N_PRM = 11

ERR_NONE, ERR_NAN, ERR_SIDE_WALL, ERR_BOTTOM, ERR_OVERLAP, ERR_CAPACITY = range(6)
_BIG = 1.0e12  # |coordinate| beyond which a grain counts as escaped [mm]


@njit(cache=True, inline="always")
def normal_force(k, dn, delta, vn, clip):
    """Normal force magnitude per unit mass, K δ + D_n v_n (Eqs. 1–2)."""
    f = k * delta + dn * vn
    if clip and f < 0.0:
        f = 0.0
    return f


@njit(cache=True)
def wall_and_field(x, z, vx, vz, vscale, ax, az, geff, prm, err):
    """Set ax, az to gravity plus the three wall forces; return the wall-contact count.

    ``vx*vscale`` and ``vz*vscale`` are the velocities [mm/cs] (the Gear integrator
    stores dt·v, hence the scale).
    """
    n = x.size
    k = prm[P_K]
    dn = prm[P_DN]
    dt_ = prm[P_DT]
    fw = prm[P_WALL]
    rad = 0.5 * prm[P_DIAM]
    width = prm[P_WIDTH]
    clip = prm[P_CLIP] != 0.0
    dn_w = fw * dn
    dt_w = fw * dt_
    right = width - rad
    bad = False
    ncontact = 0
    for i in range(n):
        xi = x[i]
        zi = z[i]
        ux = vx[i] * vscale
        uz = vz[i] * vscale
        fx = 0.0
        fz = geff
        bad |= not (0.0 <= xi <= width)
        bad |= not (0.0 <= zi < _BIG)
        d = rad - xi  # left wall overlap
        if d > 0.0:
            fx += normal_force(k, dn_w, d, -ux, clip)
            fz -= dt_w * uz
            ncontact += 1
        d = xi - right  # right wall overlap
        if d > 0.0:
            fx -= normal_force(k, dn_w, d, ux, clip)
            fz -= dt_w * uz
            ncontact += 1
        d = rad - zi  # bottom overlap
        if d > 0.0:
            fz += normal_force(k, dn, d, -uz, clip)
            fx -= dt_ * ux
            ncontact += 1
        ax[i] = fx
        az[i] = fz
    if bad:
        for i in range(n):
            xi = x[i]
            zi = z[i]
            if not (xi == xi and zi == zi and abs(zi) < _BIG):
                err[0] = ERR_NAN
                err[1] = i
                return ncontact
            if not (0.0 <= xi <= width):
                err[0] = ERR_SIDE_WALL
                err[1] = i
                return ncontact
            if zi < 0.0:
                err[0] = ERR_BOTTOM
                err[1] = i
                return ncontact
    return ncontact


@njit(cache=True)
def pair_forces(x, z, vx, vz, vscale, ax, az, pi, pj, npairs, prm, err):
    """Add the pair forces over the neighbour list; return the pair-contact count."""
    k = prm[P_K]
    dn = prm[P_DN]
    dt_ = prm[P_DT]
    d0 = prm[P_DIAM]
    clip = prm[P_CLIP] != 0.0
    d02 = d0 * d0
    min2 = 0.25 * d02
    ncontact = 0
    for p in range(npairs):
        i = pi[p]
        j = pj[p]
        dx = x[j] - x[i]
        dz = z[j] - z[i]
        r2 = dx * dx + dz * dz
        if r2 < d02:
            if r2 < min2:
                err[0] = ERR_OVERLAP
                err[1] = i
                err[2] = j
            r = math.sqrt(r2)
            nx = dx / r
            nz = dz / r
            wx = (vx[i] - vx[j]) * vscale
            wz = (vz[i] - vz[j]) * vscale
            vn = wx * nx + wz * nz
            vt = wz * nx - wx * nz
            fn = normal_force(k, dn, d0 - r, vn, clip)
            ft = dt_ * vt
            gx = -fn * nx + ft * nz
            gz = -fn * nz - ft * nx
            ax[i] += gx
            az[i] += gz
            ax[j] -= gx
            az[j] -= gz
            ncontact += 1
    return ncontact
