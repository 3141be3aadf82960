"""The unbiased convection estimator Ĵ², its sign-flip test and jackknife, and the roll amplitude.

Synthetic block fields stand in for a run's: independent noise (random cell crossings with no
mean flow) and a known mean field plus noise. Tolerances are the Monte-Carlo standard errors of
the draws (4 standard errors: a false failure has probability below 10⁻⁴; the draws are seeded)."""

import itertools
import math

import numpy as np
import pytest

from vibrobed.runner import convection as cv

SHAPE = (2, 13, 12)  # components, cells across, cells up: the paper's box


def _draws(n, blocks, mean=None, noise=1.0, seed=0):
    rng = np.random.default_rng(seed)
    base = np.zeros(SHAPE) if mean is None else mean
    return base + noise * rng.standard_normal((n, blocks, *SHAPE))


def test_J2_is_the_mean_over_block_pairs_one_block_apart():
    b = _draws(1, 5)[0]
    apart = np.mean([np.sum(b[i] * b[j]) for i, j in itertools.permutations(range(5), 2) if abs(i - j) >= 2])
    everyone = np.mean([np.sum(b[i] * b[j]) for i, j in itertools.permutations(range(5), 2)])
    assert cv.GAP == 2 and cv.unbiased_J2(b) == pytest.approx(apart, rel=1e-12)
    assert cv.unbiased_J2(b, gap=1) == pytest.approx(everyone, rel=1e-12)
    # leaving block 2 out keeps blocks 1 and 3 apart: the places in time, not the list, define neighbours
    rest = np.delete(b, 2, axis=0)
    kept = np.mean([np.sum(b[i] * b[j]) for i, j in itertools.permutations((0, 1, 3, 4), 2) if abs(i - j) >= 2])
    assert cv.unbiased_J2(rest, index=np.array([0, 1, 3, 4])) == pytest.approx(kept, rel=1e-12)
    assert math.isnan(cv.unbiased_J2(b[:2]))  # two adjacent blocks: no pair


def test_rattling_grains_bias_all_pairs_low_and_pairs_apart_not():
    # a grain caged at a cell boundary: its block field is a difference of bounded positions, y_(b+1) − y_b,
    # so adjacent blocks share y_(b+1). Over all pairs E[Ĵ²] = −2 Σ_r Var y / B (the 2(B − 1) adjacent ordered
    # pairs of the B(B − 1), each −Var y per cell); pairs one block apart share nothing, E = 0
    rng = np.random.default_rng(13)
    y = 0.3 * rng.standard_normal((4000, 10, *SHAPE))
    blocks = np.diff(y, axis=1)  # B = 9
    everyone = np.array([cv.unbiased_J2(d, gap=1) for d in blocks])
    apart = np.array([cv.unbiased_J2(d) for d in blocks])
    expected = -2 * np.prod(SHAPE) * 0.09 / 9
    assert everyone.mean() == pytest.approx(expected, abs=4 * everyone.std(ddof=1) / math.sqrt(len(everyone)))
    assert abs(apart.mean()) < 4 * apart.std(ddof=1) / math.sqrt(len(apart))
    assert expected < -10 * apart.std(ddof=1) / math.sqrt(len(apart))  # the bias is resolved: the test can fail


def test_no_mean_flow_gives_J2_of_mean_zero_while_J_has_a_floor():
    draws = _draws(4000, 9, noise=0.3)
    j2 = np.array([cv.unbiased_J2(d) for d in draws])
    floor = np.array([np.sum(d.mean(axis=0) ** 2) for d in draws])  # the paper's J² of the whole window
    assert abs(j2.mean()) < 4 * j2.std(ddof=1) / math.sqrt(len(j2))
    # E[J²] = Σ_r Var m̄(r) = 312 cells × 0.09 / 9
    assert floor.mean() == pytest.approx(np.prod(SHAPE) * 0.09 / 9, rel=4 * floor.std() / floor.mean() / math.sqrt(4000))


def test_a_known_mean_flow_is_measured_without_its_noise():
    rng = np.random.default_rng(7)
    mu = 0.05 * rng.standard_normal(SHAPE)
    draws = _draws(4000, 9, mean=mu, noise=0.3, seed=1)
    j2 = np.array([cv.unbiased_J2(d) for d in draws])
    assert j2.mean() == pytest.approx(np.sum(mu**2), abs=4 * j2.std(ddof=1) / math.sqrt(len(j2)))
    # the sign-flip test sees a flow of |μ|² = 2.7 against a noise of 0.3 per cell and block: every draw
    # gets the smallest p-value of B = 9 blocks, 1/256
    strong = 2.0 * mu + draws[:200] - mu
    assert all(cv.sign_flip_p(d) == 1 / 256 for d in strong)


