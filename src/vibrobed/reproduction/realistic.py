"""The realistic onset's own seeds: extrapolation (iii) of the report's section on the realistic contact time
(docs/report.md, "A third amendment: seeds for the realistic onset").

The adaptive rounds (:mod:`vibrobed.reproduction.adaptive`) give the realistic t_c = 0.001 cs no seeds, since it
feeds no claim. Its onset, compared with the paper's smallest t_c in extrapolation (iii), then rests on the first
round's 3 seeds, and its 90 % interval is too wide to decide. :func:`add_realistic_rounds` gives that onset seeds
of its own, in rounds of 3 up to :data:`REALISTIC_MAX_SEEDS`, until the verdict of (iii) is decided:

* the sweep :data:`REALISTIC_SWEEP` is Fig. 1's realistic row from α = :data:`REALISTIC_ALPHA_MIN` up, with the
  α that the onset bisection of this directory ran at that t_c (``fig1-refine``), fixed before the new seeds;
* below α = 1.5 no bed of Fig. 1 moves at t_c ≤ 0.00316 cs (the bed does not leave the bottom before α = 1,
  and Ĵ² is within 0.003 of 0 up to 1.5 in every seed), so the onset, the first crossing of the rise threshold,
  lies above it; those points cost two thirds of the row's machine time;
* the onset and its interval come from that sweep alone (:func:`realistic_onset`), by claim 2's rule and
  threshold, and are compared by :func:`vibrobed.reproduction.rules.onset_not_earlier` as before;
* the runs go to the shared ``runs`` directory (the first round's runs are Fig. 1's own), so a stopped study
  resumes and reaches the same rounds.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

REALISTIC_SWEEP = "fig1-realistic"
REALISTIC_ALPHA_MIN = 1.5
REALISTIC_MAX_SEEDS = 9  # a run at 0.001 cs costs about 4 of 0.00316 cs: the rounds stop at 9 seeds
REALISTIC_FILE = "realistic.json"  # the record of the rounds


def realistic_alphas(out: Path, fig1_spec) -> list[float]:
    """The α of the realistic sweep: Fig. 1's grid from :data:`REALISTIC_ALPHA_MIN` up, and the bisection's α at
    the realistic t_c in ``out/fig1-refine`` (where it ran)."""
    from vibrobed.analysis.sweeps import REFINE, at_contact_time, sweep_or_none
    from vibrobed.study.experiments import REALISTIC_TC

    alphas = {float(a) for a in fig1_spec.grid["alpha"] if a >= REALISTIC_ALPHA_MIN}
    ref = sweep_or_none(out, REFINE)
    row = at_contact_time(ref, REALISTIC_TC) if ref is not None and "contact_time" in ref.dims else None
    if row is not None:
        done = (row["status"] == "ok").any("seed")
        alphas |= {float(a) for a, d in zip(row["alpha"].values, done.values) if d and a >= REALISTIC_ALPHA_MIN}
    return sorted(alphas)


def realistic_spec(fig1_spec, alphas: list[float], n_seeds: int):
    """The sweep :data:`REALISTIC_SWEEP`: Fig. 1's settings at the realistic t_c, at ``alphas``, seeds 0 … n − 1
    (the first 3 are Fig. 1's own runs at those points)."""
    from vibrobed.study.experiments import REALISTIC_TC
    from vibrobed.study.sweep import SweepSpec

    return SweepSpec(REALISTIC_SWEEP, fig1_spec.base, {"contact_time": [REALISTIC_TC], "alpha": list(alphas)},
                     seeds=tuple(range(n_seeds)), figure="")


def realistic_onset(out: str | Path):
    """(the realistic onset from :data:`REALISTIC_SWEEP`, its seed count), or None where that sweep has not run
    to its end: claim 2's onset (:func:`vibrobed.reproduction.claims.onsets`) with its threshold of Fig. 1's
    paper grid."""
    from vibrobed.analysis.sweeps import at_contact_time, paper_grid, sweep_or_none, unfinished
    from vibrobed.reproduction.claims import onset_threshold, onsets
    from vibrobed.study.experiments import REALISTIC_TC

    out = Path(out)
    ds, fig1 = sweep_or_none(out, REALISTIC_SWEEP), sweep_or_none(out, "fig1")
    if ds is None or fig1 is None or unfinished(ds):
        return None
    table = onsets(ds, onset_threshold(paper_grid(fig1))[1])
    o = next((v for t, v in table.items() if math.isclose(t, REALISTIC_TC)), None)
    return None if o is None or at_contact_time(ds, REALISTIC_TC) is None else o


def fig1_onsets(out: str | Path) -> dict | None:
    """Claim 2's onsets {t_c: onset} of Fig. 1 with its bisection, with the threshold of Fig. 1's paper grid, or
    None where Fig. 1 has not been gathered with its α grid."""
    from vibrobed.analysis.sweeps import merged_fig1, paper_grid, sweep_or_none
    from vibrobed.reproduction.claims import onset_threshold, onsets

    fig1 = sweep_or_none(out, "fig1")
    if fig1 is None or "alpha" not in fig1.dims:
        return None
    return onsets(merged_fig1(out), onset_threshold(paper_grid(fig1))[1])


def reference_onset(table: dict | None):
    """(t_c, onset) of the paper's smallest t_c in a table of :func:`fig1_onsets`, as extrapolation (iii)
    compares; None without one."""
    from vibrobed.study.experiments import REALISTIC_TC

    others = [t for t in table or {} if not math.isclose(t, REALISTIC_TC)]
    return (min(others), table[min(others)]) if others else None


def add_realistic_rounds(out: str | Path, fig1_spec, *, max_seeds: int = REALISTIC_MAX_SEEDS, scheduler=None,
                         workers=None, progress: bool = True) -> dict:
    """Seeds for the realistic onset in rounds of 3 (3, 6, … up to ``max_seeds``) until extrapolation (iii) is
    decided; returns the record of the rounds (also written to ``out/realistic.json``). Needs Fig. 1 with its
    realistic row and the onset bisection already run."""
    from vibrobed.analysis.sequential import looks
    from vibrobed.reproduction.rules import AMBIGUOUS, onset_not_earlier
    from vibrobed.runner.results import atomic_write_text
    from vibrobed.study.sweep import gather, run_configs, write_spec

    out = Path(out)
    alphas = realistic_alphas(out, fig1_spec)
    ref = reference_onset(fig1_onsets(out))
    if ref is None:
        raise ValueError(f"{out}: the realistic onset's rounds need Fig. 1 (with its bisection) gathered first")
    ref_tc, ref_onset = ref
    rounds, computed = [], 0
    for n in looks(max_seeds):
        spec = realistic_spec(fig1_spec, alphas, n)
        computed += run_configs([cfg for _, cfg in spec.points()], out / "runs", scheduler=scheduler,
                                workers=workers, progress=progress, desc=f"realistic onset ({n} seeds)")
        write_spec(spec, out / REALISTIC_SWEEP, out / "runs")
        gather(out / REALISTIC_SWEEP, spec)
        real = realistic_onset(out)
        verdict = AMBIGUOUS if real is None else onset_not_earlier(real, ref_onset)
        rounds.append({"seeds": n, "onset": None if real is None else real.text(), "verdict": verdict})
        if verdict != AMBIGUOUS:
            break
    record = {"alpha": alphas, "reference": {"contact_time": ref_tc, "onset": ref_onset.text()},
              "max_seeds": max_seeds, "rounds": rounds, "verdict": rounds[-1]["verdict"], "computed": computed}
    atomic_write_text(out / REALISTIC_FILE, json.dumps(record, indent=2) + "\n")
    return record
