"""The paper's contact law on equal disks, in its fast form; escapes; wall candidates.

Paper Eqs. 1–3, per unit grain mass (so ``K`` means K/m0 [cs⁻²] and the dashpots
D_n, D_t [cs⁻¹] act on velocities directly). For a pair (i, j) with overlap
``δ = d0 − r_ij > 0``, unit normal ``n`` from i to j, tangent ``t = (−n_z, n_x)``,
and relative velocity ``w = v_i − v_j`` (no rotation, so it is the relative
velocity of the surfaces), the acceleration of i is

    a_i = −(K δ + D_n w·n) n − D_t (w·t) t,        a_j = −a_i.

The normal force is :func:`vibrobed.contact.laws.linear.normal` (not clipped unless
``floor`` = 0; docs/model.md, "The contact law (Eqs. 1–3)"). These are the passes the kernels use for the paper's model
(linear law, viscous tangential dashpot, equal disks, no rotation); every other
combination goes through :mod:`.generic`.

Walls are the lateral planes x = 0 and x = L and the bottom z = 0, all at rest in
the container frame in which the engine integrates; the lateral walls dissipate with
D̃_n = side_factor × D_n, D̃_t = side_factor_t × D_t, the bottom with D. Errors are the named codes of :mod:`.layout`.
"""

from __future__ import annotations

import math

import numpy as np

from vibrobed._jit import njit
from vibrobed.contact.laws.linear import normal_force
from vibrobed.engines.soft.kernels.layout import ERR_BOTTOM, ERR_NAN, ERR_OVERLAP, ERR_SIDE_WALL

_BIG = 1.0e12  # |coordinate| beyond which a grain counts as escaped [mm]


@njit(cache=True, error_model="numpy")
def wall_candidates(x, z, rad, skin, width, cand, counts):
    """List the grains that can touch a wall before the next pair-list rebuild.

    Called at every rebuild with the reference positions. Until the next rebuild every
    grain stays within skin/2 of its reference position (the integrator's alarm
    enforces it), so a grain whose centre is at least its radius + skin/2 from a wall
    cannot reach it. ``rad`` is the radius of every grain (an array of size 1: all
    equal). ``cand`` gets the left-wall, right-wall and bottom candidates in that
    order, ``counts`` their numbers.
    """
    one = rad.size == 1
    half = 0.5 * skin
    n = 0
    for i in range(x.size):
        cand[n] = i
        n += x[i] < (rad[0] if one else rad[i]) + half
    counts[0] = n
    for i in range(x.size):
        cand[n] = i
        n += x[i] > width - (rad[0] if one else rad[i]) - half
    counts[1] = n - counts[0]
    for i in range(x.size):
        cand[n] = i
        n += z[i] < (rad[0] if one else rad[i]) + half
    counts[2] = n - counts[0] - counts[1]


@njit(cache=True, error_model="numpy", fastmath={"reassoc", "contract", "nsz", "arcp"})
def wall_forces(x, z, vx, vz, vscale, ax, az, cand, counts, p):
    """Add the wall forces on the candidate grains (:func:`wall_candidates`) to ax, az;
    return the number of wall contacts."""
    k = p.kn_wall
    dn = p.cn_wall
    dt_ = p.ct_wall
    floor = p.floor
    rad = 0.5 * p.diam
    dn_w = p.side_factor * dn
    # D̃_t arrives as one factor: multiplied here, side_factor_t · ct_wall · vscale is a product of three loop
    # constants that the compiler regroups as it likes, and it regroups them differently in the copy of this
    # function it compiles into each kernel that calls it (a kernel runs the one copy in the process that compiled
    # it, the other when loaded from the cache); two factors have one rounding (docs/reliability.md, "Determinism")
    dt_w = p.ct_side
    right = p.width - rad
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
def classify_escape(x, z, width, report):
    """Find the first grain outside the box and record why in ``report``."""
    r = report[0]
    for i in range(x.size):
        xi = x[i]
        zi = z[i]
        if not (xi == xi and zi == zi and abs(zi) < _BIG):
            r.status = ERR_NAN
            r.grain = i
            return
        if not (0.0 <= xi <= width):
            r.status = ERR_SIDE_WALL
            r.grain = i
            return
        if zi < 0.0:
            r.status = ERR_BOTTOM
            r.grain = i
            return


@njit(cache=True, error_model="numpy", fastmath={"reassoc", "contract", "nsz", "arcp"})
def pair_contact_forces(buf, m, k, dn, dt_, d0, floor):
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
def gather_contacts(x, z, vx, vz, vscale, pi, pj, touching, m, buf, min2, report):
    """Rows (dx, dz, wx, wz) of ``buf`` for the m collected contacts; flags an overlap
    above d0/2 (squared distance below ``min2``) in ``report``."""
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
            r = report[0]
            r.status = ERR_OVERLAP
            r.grain = i
            r.other = j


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
def pair_forces(x, z, vx, vz, vscale, ax, az, lists, p, report):
    """Add the pair forces over the neighbour list; return the pair-contact count.

    Four passes, each short and branch-free where it matters: (1) test every listed
    pair and collect the indices of those in contact (contact or not is unpredictable,
    so no branch); (2) gather separation and relative velocity of the contacts into
    ``buf``; (3) the force law on them, a loop that vectorises; (4) scatter the forces
    onto both grains.
    """
    d0 = p.diam
    d02 = d0 * d0
    touching = lists.touching
    m = collect_contacts(x, z, lists.pi, lists.pj, lists.n_pairs[0], d02, touching, lists.mask)
    gather_contacts(x, z, vx, vz, vscale, lists.pi, lists.pj, touching, m, lists.buf, 0.25 * d02, report)
    pair_contact_forces(lists.buf, m, p.kn, p.cn, p.ct, d0, p.floor)
    scatter_contacts(ax, az, lists.pi, lists.pj, touching, m, lists.buf)
    return m