def test_sign_flip_p_value_is_uniform_under_the_null():
    draws = _draws(3000, 9, noise=1.0, seed=3)
    p = np.array([cv.sign_flip_p(d) for d in draws])
    assert p.min() >= 1 / 256 and p.max() == 1.0  # 2^(B-1) distinct patterns
    for a in (0.05, 0.1, 0.25, 0.5):
        se = math.sqrt(a * (1 - a) / len(p))
        assert abs(np.mean(p <= a) - a) < 4 * se, a


def test_jackknife_of_a_mean_is_its_standard_error():
    # the jackknife is exact for a linear estimator: the leave-one-out means give s/sqrt(B)
    x = np.random.default_rng(5).standard_normal((10, 1))
    se = cv.jackknife(x, lambda b, w, i: float(np.mean(b)))
    assert se == pytest.approx(x.std(ddof=1) / math.sqrt(10), rel=1e-12)


def test_J_of_blocks_is_the_weighted_window():
    b = _draws(1, 4)[0]
    w = np.array([10.0, 11.0, 10.0, 9.0])
    whole = np.tensordot(w, b, axes=1) / w.sum()
    assert cv.J_of_blocks(b, w) == pytest.approx(math.sqrt(np.sum(whole**2)), rel=1e-12)


def _rolls(sense=1.0):
    """Two rolls: J̃_z = sense × (−cos 2πx/L) (up in the centre, down at the walls for sense > 0), J̃_x to match."""
    nx, nz = SHAPE[1], SHAPE[2]
    x = (np.arange(nx) + 0.5) / nx
    z = (np.arange(nz) + 0.5) / nz
    f = np.zeros(SHAPE)
    f[1] = sense * -np.cos(2 * np.pi * x)[:, None] * np.sin(np.pi * z)[None, :]
    f[0] = sense * np.sin(2 * np.pi * x)[:, None] * np.cos(np.pi * z)[None, :]
    return f


def test_roll_sign_says_which_way_the_rolls_turn_and_the_mirror_keeps_it():
    r = cv.roll_amplitude(_rolls(+1.0))
    assert r > 0 and cv.roll_amplitude(_rolls(-1.0)) == pytest.approx(-r)
    mirrored = _rolls(+1.0)[:, ::-1, :].copy()
    mirrored[0] *= -1  # x → L − x flips the horizontal flux, keeps the vertical
    assert cv.roll_amplitude(mirrored) == pytest.approx(r, rel=1e-12)
    # a uniform upward drift (no rolls) has no roll amplitude: φ has zero mean over the columns
    drift = np.zeros(SHAPE)
    drift[1] = 1.0
    assert cv.roll_amplitude(drift) == pytest.approx(0.0, abs=1e-12)
    # linear: the mean of the blocks' R is the window's R
    b = _draws(1, 6, mean=_rolls(), seed=9)[0]
    assert np.mean([cv.roll_amplitude(x) for x in b]) == pytest.approx(cv.roll_amplitude(b.mean(axis=0)), rel=1e-12)


def test_estimators_from_fine_blocks():
    rng = np.random.default_rng(11)
    counts = np.full(18, 10.0)
    sums = (0.1 * _rolls() + 0.3 * rng.standard_normal((18, *SHAPE))) * counts[:, None, None, None]
    e = cv.estimators(sums, counts)
    means, c = cv.merge_pairs(sums, counts)
    assert means.shape[0] == 9 and np.all(c == 20)
    assert e["J2_u"] == pytest.approx(cv.unbiased_J2(means)) and e["J_u"] == pytest.approx(math.sqrt(e["J2_u"]))
    assert e["J2_u_2B"] == pytest.approx(cv.unbiased_J2(sums / 10.0)) and e["J2_u_gap"] == cv.GAP
    assert e["roll"] > 0 and e["roll_sem"] > 0 and e["J2_u_sem"] > 0 and 0 < e["J2_u_p"] <= 1
    short = cv.estimators(sums[:4], counts[:4])  # 2 blocks: no pair one block apart, but a roll amplitude
    assert all(math.isnan(short[k]) for k in ("J2_u", "J_u", "J2_u_p", "J2_u_sem")) and short["roll"] > 0
    assert all(math.isnan(v) for k, v in cv.estimators(sums[:2], counts[:2]).items() if k != "J2_u_gap")
    counts[3] = 0  # an empty block (a run resumed from an older checkpoint): no estimate
    assert math.isnan(cv.estimators(sums, counts)["J2_u"])
