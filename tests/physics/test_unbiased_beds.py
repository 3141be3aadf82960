"""The unbiased J on beds: below the onset it measures no convection where the paper's J measures its
floor; well above it, it agrees with J. Slow (16 runs of 180 periods at t_c = 0.1 cs, about a minute).

Below the onset (α = 1.2 at t_c = 0.1 cs, where the onset is about 1.3–1.4) the grains rattle without a mean
flow: each grain's displacement stays bounded, so the flux of one block is undone in the next, the block
fields anticorrelate and Ĵ² comes out slightly negative (−0.0017 ± 0.0005 over seeds 1–8, against
J² = 0.0002). So the check is one-sided: no positive signal (Ĵ²'s seed mean below 3 of its standard errors),
no seed's sign-flip test below 0.5, while the paper's J stands 5 standard errors above 0 (J = 0.015 ± 0.003). At α = 0.75 the
bed never leaves the plate and no grain crosses a cell: J = Ĵ² = 0 exactly."""

import math

import numpy as np
import pytest

from vibrobed import RunConfig, run

SEEDS = range(1, 9)


def _runs(alpha):
    return [run(RunConfig(contact_time=0.1, alpha=alpha, seed=s)).summary for s in SEEDS]


@pytest.mark.slow
def test_below_the_onset_J2_u_shows_no_mean_flow_while_J_shows_its_floor():
    rows = _runs(1.2)
    j2 = np.array([r["J2_u"] for r in rows])
    j = np.array([r["J"] for r in rows])
    se = j2.std(ddof=1) / math.sqrt(len(j2))
    print(f"alpha = 1.2: J2_u = {j2.mean():.3g} +- {se:.2g}, J = {j.mean():.3g} +- {j.std(ddof=1) / math.sqrt(len(j)):.2g}")
    assert j2.mean() < 3 * se  # no positive signal (3 standard errors of the seed mean)
    assert all(r["J2_u_p"] >= 0.5 for r in rows)  # no seed's blocks show a mean flow
    assert j.mean() > 4 * j.std(ddof=1) / math.sqrt(len(j))  # the paper's J: its floor, 5 standard errors above 0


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
