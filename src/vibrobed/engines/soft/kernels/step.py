"""The force part of one soft step, shared by the integrators of :mod:`.integrators`.

:func:`step_forces` classifies an escaped or NaN grain on an alarm, else rebuilds the pair list when needed,
then runs the wall and pair passes of the model (:mod:`.forces` for the paper's model, :mod:`.generic` for
every other). It is inlined into each integrator's kernel, whose compile-time switches (:func:`switches`)
reach it as constants of their own, so numba prunes the passes a model does not use before typing them.
:func:`start_forces` prepares the one force evaluation that starts an integrator.
"""

from __future__ import annotations

from vibrobed._jit import njit
from vibrobed.engines.soft.kernels.drive import g_eff
from vibrobed.engines.soft.kernels.forces import classify_escape, pair_forces, wall_candidates, wall_forces
from vibrobed.engines.soft.kernels.generic import carry_history, generic_pair_forces, generic_wall_forces, save_history
from vibrobed.engines.soft.kernels.layout import ERR_CAPACITY
from vibrobed.engines.soft.kernels.neighbours import build_pairs


def switches(paper: bool, friction: bool, rotation: bool, poly: bool, history: bool, walls: int) -> tuple[bool, bool, bool]:
    """(fast, fast_walls, wall_hist) of :func:`step_forces`, decided here in Python, so that each reaches the
    kernel as a constant of its own."""
    fast = paper and not friction and not rotation and not poly
    return fast, fast and walls == 0, history or walls != 0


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
def step_forces(law, fast, fast_walls, friction, rotation, poly, hist_on, walls, wall_hist, x, z, vx, vz, om, vscale,
                alarm, first, p, lists, grains, acc, report, npc, nw):
    """The force part of one step, after the sweep has set ``acc`` to the field: on an
    alarm classify an escaped or NaN grain (recorded in ``report``), else rebuild the list
    if needed; then wall forces on the candidates and pair forces. Returns (pair
    contacts, wall contacts); on an error the previous counts. ``law``: the law's module;
    ``fast``: the paper's (linear) law without friction, rotation and polydispersity, which runs the pair pass
    of :mod:`.forces`, and ``fast_walls`` its wall pass too (the walls as the pairs); ``hist_on``: the model keeps
    per-pair history (Coulomb friction, or a law that declares a ``HISTORY`` slot); ``walls``: bit 0 the side
    walls, bit 1 the bottom are Coulomb; ``wall_hist``: their history per grain and wall is kept (either is, or
    ``hist_on``). Coulomb walls on the paper's pairs take the generic wall pass beside the fast pair pass.
    The switches are the kernel's compile-time constants (:func:`switches`): each is a branch condition of its
    own, so that numba prunes the passes a model does not use before it types them."""
    if alarm:
        classify_escape(x, z, p.width, report)
    if report[0].status != 0:
        return npc, nw
    if alarm or (first and lists.stale[0] != 0):
        _rebuild(hist_on, x, z, p, lists, grains, report)
    aw = acc[acc.shape[0] - 1]  # the angular row with rotation (unused without)
    if fast_walls:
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


@njit(cache=True, error_model="numpy", inline="always")
def start_forces(acc, p, t):
    """The start of an integrator (a kernel called with 0 steps): ``acc`` set to the field at time ``t``, and
    an alarm, so that the one force evaluation that follows classifies an escaped or NaN grain, else builds
    the list, at the positions ``g[0]`` and the unscaled velocities ``g[1]`` (mm/cs; the angular one last with
    rotation). The force call is the steps' own, so each model compiles its force passes once."""
    acc[:, :] = 0.0
    acc[1, :] = g_eff(p, t)
    return True
