"""The verdicts and the comparison rule every claim is judged by (docs/report.md, "Statistics").

Every number is a mean over seeds ± its standard error (:mod:`vibrobed.analysis.stats`). "a > b" is
*established* when a − b > k·sqrt(se_a² + se_b²) (k = :data:`K` = 2, or :data:`K_SCAN` = 3 where
one side was picked as the maximum or first crossing of a scan); the right sign below that margin is
*ambiguous*; the wrong sign is *not reproduced*. A value measured precisely inside a rule's grey band
(its whole interval in the band, so more seeds cannot move it out) is *intermediate*. A claim with several
parts is reproduced when every part is, not reproduced when any part is, ambiguous when any part is, and
intermediate otherwise (:func:`combine`).

A :class:`Judge` holds the margins in force and is passed to every rule: :data:`FIXED` is the rule
above; the group-sequential design of :mod:`vibrobed.analysis.sequential` (docs/report.md, "Settling
the claims") makes one per look with :meth:`Judge.sequential`, widened margins that also make a wrong
sign "not reproduced" only beyond the margin.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

from vibrobed.analysis.stats import Stat

REPRODUCED = "reproduced"
NOT_REPRODUCED = "not reproduced"
AMBIGUOUS = "ambiguous"
INTERMEDIATE = "intermediate"
VERDICTS = (REPRODUCED, NOT_REPRODUCED, INTERMEDIATE, AMBIGUOUS)

K = 2.0  # significance of a pre-specified comparison, in combined standard errors
K_SCAN = 3.0  # the same where one side is the maximum or first crossing of a scan (look-elsewhere)


@dataclass(frozen=True)
class Comparison:
    """Outcome of "a > b": the difference, its combined standard error, the margin used, and the verdict."""

    diff: float
    se: float
    k: float
    verdict: str
    note: str = ""

    @property
    def z(self) -> float:
        """The difference in combined standard errors (±inf when the error is zero)."""
        return self.diff / self.se if self.se > 0 else (math.inf if self.diff > 0 else -math.inf if self.diff < 0 else 0.0)

    def text(self) -> str:
        """The comparison as printed in the report: Δ ± se, its z and the margin it needed."""
        if not math.isfinite(self.diff):
            return f"no data ({self.note})" if self.note else "no data"
        z = self.z
        ztxt = f"{z:.1f}" if math.isfinite(z) else ("∞" if z > 0 else "−∞")
        return f"Δ = {self.diff:.3g} ± {self.se:.2g} ({ztxt} s.e.; needs > {self.k:.3g})"


def constant(value: float) -> Stat:
    """A threshold as a Stat without error (n = −1 marks an exact number)."""
    return Stat(float(value), 0.0, -1)


@dataclass(frozen=True)
class Judge:
    """The margins the rules judge by.

    ``margins`` maps a rule's nominal k (:data:`K`, :data:`K_SCAN`) to the margin used in its place, and
    ``(k, "threshold")`` to the margin of a comparison with an exact threshold (a one-sample test,
    :func:`constant`); a k it does not map is used as it is. With ``symmetric``, a comparison whose sign is
    wrong is "not reproduced" only beyond the margin (a − b < −margin·se), else ambiguous; without, any wrong
    sign is "not reproduced" (the fixed rule). A sequential design needs the symmetric form: otherwise a
    fluctuation of the first 3 seeds would end a claim.
    """

    margins: Mapping[Any, float] = field(default_factory=dict)
    symmetric: bool = False

    def __post_init__(self) -> None:
        object.__setattr__(self, "margins", MappingProxyType(dict(self.margins)))

    @classmethod
    def sequential(cls, margins: Mapping[Any, float]) -> Judge:
        """The judge of one look of a group-sequential design: ``margins`` as
        :func:`vibrobed.analysis.sequential.look_margins` gives them, both directions alike."""
        return cls(margins, symmetric=True)

    def margin(self, k: float, threshold: bool = False) -> float:
        """The margin in force for the nominal ``k`` (``threshold``: against an exact number)."""
        if threshold:
            return self.margins.get((k, "threshold"), self.margins.get(k, k))
        return self.margins.get(k, k)

    def greater(self, a: Stat, b: Stat, k: float = K) -> Comparison:
        """Is ``a`` > ``b``? Reproduced if a − b > c·sqrt(se_a² + se_b²) with c = :meth:`margin` of ``k``;
        ambiguous if only the sign is right (or, ``symmetric``, if a − b lies within ±c·se)."""
        k = self.margin(k, threshold=-1 in (a.n, b.n))
        if not (math.isfinite(a.mean) and math.isfinite(b.mean)):
            return Comparison(math.nan, math.nan, k, AMBIGUOUS, "a value is missing")
        diff = a.mean - b.mean
        se_a = a.se if math.isfinite(a.se) else (0.0 if a.n == -1 else math.nan)
        se_b = b.se if math.isfinite(b.se) else (0.0 if b.n == -1 else math.nan)
        se = math.sqrt(se_a**2 + se_b**2)
        if not math.isfinite(se):
            return Comparison(diff, se, k, AMBIGUOUS if diff > 0 else NOT_REPRODUCED, "fewer than 2 seeds: no error bar")
        if diff > k * se:
            return Comparison(diff, se, k, REPRODUCED)
        if self.symmetric:
            return Comparison(diff, se, k, NOT_REPRODUCED if diff < -k * se else AMBIGUOUS)
        return Comparison(diff, se, k, AMBIGUOUS if diff > 0 else NOT_REPRODUCED)


FIXED = Judge()  # the fixed-margin rule: k = K or K_SCAN whatever the number of seeds


def greater(a: Stat, b: Stat, k: float = K) -> Comparison:
    """Is ``a`` > ``b`` by the fixed-margin rule (:data:`FIXED`)? See :meth:`Judge.greater`."""
    return FIXED.greater(a, b, k)


def combine(verdicts: Iterable[str]) -> str:
    """All parts reproduced → reproduced; any part not reproduced → not reproduced; any part ambiguous (or
    no part) → ambiguous; else (parts reproduced or intermediate) → intermediate."""
    v = list(verdicts)
    if v and all(x == REPRODUCED for x in v):
        return REPRODUCED
    if any(x == NOT_REPRODUCED for x in v):
        return NOT_REPRODUCED
    if not v or any(x not in (REPRODUCED, INTERMEDIATE) for x in v):
        return AMBIGUOUS
    return INTERMEDIATE


def onset_not_earlier(later, earlier) -> str:
    """Is the onset ``later`` no earlier than ``earlier`` (two :class:`vibrobed.analysis.onsets.Onset`)? By their
    90 % intervals (an onset beyond the grid: open to +∞): wholly at or above → reproduced, wholly below → not
    reproduced, overlapping, or neither with an onset in the grid → ambiguous."""
    if math.isinf(later.lo) and math.isinf(earlier.lo):
        return AMBIGUOUS
    if later.lo >= earlier.hi:
        return REPRODUCED
    if later.hi < earlier.lo:
        return NOT_REPRODUCED
    return AMBIGUOUS
