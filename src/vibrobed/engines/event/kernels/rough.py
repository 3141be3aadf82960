"""The collision rule of rough hard disks: normal restitution ε, Coulomb μ, and the tangential
restitution β0 of a sticking impact (Walton's three-parameter rule), with rotation.

A collision is one impulse P = J_n n + J_t t at the contact point, n the unit normal from grain i to
its partner, t = (−n_z, n_x). With the slip g_t of the partner's contact point against the grain's
(g_t = (v_j − v_i)·t − (ω_i R_i + ω_j R_j); for a wall, the wall's point is at rest) and the
approach speed v_n = (v_j − v_i)·n < 0:

* J_n = −(1 + ε) v_n / (1/m_n), with 1/m_n = 1/m_i + 1/m_j (a wall: 1/m_j = 0);
* sticking: J_t = −(1 + β0) g_t / (1/m_t), with 1/m_t = 1/m_n + R_i²/I_i + R_j²/I_j, so that
  g_t after = −β0 g_t;
* sliding, where the sticking impulse would exceed the cone, |J_t| ≤ μ J_n: J_t = −μ J_n sign(g_t),
  so that the tangential velocity changes by μ (1 + ε) |v_n| (relative, for a pair).

The grain takes −P, the partner +P; the spins change by Δω_i = −R_i J_t / I_i and Δω_j = −R_j J_t / I_j.
Linear momentum and the angular momentum about the contact point are conserved; the kinetic
energy (translation and rotation) is conserved where ε = 1 and either μ = 0 or β0 = 1 with sticking.

These kernels are the rule alone, for grains of mass ``m`` and moment of inertia ``inertia``; β0 comes from
the soft model's tangential spring (:func:`vibrobed.engines.event.simulation.sticking_restitutions`).
:func:`~vibrobed.engines.event.kernels.loop.run_events` calls them at every partner that has a Coulomb μ
(docs/event-engine.md, "Rough disks"); resting contacts that hold with friction are not yet built.
"""

from vibrobed._jit import njit


@njit(cache=True)
def rough_impulse(vn, gt, inv_mn, inv_mt, eps, mu, beta0):
    """(J_n, J_t) of one collision: approach speed ``vn`` (< 0), slip ``gt``, inverse reduced masses."""
    jn = -(1.0 + eps) * vn / inv_mn
    jt = -(1.0 + beta0) * gt / inv_mt
    cap = mu * jn
    if abs(jt) > cap:  # outside the friction cone: the contact slides throughout
        jt = -cap if gt > 0.0 else cap
    return jn, jt


@njit(cache=True)
def rough_pair(vxi, vzi, wi, vxj, vzj, wj, nx, nz, radius, m, inertia, eps, mu, beta0):
    """Velocities and spins of two equal disks after a rough collision (``nx, nz``: unit normal from i to j).

    Returns ``(vxi, vzi, wi, vxj, vzj, wj)``; a pair that does not approach is returned unchanged."""
    vn = (vxj - vxi) * nx + (vzj - vzi) * nz
    if vn >= 0.0:
        return vxi, vzi, wi, vxj, vzj, wj
    tx, tz = -nz, nx
    gt = (vxj - vxi) * tx + (vzj - vzi) * tz - radius * (wi + wj)
    inv_mn = 2.0 / m
    inv_mt = inv_mn + 2.0 * radius * radius / inertia
    jn, jt = rough_impulse(vn, gt, inv_mn, inv_mt, eps, mu, beta0)
    px, pz = jn * nx + jt * tx, jn * nz + jt * tz
    dw = -radius * jt / inertia
    return vxi - px / m, vzi - pz / m, wi + dw, vxj + px / m, vzj + pz / m, wj + dw


@njit(cache=True)
def rough_wall(vx, vz, w, nx, nz, radius, m, inertia, eps, mu, beta0):
    """Velocity and spin of a disk after a rough collision with a wall at rest (``nx, nz``: unit normal from
    the grain to the wall). Returns ``(vx, vz, w)``; a grain that does not approach is returned unchanged."""
    vn = -(vx * nx + vz * nz)
    if vn >= 0.0:
        return vx, vz, w
    tx, tz = -nz, nx
    gt = -(vx * tx + vz * tz) - radius * w
    inv_mn = 1.0 / m
    inv_mt = inv_mn + radius * radius / inertia
    jn, jt = rough_impulse(vn, gt, inv_mn, inv_mt, eps, mu, beta0)
    px, pz = jn * nx + jt * tx, jn * nz + jt * tz
    return vx - px / m, vz - pz / m, w - radius * jt / inertia
