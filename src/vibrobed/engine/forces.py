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

import numpy as np
from numba import njit

# indices into the packed parameter array ``prm``
P_K, P_DN, P_DT, P_WALL, P_DIAM, P_WIDTH, P_G, P_ACC_AMP, P_OMEGA, P_CLIP, P_SKIN = range(11)
N_PRM = 11

ERR_NONE, ERR_NAN, ERR_SIDE_WALL, ERR_BOTTOM, ERR_OVERLAP, ERR_CAPACITY = range(6)
_BIG = 1.0e12  # |coordinate| beyond which a grain counts as escaped [mm]


@njit(cache=True, error_model="numpy", inline="always")
def normal_force(k, dn, delta, vn, floor):
    """Normal force magnitude per unit mass, K δ + D_n v_n (Eqs. 1–2), raised to at
    least ``floor``: 0 clips the attraction at the end of a contact, −inf leaves it.
    A select, not a branch (NaN passes through), so loops calling it vectorise."""
    f = k * delta + dn * vn
    return floor if floor > f else f


@njit(cache=True, error_model="numpy", inline="always")
def force_floor(prm):
    """The ``floor`` of :func:`normal_force` for this parameter set."""
    return 0.0 if prm[P_CLIP] != 0.0 else -math.inf


@njit(cache=True, error_model="numpy")
def wall_candidates(x, z, prm, cand, counts):
    """List the grains that can touch a wall before the next pair-list rebuild.

    Called at every rebuild with the reference positions. Until the next rebuild every
    grain stays within skin/2 of its reference position (the integrator's alarm
    enforces it), so a grain whose centre is at least rad + skin/2 from a wall cannot
    reach it. ``cand`` gets the left-wall, right-wall and bottom candidates in that
    order, ``counts`` their numbers.
    """
    rad = 0.5 * prm[P_DIAM]
    reach = rad + 0.5 * prm[P_SKIN]
    right = prm[P_WIDTH] - reach
    n = 0
    for i in range(x.size):
        cand[n] = i
        n += x[i] < reach
    counts[0] = n
    for i in range(x.size):
        cand[n] = i
        n += x[i] > right
    counts[1] = n - counts[0]
    for i in range(x.size):
        cand[n] = i
        n += z[i] < reach
    counts[2] = n - counts[0] - counts[1]


@njit(cache=True, error_model="numpy", fastmath={"reassoc", "contract", "nsz", "arcp"})
def wall_forces(x, z, vx, vz, vscale, ax, az, cand, counts, prm):
    """Add the wall forces on the candidate grains (:func:`wall_candidates`) to ax, az;
    return the number of wall contacts."""
    k = prm[P_K]
    dn = prm[P_DN]
    dt_ = prm[P_DT]
    dn_w = prm[P_WALL] * dn
    dt_w = prm[P_WALL] * dt_
    rad = 0.5 * prm[P_DIAM]
    right = prm[P_WIDTH] - rad
    floor = force_floor(prm)
    n_left = counts[0]
    n_side = n_left + counts[1]
    n_all = n_side + counts[2]
    nw = 0
    for q in range(n_side):
        i = np.uint64(cand[q])
        left = q < n_left
        d = rad - x[i] if left else x[i] - right  # overlap with the side wall
        ux = vx[i] * vscale
        f = normal_force(k, dn_w, d, -ux if left else ux, floor)
        touch = d > 0.0
        ax[i] += (f if left else -f) if touch else 0.0
        az[i] -= dt_w * vz[i] * vscale if touch else 0.0
        nw += touch
    for q in range(n_side, n_all):
        i = np.uint64(cand[q])
        d = rad - z[i]
        f = normal_force(k, dn, d, -vz[i] * vscale, floor)
        touch = d > 0.0
        az[i] += f if touch else 0.0
        ax[i] -= dt_ * vx[i] * vscale if touch else 0.0
        nw += touch
    return nw


@njit(cache=True, error_model="numpy", inline="always")
def inside_box(x, z, width):
    """True if a centre is inside the box; False if outside or NaN (the caller then
    classifies it with :func:`classify_escape`)."""
    return (x >= 0.0) & (x <= width) & (z >= 0.0) & (z < _BIG)


@njit(cache=True, error_model="numpy")
def classify_escape(x, z, width, err):
    """Find the first grain outside the box and record why in ``err``."""
    for i in range(x.size):
        xi = x[i]
        zi = z[i]
        if not (xi == xi and zi == zi and abs(zi) < _BIG):
            err[0] = ERR_NAN
            err[1] = i
            return
        if not (0.0 <= xi <= width):
            err[0] = ERR_SIDE_WALL
            err[1] = i
            return
        if zi < 0.0:
            err[0] = ERR_BOTTOM
            err[1] = i
            return


