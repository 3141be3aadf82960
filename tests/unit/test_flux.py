"""The flux field J~(r) and J of a hand-made trajectory, against values worked by hand."""

import math

import numpy as np
import pytest

from vibrobed.runner.observables import FluxField, NotComputedError, detachment_ratio


def test_hand_made_trajectory():
    # cells of 2 mm in a 6 mm wide box (3 columns). Two grains, three positions:
    #   grain A: (1, 1) -> (3, 1) -> (3, 1)   cell (0,0) -> (1,0) -> (1,0)
    #   grain B: (5, 1) -> (5, 3) -> (3, 3)   cell (2,0) -> (2,1) -> (1,1)
    ff = FluxField(width=6.0, cell_size=2.0)
    a = [[1.0, 1.0], [3.0, 1.0], [3.0, 1.0]]
    b = [[5.0, 1.0], [5.0, 3.0], [3.0, 3.0]]
    for k in range(2):
        ff.update([a[k], b[k]], [a[k + 1], b[k + 1]])
    # sample 1: A moves +x: adds (0.5, 0) to (0,0) and (1,0); B moves +z: (0, 0.5) to (2,0), (2,1)
    # sample 2: A stays; B moves -x: (-0.5, 0) to (2,1) and (1,1)
    # averaged over 2 samples:
    expect = {(0, 0): (0.25, 0), (1, 0): (0.25, 0), (2, 0): (0, 0.25), (2, 1): (-0.25, 0.25), (1, 1): (-0.25, 0)}
    field = ff.field
    assert field.shape == (2, 3, 2)
    for ix in range(3):
        for iz in range(2):
            assert tuple(field[:, ix, iz]) == pytest.approx(expect.get((ix, iz), (0, 0)))
    # J^2 = four cells with |J~|^2 = 0.0625 plus cell (2,1) with 0.125 = 0.375
    assert ff.J == pytest.approx(math.sqrt(0.0625 * 4 + 0.125))
    assert ff.samples == 2 and ff.crossings == 3
    # the real-displacement variant: displacements are 2 mm here, so it is 2x the cell one
    assert ff.J_mm == pytest.approx(2 * ff.J)


def test_no_crossing_gives_zero_and_results_raise_before_samples():
    ff = FluxField(width=26.0, cell_size=2.0)
    with pytest.raises(NotComputedError):
        _ = ff.J
    p = np.array([[1.0, 1.0], [5.1, 7.3]])
    ff.update(p, p + 0.5)  # moves within its cell
    assert ff.J == 0.0 and ff.samples == 1


def test_closed_loop_of_one_grain():
    # one grain goes round a 2x2 block of cells and returns: each cell gets two half
    # flows at right angles, J~ = (±0.5, ±0.5)/4 per cell, J = sqrt(4 x 2 x (1/8)^2)
    ff = FluxField(width=4.0, cell_size=2.0)
    path = [[1, 1], [3, 1], [3, 3], [1, 3], [1, 1]]
    for k in range(4):
        ff.update([path[k]], [path[k + 1]])
    assert ff.J == pytest.approx(math.sqrt(8) / 8)
    # circulation: bottom row flows +x, top row -x
    assert ff.field[0, 0, 0] > 0 and ff.field[0, 0, 1] < 0


def test_detachment_ratio_formula():
    # sigma = (h - h0) L / (N d0 v0 t_c)
    assert detachment_ratio(8.0, 7.0, 26.0, 100, 2.0, 1.3, 0.1) == pytest.approx(1.0 * 26 / (100 * 2 * 1.3 * 0.1))
    assert detachment_ratio(6.9, 7.0, 26.0, 100, 2.0, 1.3, 0.1) < 0  # compaction
