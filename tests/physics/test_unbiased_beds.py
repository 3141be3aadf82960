"""The unbiased J on beds: below the onset it measures no convection where the paper's J measures its
floor; well above it, it agrees with J. Slow (16 runs of 180 periods at t_c = 0.1 cs, about a minute).

Below the onset (α = 1.2 at t_c = 0.1 cs, where the onset is about 1.3–1.4) the grains rattle without a mean
flow: each grain's displacement stays bounded, so the flux of one block is undone in the next. Ĵ² pairs blocks
one block apart, which share no end point, so its seed mean is consistent with 0 (within 3 of its standard
errors), and the estimator over all pairs, which pairs neighbours too, is not: it lies below 0 by more than its
own 3 standard errors. No seed's sign-flip test is below 0.05, while the paper's J stands well above 0. At
α = 0.75 the bed never leaves the plate and no grain crosses a cell: J = Ĵ² = 0 exactly."""

import math

import numpy as np
import pytest

from vibrobed import RunConfig, run
from vibrobed.runner.convection import merge_pairs, unbiased_J2

SEEDS = range(1, 9)


def _runs(alpha):
    """The runs' summaries, each with Ĵ² over all pairs of its blocks (neighbours too) beside it."""
    rows = []
    for s in SEEDS:
        r = run(RunConfig(contact_time=0.1, alpha=alpha, seed=s))
        c = r.dataset["flux_block_samples"].values.astype(float)
        means, _ = merge_pairs(r.dataset["flux_block"].values * c[:, None, None, None], c)
        rows.append({**r.summary, "unbiased_all_pairs": unbiased_J2(means, gap=1)})
    return rows


@pytest.mark.slow
def test_below_the_onset_J2_u_shows_no_mean_flow_while_J_shows_its_floor():
    rows = _runs(1.2)
    j2 = np.array([r["J2_u"] for r in rows])
    j = np.array([r["J"] for r in rows])
    allpairs = np.array([r["unbiased_all_pairs"] for r in rows])
    se, se_all = (x.std(ddof=1) / math.sqrt(len(x)) for x in (j2, allpairs))
    print(f"alpha = 1.2: J2_u = {j2.mean():.3g} +- {se:.2g} (all pairs: {allpairs.mean():.3g} +- {se_all:.2g}), "
          f"J = {j.mean():.3g} +- {j.std(ddof=1) / math.sqrt(len(j)):.2g}")
    assert abs(j2.mean()) < 3 * se  # no mean flow, and no bias: 3 standard errors of the seed mean
    assert allpairs.mean() < -3 * se_all  # neighbouring blocks anticorrelate: the bias the gap removes
    assert all(r["J2_u_p"] >= 0.05 for r in rows)  # no seed's blocks show a mean flow
    assert j.mean() > 4 * j.std(ddof=1) / math.sqrt(len(j))  # the paper's J: its floor, well above 0


@pytest.mark.slow
def test_well_above_the_onset_J_u_and_J_agree_within_a_few_percent():
    rows = _runs(3.0)
    j2 = np.mean([r["J2_u"] for r in rows])
    j = np.mean([r["J"] for r in rows])
    print(f"alpha = 3: J_u of the seed mean = {math.sqrt(j2):.4g}, J = {j:.4g}; roll = {np.mean([r['roll'] for r in rows]):.3g}")
    assert math.sqrt(j2) == pytest.approx(j, rel=0.08)  # J² = Ĵ² + floor: the floor is a few % of J² here
    assert all(r["roll"] > 0 for r in rows)  # the rolls turn one way: down at the side walls
    # B and 2B blocks agree: the blocks outlast the field's correlation time
    for r in rows:
        assert abs(r["J2_u_2B"] - r["J2_u"]) < 3 * r["J2_u_sem"]