@njit(cache=True, error_model="numpy", fastmath={"reassoc", "contract", "nsz", "arcp"})
def _pair_contact_forces(buf, m, k, dn, dt_, d0, floor):
    """Vectorised force law over the m gathered contacts: buf rows (dx, dz, wx, wz) in,
    rows 0, 1 replaced by the acceleration (g_x, g_z) of the first grain of each pair.

    With n t-decomposition w = (w·n) n + (w·t) t, the law a = −f_n n − D_t (w·t) t is
    evaluated as a = −(f_n − D_t v_n) n − D_t w, which needs no tangent."""
    for q in range(m):
        dx = buf[0, q]
        dz = buf[1, q]
        wx = buf[2, q]
        wz = buf[3, q]
        r = math.sqrt(dx * dx + dz * dz)
        inv_r = 1.0 / r
        vn = (wx * dx + wz * dz) * inv_r
        fn = normal_force(k, dn, d0 - r, vn, floor)
        c = (fn - dt_ * vn) * inv_r
        buf[0, q] = -c * dx - dt_ * wx
        buf[1, q] = -c * dz - dt_ * wz


@njit(cache=True, error_model="numpy", inline="always")
def collect_contacts(x, z, pi, pj, npairs, d02, touching, mask):
    """Store in ``touching`` the indices of the listed pairs closer than sqrt(d02); return
    their number.

    Two branch-free passes: flag every listed pair in ``mask`` (a byte each), then
    compact the flags into indices (the index is always written, the count advances on
    contact). Whether a pair touches is unpredictable, so a branch would mispredict;
    split in two, each loop is short and independent across pairs (35 % faster than
    the one-pass compaction).
    """
    for p in range(npairs):
        i = np.uint64(pi[p])
        j = np.uint64(pj[p])
        dx = x[j] - x[i]
        dz = z[j] - z[i]
        mask[p] = dx * dx + dz * dz < d02
    m = 0
    for p in range(npairs):
        touching[m] = p
        m += mask[p]
    return m


@njit(cache=True, error_model="numpy", inline="always")
def gather_contacts(x, z, vx, vz, vscale, pi, pj, touching, m, buf, min2, err):
    """Rows (dx, dz, wx, wz) of ``buf`` for the m collected contacts; flags an overlap
    above d0/2 (squared distance below ``min2``) in ``err``."""
    for q in range(m):
        # indices read from memory are cast to unsigned: numba then skips the
        # negative-index wraparound on every access (halves the cost of this loop)
        p = np.uint64(touching[q])
        i = np.uint64(pi[p])
        j = np.uint64(pj[p])
        dx = x[j] - x[i]
        dz = z[j] - z[i]
        buf[0, q] = dx
        buf[1, q] = dz
        buf[2, q] = (vx[i] - vx[j]) * vscale
        buf[3, q] = (vz[i] - vz[j]) * vscale
        if dx * dx + dz * dz < min2:
            err[0] = ERR_OVERLAP
            err[1] = i
            err[2] = j


@njit(cache=True, error_model="numpy", inline="always")
def scatter_contacts(ax, az, pi, pj, touching, m, buf):
    """Add the accelerations in rows 0, 1 of ``buf`` to the first grain of each
    contact and subtract them from the second."""
    for q in range(m):
        p = np.uint64(touching[q])
        i = np.uint64(pi[p])
        j = np.uint64(pj[p])
        gx = buf[0, q]
        gz = buf[1, q]
        ax[i] += gx
        az[i] += gz
        ax[j] -= gx
        az[j] -= gz


@njit(cache=True, error_model="numpy")
def pair_forces(x, z, vx, vz, vscale, ax, az, pi, pj, npairs, prm, err, buf, cidx):
    """Add the pair forces over the neighbour list; return the pair-contact count.

    Four passes, each short and branch-free where it matters: (1) test every listed
    pair and collect the indices of those in contact (contact or not is unpredictable,
    so no branch); (2) gather separation and relative velocity of the contacts into
    ``buf``; (3) the force law on them, a loop that vectorises; (4) scatter the forces
    onto both grains.
    """
    d0 = prm[P_DIAM]
    d02 = d0 * d0
    touching = cidx[0]
    m = collect_contacts(x, z, pi, pj, npairs, d02, touching, cidx[1].view(np.uint8))
    gather_contacts(x, z, vx, vz, vscale, pi, pj, touching, m, buf, 0.25 * d02, err)
    _pair_contact_forces(buf, m, prm[P_K], prm[P_DN], prm[P_DT], d0, force_floor(prm))
    scatter_contacts(ax, az, pi, pj, touching, m, buf)
    return m
