"""Slow validations (``pytest -m slow``): the paper's central trend on the real system."""

import numpy as np
import pytest

import vibrobed


@pytest.mark.slow
def test_convection_weakens_with_shorter_contact_time():
    # SPEC §9 claims 3 and 5 on the paper's bed (N = 100, alpha = 2), 3 seeds x 60 periods:
    # mean J at t_c = 0.1 cs exceeds mean J at t_c = 0.01 cs by more than 3 combined
    # standard errors over seeds; at the realistic t_c = 0.00316 cs sigma >> 1 (above 3
    # by 2 standard errors), while near t_c = 0.1 cs it is of order 1 (below 2).
    # sigma measures dilation; a run whose bed compacted (h_cm < h_cm0, flagged by the run
    # itself, SPEC §7) has sigma < 0 from the compaction, not from detachment, so sigma
    # is averaged over the runs that did not compact, and at least two of three must be
    # left. (At alpha = 2 and t_c <= 0.01 cs one run in nine compacted in each full
    # reproduction: 0.1 mm of settling is as large as the dilation there; with vibrobed
    # 0.2, seed 2 at t_c = 0.00316 cs is such a run.)
    runs = {tc: [vibrobed.run(vibrobed.RunConfig(contact_time=tc, periods=60, seed=s)) for s in range(3)]
            for tc in (0.1, 0.01, 0.00316)}

    def stats(tc, key, skip_compacted=False):
        vals = [r[key] for r in runs[tc] if not (skip_compacted and r["compacted"])]
        assert len(vals) >= 2, f"t_c = {tc}: {3 - len(vals)} of 3 runs compacted"
        return np.mean(vals), np.std(vals, ddof=1) / np.sqrt(len(vals))

    j_long, se_long = stats(0.1, "J")
    j_short, se_short = stats(0.01, "J")
    assert j_long - j_short > 3 * np.hypot(se_long, se_short)
    s_long, _ = stats(0.1, "sigma")
    s_short, se = stats(0.00316, "sigma", skip_compacted=True)
    assert s_short - 2 * se > 3
    assert s_long < 2
