"""A group-sequential design for settling the claims with more seeds (docs/report.md, "Settling the claims").

Adding seeds until a test passes is optional stopping: looked at after every round, a
fixed margin of k standard errors is crossed by chance far more often than once. The
design, fixed before any data:

* Looks after 3, 6, 9, … seeds, up to ``max_seeds`` (default 12): seeds are added in
  rounds of 3 to the sweeps that feed an undecided claim.
* Every comparison "a > b by k s.e." of the report's rules keeps its nominal one-sided
  error rate α(k) = 1 − Φ(k) (k = 2: 2.3 %; k = 3: 0.13 %) over *all* looks together.
  z is the report's statistic, (mean_a − mean_b)/sqrt(se_a² + se_b²) with standard errors
  estimated from the n seeds of each point; with equal n and equal scatter it is Student's
  t with 2n − 2 degrees of freedom, whose tails at n = 3 are far heavier than normal.
  So the boundary is set on the p-value scale (Pocock): at every look, a comparison is
  decided when its one-sided t p-value is below the same α′(k, looks), chosen so that the
  chance of any look deciding under the null hypothesis is α(k). In s.e. units that is the
  margin c_n = t⁻¹(1 − α′; 2n − 2) at look n: wide at 3 seeds, narrower later.
* A comparison with an exact threshold (claim 4's fractions, σ > 3) is a one-sample test:
  z = (mean − threshold)/se is Student's t with n − 1 degrees of freedom, whose tails are
  heavier still, so it gets its own boundary (``one_sample=True``), calibrated the same way.
* α′ is calibrated by simulation (normal seed-to-seed scatter, 200 000 null studies, a
  fixed random seed; the Monte Carlo error of the rate it gives is :func:`boundary_error`).
* Both directions alike: "not reproduced" needs the margin too (z < −c), not just the
  wrong sign as in the fixed rule, or a fluctuation of the first 3 seeds would end a claim.
  (Rules that decide by a threshold on a value, not by a comparison — claim 2's onset
  positions, claim 4's fractions — keep their thresholds.)
* A claim decided at a look (reproduced or not reproduced) stops; one still ambiguous at
  the last look is reported as undecided within ``max_seeds``.

Normal scatter is an assumption: J over seeds is skewed near thresholds; the test on
synthetic data (``tests/unit/test_sequential.py``) checks the rate the design promises.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

ROUND = 3
DEFAULT_MAX_SEEDS = 12
N_SIM = 200_000
SIM_SEED = 13_2026


def looks(max_seeds: int = DEFAULT_MAX_SEEDS, first: int = ROUND, step: int = ROUND) -> tuple[int, ...]:
    """The seed counts at which the claims are judged: first, first + step, …, up to max_seeds."""
    if max_seeds < first:
        raise ValueError(f"max_seeds must be at least {first}, got {max_seeds}")
    return tuple(range(first, max_seeds + 1, step))


def nominal_rate(k: float) -> float:
    """One-sided error rate of a single look at margin k under normal errors: 1 − Φ(k)."""
    return 0.5 * math.erfc(k / math.sqrt(2.0))


def z_statistic(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The report's z of the last axis' seeds: (mean_a − mean_b)/sqrt(se_a² + se_b²)."""
    n_a, n_b = a.shape[-1], b.shape[-1]
    se2 = a.var(axis=-1, ddof=1) / n_a + b.var(axis=-1, ddof=1) / n_b
    return (a.mean(axis=-1) - b.mean(axis=-1)) / np.sqrt(se2)


def one_sample_z(a: np.ndarray) -> np.ndarray:
    """The report's z against an exact threshold (here 0): mean_a / se_a over the last axis."""
    return a.mean(axis=-1) / np.sqrt(a.var(axis=-1, ddof=1) / a.shape[-1])


def dof(n: int, one_sample: bool = False) -> int:
    """Degrees of freedom of the report's z at n seeds a point: 2n − 2 (two points), n − 1 (one and a threshold)."""
    return n - 1 if one_sample else 2 * n - 2


def p_value(z, n: int, one_sample: bool = False):
    """One-sided p-value of z at n seeds a point (Student's t with :func:`dof` degrees of freedom)."""
    from scipy import stats

    return stats.t.sf(z, dof(n, one_sample))


