"""Contact statics of a resting packing (vibrobed.analysis.statics) against the closed forms of small packings.

Each case has an answer by hand: a disk on the apex of another, tilted by θ, is held by one frictional contact
iff tan θ ≤ μ when it cannot rotate, and never (θ > 0) when it can, since a torque-free contact force points
along the normal; a frictionless disk left on a tilted support needs tan θ of its load; a symmetric pocket holds
without friction. The programme's tolerance is HiGHS's (1e-9 on a load of 1), so "held" is 0 to 1e-9 and the
tilts are taken 0.01 rad either side of the boundary.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from vibrobed.analysis.statics import tilt_needing, unbalanced_loads

R = 1.0
WIDTH = 20.0
TOL = 1e-9


def _apex(theta: float) -> np.ndarray:
    """A grain on the bottom and one on it, tilted by theta from the vertical."""
    return np.array([[10.0, R], [10.0 + 2 * R * math.sin(theta), R + 2 * R * math.cos(theta)]])


def _loads(pos, mu_pair, mu_bottom=math.inf, mu_side=math.inf, rotation=False, width=WIDTH):
    return unbalanced_loads(pos, R, width, mu_pair=mu_pair, mu_bottom=mu_bottom, mu_side=mu_side,
                            rotation=rotation, tol=TOL).unbalanced


@pytest.mark.parametrize("mu", [0.1, 0.5, 1.0])
def test_a_tilted_grain_that_cannot_roll_is_held_inside_the_cone_only(mu):
    edge = tilt_needing(mu)
    assert edge == pytest.approx(math.atan(mu))
    inside, outside = _loads(_apex(edge - 0.01), mu), _loads(_apex(edge + 0.01), mu)
    assert inside.max() == 0.0
    assert outside[1] > 1e-4 and outside[0] == 0.0  # the upper grain slides; the lower one is held by its bottom


@pytest.mark.parametrize("theta", [0.05, 0.2, 0.5])
def test_a_frictionless_grain_on_a_tilted_support_needs_tan_theta_of_its_load(theta):
    # the least L1 slack: the normal push f (sin θ, cos θ) at f = 1/cos θ leaves tan θ sideways
    assert _loads(_apex(theta), 0.0)[1] == pytest.approx(math.tan(theta), rel=1e-9)


@pytest.mark.parametrize("mu", [0.5, 10.0, math.inf])
def test_a_grain_that_rolls_is_not_held_on_a_tilted_support_whatever_the_friction(mu):
    assert _loads(_apex(0.2), mu, rotation=True)[1] > 0.1
    assert _loads(_apex(0.0), mu, rotation=True).max() == 0.0  # on the apex itself it is


def test_a_symmetric_pocket_holds_without_friction_on_a_rough_bottom_unless_its_base_can_roll():
    pocket = np.array([[10.0, R], [12.0, R], [11.0, R + math.sqrt(3.0) * R]])
    assert _loads(pocket, 0.0).max() == 0.0
    # the top grain presses each base grain sideways through its centre; the bottom's friction balances the force
    # but not its torque, so base disks that can rotate roll apart
    rolls = _loads(pocket, 0.0, rotation=True)
    assert rolls[:2].min() > 0.1 and rolls[2] == 0.0


def test_a_pocket_on_a_frictionless_bottom_spreads_unless_the_side_walls_hold_it():
    pocket = np.array([[R, R], [3 * R, R], [2 * R, R + math.sqrt(3.0) * R]])
    free = _loads(pocket + [5.0, 0.0], 0.0, mu_bottom=0.0, mu_side=0.0)
    walled = _loads(pocket, 0.0, mu_bottom=0.0, mu_side=0.0, width=4 * R)
    # the top grain's pushes along ±30° from the vertical press each base grain sideways by tan 30° / 2 of a load
    assert free[:2] == pytest.approx([0.5 * math.tan(math.pi / 6)] * 2, rel=1e-9)
    assert walled.max() == 0.0


def test_a_hexagonal_packing_between_walls_holds_without_friction_and_with_rotation():
    rows = []
    for k in range(4):
        off = R if k % 2 == 0 else 2 * R
        n = 6 if k % 2 == 0 else 5
        rows += [[off + 2 * R * i, R + k * math.sqrt(3.0) * R] for i in range(n)]
    assert _loads(np.array(rows), 0.0, mu_bottom=0.0, mu_side=0.0, rotation=True, width=12 * R).max() == 0.0
