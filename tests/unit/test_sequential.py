"""The group-sequential design on synthetic data of known truth.

Under the null hypothesis (no true difference) the procedure — look after 3, 6, 9, 12 seeds,
stop at the first decision — must declare "reproduced" at the nominal one-sided rate
1 − Φ(k) of its k, over all looks together. 20 000 fresh null studies (a random seed other
than the calibration's) estimate that rate with a standard error of sqrt(α(1 − α)/20000):
0.1 % at k = 2; the test allows 4 of those (plus the calibration's own error). The naive
procedure (the fixed margin k = 2 at every look) is shown to fail the same test.
"""

import numpy as np
import pytest

from vibrobed.analysis.sequential import boundary, decide, looks, nominal_rate, z_statistic

LOOKS = looks(12)


def _run(effect, n_studies, rng, margins):
    """Fraction of studies that end "reproduced", "not reproduced", "ambiguous"; mean seeds used."""
    a = rng.standard_normal((n_studies, LOOKS[-1])) + effect
    b = rng.standard_normal((n_studies, LOOKS[-1]))
    outcome = np.full(n_studies, "ambiguous", dtype=object)
    used = np.full(n_studies, LOOKS[-1])
    open_ = np.ones(n_studies, dtype=bool)
    for i, n in enumerate(LOOKS):
        z = z_statistic(a[:, :n], b[:, :n])
        for s in np.nonzero(open_)[0]:
            d = decide(z[s], margins[i], last=i == len(LOOKS) - 1)
            if d != "continue":
                outcome[s] = d
                used[s] = n
                open_[s] = False
    return {k: float(np.mean(outcome == k)) for k in ("reproduced", "not reproduced", "ambiguous")}, float(used.mean())


def test_false_positive_rate_is_the_nominal_one_over_all_looks():
    k = 2.0
    alpha = nominal_rate(k)
    rates, _ = _run(0.0, 20_000, np.random.default_rng(7), boundary(k, LOOKS))
    se = np.sqrt(alpha * (1 - alpha) / 20_000)
    assert abs(rates["reproduced"] - alpha) < 4 * se + 0.002
    assert abs(rates["not reproduced"] - alpha) < 4 * se + 0.002  # symmetric
    # the naive rule (k = 2 at every look, as if each look were the only one) is far above α
    naive, _ = _run(0.0, 20_000, np.random.default_rng(8), [k] * len(LOOKS))
    assert naive["reproduced"] > 3 * alpha


def test_a_real_effect_is_found_and_more_seeds_find_it_more_often():
    margins = boundary(2.0, LOOKS)
    rates, used = _run(1.0, 4000, np.random.default_rng(9), margins)  # a difference of one seed s.d.
    rng = np.random.default_rng(10)
    z3 = z_statistic(rng.standard_normal((4000, 3)) + 1.0, rng.standard_normal((4000, 3)))
    single = float(np.mean(z3 > boundary(2.0, (3,))[0]))  # one look at 3 seeds, same error rate
    assert rates["reproduced"] > 2 * single  # about 0.50 against 0.13
    assert rates["not reproduced"] < 0.002
    assert 3 < used < 12  # some studies stop early


def test_margins_widen_with_the_number_of_looks_and_narrow_with_seeds():
    one = boundary(2.0, (3,))[0]
    many = boundary(2.0, LOOKS)
    assert one == pytest.approx(2.87, abs=0.02)  # Student's t, 4 degrees of freedom, at 2.28 %
    assert many[0] > one  # the first of four looks must be stricter than a single look
    assert list(many) == sorted(many, reverse=True)  # t's tails thin as seeds are added
    with pytest.raises(ValueError):
        looks(2)


def test_threshold_comparisons_keep_their_rate_with_their_own_margins():
    # a point against an exact threshold is a one-sample test (n − 1 degrees of freedom): its own boundary
    # keeps 1 − Φ(2) over the four looks, while the two-point margins would let it through far more often
    from vibrobed.analysis.sequential import one_sample_z

    k, n_studies = 2.0, 20_000
    alpha = nominal_rate(k)
    rng = np.random.default_rng(11)
    a = rng.standard_normal((n_studies, LOOKS[-1]))

    def rate(margins):
        hit = np.zeros(n_studies, dtype=bool)
        for i, n in enumerate(LOOKS):
            hit |= one_sample_z(a[:, :n]) > margins[i]
        return float(hit.mean())

    se = np.sqrt(alpha * (1 - alpha) / n_studies)
    assert abs(rate(boundary(k, LOOKS, one_sample=True)) - alpha) < 4 * se + 0.002
    assert rate(boundary(k, LOOKS)) > 1.5 * alpha
