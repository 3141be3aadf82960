"""What every claim's rule shares: the :class:`Verdict`, the claims as the paper states them, and the
measure the rules judge (docs/report.md, "The rules, on the unbiased J").

The rules judge the unbiased Ĵ² (the run key ``J2_u``): its seed mean is unbiased, so comparisons are
made on it, and the tables show it in J's units as J_u = sign(mean Ĵ²)·sqrt(‖mean Ĵ²‖) (:func:`ju_text`),
with the paper's J beside it. A sweep whose runs lack Ĵ² (vibrobed 0.2's runs, which stored no block
fields) is judged on J instead, and its verdicts say so (:func:`measure`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from vibrobed.analysis.stats import Stat
from vibrobed.analysis.sweeps import has_unbiased
from vibrobed.reproduction.rules import AMBIGUOUS
from vibrobed.runner.convection import signed_sqrt  # J_u from a mean Ĵ²

J2 = "J2_u"  # the unbiased Ĵ² [cells²/sample²]
PAPER_J = "J"  # the paper's J [cells/sample], kept beside it

# The claims in the paper's words (Phys. Rev. E 50, R1762, 1994); docs/report.md, "The paper's claims"
CLAIMS = {
    1: "\"J is in general an increasing function of α. For quite large α J decreases again, a fact due to the "
       "decrease in the particles' density.\" (Fig. 1)",
    2: "\"For large t_c convection starts for α around unity (as found by Taguchi) whereas for small t_c, i.e., closer "
       "to the physical situation, the onset of convection is above α = 2.\" (Fig. 1; its smallest t_c is 0.00316 cs)",
    3: "\"The strength of the convection decreases with decreasing t_c.\" (Figs. 2–4, α = 2)",
    4: "\"Figure 2(a) shows convection in the whole volume, Fig. 2(b) only in the upper half, and Fig. 2(c) only some "
       "motion in the uppermost layer.\" (α = 2; t_c = 0.222, 0.1, 0.01 cs)",
    5: "\"The sharp increase of the convection strength J correlates with the decrease of σ to values below unity\"; "
       "\"lowering t_c reduces the detachment\": σ ≫ 1 at small t_c. (Fig. 4)",
    6: "\"Due to the large friction of the particles with the boundaries, convection is enhanced\" (citing Taguchi): "
       "with the side walls' dissipation factor 1 instead of 20, convection weakens. (Not tested in the paper.)",
}


@dataclass
class Verdict:
    """A claim's verdict, the rule that gave it, and the evidence (a table and notes)."""

    claim: int
    verdict: str
    rule: str
    header: list[str] = field(default_factory=list)
    rows: list[list[str]] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    parts: dict[str, str] = field(default_factory=dict)
    data: dict[str, Any] = field(default_factory=dict)

    @property
    def text(self) -> str:
        """The claim in the paper's words (docs/report.md, "The paper's claims")."""
        return CLAIMS[self.claim]


def no_data(claim: int, rule: str, what: str) -> Verdict:
    """The verdict of a claim whose data is missing: ambiguous, with a note that says what is missing."""
    return Verdict(claim, AMBIGUOUS, rule, notes=[f"no data: {what}"], parts={"data": AMBIGUOUS})


def measure(ds) -> str:
    """The variable a rule judges in ``ds``: Ĵ² where its runs have it, else the paper's J."""
    return J2 if has_unbiased(ds) else PAPER_J


def measure_note(var: str) -> list[str]:
    """The note a verdict carries when it was judged on the paper's J for want of Ĵ²."""
    return [] if var == J2 else ["judged on the paper's J: these runs store no block fields, so they have no Ĵ²"]


def ju_text(st: Stat, var: str = J2) -> str:
    """A seed mean of Ĵ² as J_u in J's units, with the image of mean ± s.e. in brackets; a J Stat as itself."""
    if var != J2:
        return st.text()
    if not math.isfinite(st.mean):
        return "n/a"
    if not math.isfinite(st.se):
        return f"{signed_sqrt(st.mean):.3g}"
    return f"{signed_sqrt(st.mean):.3g} [{signed_sqrt(st.mean - st.se):.3g}, {signed_sqrt(st.mean + st.se):.3g}]"


def unit_name(var: str) -> str:
    """The column header of a judged value."""
    return "J_u [cells/sample] (mean Ĵ² ± s.e. mapped)" if var == J2 else "J [cells/sample]"
