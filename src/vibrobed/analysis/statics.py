"""Can Coulomb friction hold a bed at rest? The static admissibility of a resting packing of rigid disks.

The event engine's resting rule (docs/event-engine.md, "Resting contacts") fixes a grain on its support while the
bed is pressed onto the bottom. With the paper's viscous tangential dashpot, whose t_c → 0 limit stops any sliding,
that is the limit of the soft bed. With Coulomb friction μ it is the limit only where forces exist that hold every
resting grain: each contact pushes (f_n ≥ 0) and stays inside its friction cone (``|f_t| ≤ μ f_n``), and every grain's
forces (and, where grains rotate, its torques) balance its load. That is the static problem of contact dynamics
(Moreau's method solves its dynamic counterpart); here it is a linear programme.

:func:`unbalanced_loads` finds, per grain, the least extra force that a set of admissible contact forces still
leaves unbalanced: 0 where friction can hold the grain, up to its whole load where it cannot (a disk on the apex of
another, tilted by θ, with μ = 0 needs tan θ of its load). The loads are the grains' weights in the frame of the
container, all along −z (in the shaken box ``m |a(t)|`` with a(t) = −g + A0ω² sin ωt < 0 while the bed is pressed; the
answer does not depend on ``|a|``). Equal masses: a load of 1 per grain.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np


class Statics(NamedTuple):
    """The answer of :func:`unbalanced_loads` for the grains asked about."""

    unbalanced: np.ndarray  # (n,) the least unbalanced force per grain, in units of its load (L1 norm of x, z[, torque/R])
    contacts: np.ndarray  # (n,) contacts per grain (other grains of the set, the bottom, the side walls)
    status: str  # the solver's message


def contact_list(positions, radius: float, width: float, tol: float):
    """The contacts of a packing of equal disks (container frame: bottom at z = 0, side walls at x = 0 and
    ``width``): pairs closer than 2 radius + tol, and grains within tol of the bottom or a side wall.

    Returns (pairs (m, 2), their unit normals from the first grain to the second (m, 2), bottom grains, left
    wall grains, right wall grains)."""
    from scipy.spatial import cKDTree

    pos = np.asarray(positions, dtype=float)
    pairs = np.array(sorted(cKDTree(pos).query_pairs(2.0 * radius + tol)), dtype=np.int64).reshape(-1, 2)
    d = pos[pairs[:, 1]] - pos[pairs[:, 0]]
    normals = d / np.linalg.norm(d, axis=1, keepdims=True) if len(pairs) else d
    bottom = np.flatnonzero(pos[:, 1] - radius < tol)
    left = np.flatnonzero(pos[:, 0] - radius < tol)
    right = np.flatnonzero(width - pos[:, 0] - radius < tol)
    return pairs, normals, bottom, left, right


def unbalanced_loads(positions, radius: float, width: float, *, mu_pair: float, mu_bottom: float, mu_side: float,
                     rotation: bool, tol: float) -> Statics:
    """Per grain of ``positions`` (all of them held at rest, the container frame), the least force that no
    admissible set of contact forces balances, in units of the grain's load.

    Contact forces: a normal push f_n ≥ 0 and a tangential force ``|f_t| ≤ μ f_n`` (μ = inf: unbounded, the limit of
    a viscous dashpot; 0: frictionless), μ by partner (``mu_pair``, ``mu_bottom``, ``mu_side``). Every grain's
    forces balance its load (0, −1) plus a slack s; with ``rotation`` its torques balance too (Σ f_t = 0 over
    its contacts, torque over radius). The programme minimises the sum of the slacks' magnitudes (scipy's
    HiGHS) and returns it per grain: 0 (to the solver's tolerance, 1e-9) where friction can hold it. Where a
    load cannot be balanced, how it is split among grains is one of the minimisers; the total is defined.
    """
    from scipy.optimize import linprog
    from scipy.sparse import coo_matrix

    pos = np.asarray(positions, dtype=float)
    n = pos.shape[0]
    pairs, normals, bottom, left, right = contact_list(pos, radius, width, tol)
    # every contact: the grains it acts on, the direction of its push on each, and its tangent (f_t's direction)
    ci, cj, nx, nz, mu = [], [], [], [], []
    for (i, j), (ux, uz) in zip(pairs, normals):  # push on i along -u, on j along +u
        ci.append(i), cj.append(j), nx.append(ux), nz.append(uz), mu.append(mu_pair)
    for grains, ux, uz, m in ((bottom, 0.0, -1.0, mu_bottom), (left, -1.0, 0.0, mu_side), (right, 1.0, 0.0, mu_side)):
        for i in grains:  # the wall pushes the grain along -u (u: from the grain to the wall)
            ci.append(i), cj.append(-1), nx.append(ux), nz.append(uz), mu.append(m)
    nc = len(ci)
    ci, cj = np.array(ci, dtype=np.int64), np.array(cj, dtype=np.int64)
    nx, nz, mu = np.array(nx), np.array(nz), np.array(mu, dtype=float)
    tx, tz = -nz, nx  # the tangent: u turned by +90°
    eq = 3 if rotation else 2
    rows, cols, vals = [], [], []

    def put(r, c, v):
        rows.append(r), cols.append(c), vals.append(v)

    # variables: f_n (nc), f_t (nc), then per grain and equation s+ and s-
    for c in range(nc):
        for g, sign in ((ci[c], -1.0), (cj[c], 1.0)):
            if g < 0:
                continue
            put(eq * g, c, sign * nx[c]), put(eq * g + 1, c, sign * nz[c])  # the push
            put(eq * g, nc + c, sign * tx[c]), put(eq * g + 1, nc + c, sign * tz[c])  # the tangential force
            if rotation:  # torque / R of the tangential force at the contact point, u_g × (sign t): -f_t on every
                put(eq * g + 2, nc + c, -1.0)  # grain (u_g: from the grain to the contact, u for i and walls, -u for j)
    ns = eq * n
    for r in range(ns):
        put(r, 2 * nc + r, 1.0), put(r, 2 * nc + ns + r, -1.0)
    a_eq = coo_matrix((vals, (rows, cols)), shape=(ns, 2 * nc + 2 * ns)).tocsr()
    b_eq = np.zeros(ns)
    b_eq[1::eq] = 1.0  # the forces on a grain balance its load (0, -1): Σ f = (0, +1)
    # the friction cones: f_t - μ f_n <= 0 and -f_t - μ f_n <= 0, where μ is finite
    finite = np.flatnonzero(np.isfinite(mu))
    k = np.arange(finite.size)
    a_ub = coo_matrix((np.concatenate([-mu[finite], np.ones(finite.size), -mu[finite], -np.ones(finite.size)]),
                       (np.concatenate([k, k, finite.size + k, finite.size + k]),
                        np.concatenate([finite, nc + finite, finite, nc + finite]))),
                      shape=(2 * finite.size, 2 * nc + 2 * ns)).tocsr()
    bounds = [(0.0, None)] * nc + [(None, None)] * nc + [(0.0, None)] * (2 * ns)
    cost = np.concatenate([np.zeros(2 * nc), np.ones(2 * ns)])
    res = linprog(cost, A_ub=a_ub if finite.size else None, b_ub=np.zeros(2 * finite.size) if finite.size else None,
                  A_eq=a_eq, b_eq=b_eq, bounds=bounds, method="highs")
    if res.x is None:
        raise RuntimeError(f"unbalanced_loads: the linear programme failed: {res.message}")
    s = res.x[2 * nc:2 * nc + ns] + res.x[2 * nc + ns:]
    unbalanced = s.reshape(n, eq).sum(axis=1)
    counts = np.bincount(ci, minlength=n) + np.bincount(cj[cj >= 0], minlength=n)
    return Statics(np.where(unbalanced < 1e-9, 0.0, unbalanced), counts, str(res.message))


def tilt_needing(mu: float) -> float:
    """The largest tilt θ [rad] at which one frictional contact holds a disk that does not rotate (tan θ = μ)."""
    return math.atan(mu) if math.isfinite(mu) else 0.5 * math.pi
