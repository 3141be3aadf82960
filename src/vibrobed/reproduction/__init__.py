"""The reproduction of Luding et al. (1994): the claims, the rules that judge them, the report.

* :mod:`~vibrobed.reproduction.rules` — the verdicts, the comparison rule and the :class:`Judge` that
  holds its margins (docs/report.md, "Statistics");
* :mod:`~vibrobed.reproduction.verdict` — the verdict, the claims in the paper's words, the measure judged (Ĵ²);
* :mod:`~vibrobed.reproduction.claims` — claims 1–6 and their rules (docs/report.md, "The paper's claims"), with
  :mod:`~vibrobed.reproduction.regions` (claim 4) and :mod:`~vibrobed.reproduction.detachment` (claim 5);
* :mod:`~vibrobed.reproduction.findings` — the findings summary at the top of the report;
* :mod:`~vibrobed.reproduction.adaptive` — seeds added in rounds to the undecided claims
  (docs/report.md, "Settling the claims");
* :mod:`~vibrobed.reproduction.sections` and :mod:`~vibrobed.reproduction.beyond` — the report's sections;
* :mod:`~vibrobed.reproduction.render` — Markdown and HTML;
* :mod:`~vibrobed.reproduction.pipeline` — ``vibrobed reproduce``: :func:`reproduce`, :func:`write_report`.

vibrobed 0.2's ``vibrobed.report`` is this package (``vibrobed._compat``): its names are here, the
few that 0.3 keeps in :mod:`vibrobed.analysis` too, until 0.4. Gone: ``margins``, the context
manager that changed module-level margins (pass a :class:`Judge`), and ``Stat``
(:mod:`vibrobed.analysis.stats`).
"""

from vibrobed.analysis.curves import log_crossing  # 0.2 name
from vibrobed.analysis.mobility import MOVE_THRESHOLD_D0, fractions_dataset  # 0.2 names
from vibrobed.analysis.stats import spearman, stat_of, stats_along  # 0.2 names
from vibrobed.analysis.sweeps import paper_grid  # 0.2 names
from vibrobed.reproduction.adaptive import add_seed_rounds, refine_onsets
from vibrobed.reproduction.beyond import (
    BEYOND_RULE,
    PREPARATION_RULE,
    REALISTIC_RULE,
    beyond_blocks,
    preparation_blocks,
    realistic_blocks,
)
from vibrobed.reproduction.claims import (
    CLAIMS,
    LARGE_TC,
    MOVING,
    ONSET_LARGE_MAX,
    ONSET_LARGE_OK,
    ONSET_MIN_RISE,
    ONSET_SMALL_AMBIG,
    ONSET_SMALL_MIN,
    RULE1,
    RULE2,
    RULE3,
    RULE4,
    RULE5,
    RULE6,
    SIGMA_BIG,
    STILL,
    Verdict,
    claim1,
    claim2,
    claim3,
    claim4,
    claim5,
    claim6,
    evaluate,
    onset_min_rise,
    onset_threshold,
    onsets,
)
from vibrobed.reproduction.pipeline import META_FILE, machine_info, reproduce, study_span, tiny_specs, write_report
from vibrobed.reproduction.render import HTML_STYLE, render_html, render_markdown
from vibrobed.reproduction.rules import (
    AMBIGUOUS,
    FIXED,
    INTERMEDIATE,
    K_SCAN,
    NOT_REPRODUCED,
    REPRODUCED,
    VERDICTS,
    Comparison,
    Judge,
    K,
    combine,
    constant,
    greater,
    onset_not_earlier,
)
from vibrobed.reproduction.sections import (
    FIGURE_CAPTIONS,
    FIGURE_CLAIMS,
    adaptive_blocks,
    build_blocks,
    onset_blocks,
    why_undecided,
)

settled_blocks = adaptive_blocks  # 0.2 name

__all__ = [
    "AMBIGUOUS", "BEYOND_RULE", "CLAIMS", "FIGURE_CAPTIONS", "FIGURE_CLAIMS", "FIXED", "HTML_STYLE", "INTERMEDIATE", "K", "K_SCAN",
    "LARGE_TC", "META_FILE", "MOVING", "NOT_REPRODUCED", "ONSET_LARGE_MAX", "ONSET_LARGE_OK", "ONSET_MIN_RISE",
    "ONSET_SMALL_AMBIG", "ONSET_SMALL_MIN", "PREPARATION_RULE", "REALISTIC_RULE", "REPRODUCED", "RULE1", "RULE2",
    "RULE3", "RULE4", "RULE5", "RULE6", "SIGMA_BIG", "STILL", "VERDICTS", "Comparison", "Judge", "Verdict",
    "adaptive_blocks", "add_seed_rounds", "beyond_blocks", "build_blocks", "claim1", "claim2", "claim3", "claim4",
    "claim5", "claim6", "combine", "constant", "evaluate", "greater", "machine_info", "onset_blocks",
    "onset_min_rise", "onset_threshold", "onsets", "onset_not_earlier", "preparation_blocks", "realistic_blocks", "refine_onsets",
    "render_html", "render_markdown", "reproduce", "study_span", "tiny_specs", "why_undecided", "write_report",
    # 0.2 names (vibrobed.report), until 0.4
    "MOVE_THRESHOLD_D0", "fractions_dataset", "log_crossing", "paper_grid", "settled_blocks", "spearman",
    "stat_of", "stats_along",
]
