"""Slow validations (``pytest -m slow``): the paper's central trend on the real system."""

import numpy as np
import pytest

import vibrobed


@pytest.mark.slow
def test_convection_weakens_with_shorter_contact_time():
    # SPEC §9 claim 3 on the paper's bed (N = 100, alpha = 2), 3 seeds x 60 periods:
    # mean J at t_c = 0.1 cs exceeds mean J at t_c = 0.01 cs by more than 3 combined
    # standard errors over seeds, and sigma is larger at the shorter contact time.
    def stats(tc, key):
        vals = [vibrobed.run(vibrobed.RunConfig(contact_time=tc, periods=60, seed=s))[key] for s in range(3)]
        return np.mean(vals), np.std(vals, ddof=1) / np.sqrt(3)

    j_long, se_long = stats(0.1, "J")
    j_short, se_short = stats(0.01, "J")
    assert j_long - j_short > 3 * np.hypot(se_long, se_short)
    s_long, _ = stats(0.1, "sigma")
    s_short, _ = stats(0.01, "sigma")
    assert s_short > s_long