def _min_p(look_ns: tuple[int, ...], n_sim: int, seed: int, one_sample: bool = False) -> np.ndarray:
    """min over looks of the one-sided p-value between two points (or a point and a threshold) with no
    true difference."""
    rng = np.random.default_rng(seed)
    n_max = look_ns[-1]
    out = np.empty(n_sim)
    chunk = 50_000
    for start in range(0, n_sim, chunk):
        m = min(chunk, n_sim - start)
        a = rng.standard_normal((m, n_max))
        b = rng.standard_normal((m, n_max))
        zs = [one_sample_z(a[:, :n]) if one_sample else z_statistic(a[:, :n], b[:, :n]) for n in look_ns]
        out[start:start + m] = np.min([p_value(z, n, one_sample) for z, n in zip(zs, look_ns)], axis=0)
    return out


@lru_cache(maxsize=32)
def adjusted_rate(k: float, look_ns: tuple[int, ...], n_sim: int = N_SIM, seed: int = SIM_SEED,
                  one_sample: bool = False) -> float:
    """α′(k, looks): the per-look p-value bound that keeps 1 − Φ(k) over all looks together."""
    return float(np.quantile(_min_p(tuple(look_ns), n_sim, seed, one_sample), nominal_rate(k)))


def boundary(k: float, look_ns: tuple[int, ...], one_sample: bool = False) -> tuple[float, ...]:
    """The margins c_n (in s.e. units) at each look n of ``look_ns`` (``one_sample``: against a threshold)."""
    from scipy import stats

    a = adjusted_rate(float(k), tuple(look_ns), one_sample=one_sample)
    return tuple(float(stats.t.isf(a, dof(n, one_sample))) for n in look_ns)


def look_margins(k_values, look_ns: tuple[int, ...], i: int) -> dict:
    """The margins in force at look ``i`` for each nominal k: {k: two-point margin, (k, "threshold"): margin
    against a threshold}, the mapping :meth:`vibrobed.reproduction.rules.Judge.sequential` takes."""
    out: dict = {}
    for k in k_values:
        out[k] = boundary(k, look_ns)[i]
        out[(k, "threshold")] = boundary(k, look_ns, one_sample=True)[i]
    return out


def boundary_error(k: float, look_ns: tuple[int, ...], n_sim: int = N_SIM) -> float:
    """Monte Carlo standard error of the rate that :func:`boundary` gives: sqrt(α(1 − α)/n_sim)."""
    a = nominal_rate(k)
    return math.sqrt(a * (1.0 - a) / n_sim)


def decide(z: float, c: float, last: bool) -> str:
    """One comparison at one look: ``reproduced`` above c, ``not reproduced`` below −c, else
    ``continue`` (``ambiguous`` at the last look)."""
    if z > c:
        return "reproduced"
    if z < -c:
        return "not reproduced"
    return "ambiguous" if last else "continue"


def describe(max_seeds: int = DEFAULT_MAX_SEEDS, ks=(2.0, 3.0)) -> str:
    """The design in one paragraph, with its margins (for the report)."""
    ls = looks(max_seeds)
    margins = "; ".join(f"k = {k:g} (rate {100 * nominal_rate(k):.2g} %): α′ = {adjusted_rate(k, ls):.3g}, c = "
                        + ", ".join(f"{c:.3g}" for c in boundary(k, ls)) + " (against a threshold: "
                        + ", ".join(f"{c:.3g}" for c in boundary(k, ls, one_sample=True)) + ")" for k in ks)
    return (f"Group-sequential design fixed before the data: looks after {', '.join(map(str, ls))} seeds "
            f"(rounds of {ROUND}, at most {max_seeds}). Every k-s.e. comparison of the rules keeps its one-sided "
            f"false-positive rate 1 − Φ(k) over all looks together: at each look it is decided when its Student-t "
            f"p-value (2n − 2 degrees of freedom between two points, n − 1 against an exact threshold) is below α′, "
            f"the Pocock bound found by simulating {N_SIM} null studies; in s.e. units the margins per look are "
            f"{margins}. Seeds are added only at the points that feed a still undecided part of a claim. A part is "
            f"decided at a look before the last only when that look's margin established it: its verdict must be "
            f"the same with the last look's (narrowest) margins and must not also come out with infinite margins "
            f"(a verdict that needs no margin, such as a wrong sign or an onset pushed late by a wide margin, waits "
            f"for the last look). A claim is decided when all its parts are, or one is 'not reproduced'; one "
            f"still ambiguous after {ls[-1]} seeds is undecided.")
