"""The report's section on wall friction against contact time (docs/report.md, "Wall friction").

The paper's t_c scan moves two causes together: the detachment of the bed (σ) and side walls whose viscous
tangential force, 20 D_t v_t with D_t ∝ 1/t_c and no Coulomb bound, clamps harder as t_c falls. The
experiment ``wall-friction`` repeats Fig. 4 with Coulomb side walls (``wall_friction``) and answers, by the
rules of claims 3 and 5 at μ_w = 0.5, whether convection still dies as t_c falls and whether its fall still
coincides with σ ≫ 1. Until its sweep has finished the section says "not yet run".
"""

from __future__ import annotations

import math
from pathlib import Path

from vibrobed.analysis.sweeps import sweep_or_none, unfinished
from vibrobed.reproduction.claims import claim3
from vibrobed.reproduction.detachment import claim5
from vibrobed.reproduction.rules import NOT_REPRODUCED, REPRODUCED

JUDGED_MU = 0.5  # the physical wall of the question (μ_w ≈ 0.5 for glass or steel on glass)
WALL_FRICTION_RULE = (
    "The paper's t_c scan also scales the side walls' friction: their tangential dashpot 20 D_t grows as 1/t_c and "
    "has no Coulomb bound (at a slip of 0.1 mm/cs it pulls with 1.5 m0 g at t_c = 0.141 cs and 211 m0 g at 0.001 cs). "
    "The experiment `wall-friction` (α = 2, the t_c of Fig. 4 and 0.001 cs, 3 seeds) repeats Fig. 4 with side walls "
    "of Coulomb friction μ_w = 0, 0.1, 0.3, 0.5 and 1 and with the paper's wall (∞), for the paper's viscous pairs and "
    "for pairs of friction μ = 0.5 with rotation (dt = t_c/200); the bottom follows the pairs. The question, \"with "
    f"walls of physical friction, does convection still die as t_c falls, and does its fall still coincide with "
    f"σ ≫ 1?\", is answered at μ_w = {JUDGED_MU:g} by the rules of claims 3 and 5 as stated above, on the t_c of "
    f"Fig. 4: convection dies when claim 3's rule gives reproduced, its fall coincides with σ ≫ 1 when claim 5's "
    f"does. For each pair model the answer is yes when both are reproduced, no when either is not reproduced, and "
    f"open otherwise. The verdicts at the other μ_w are shown beside it, not judged. The controls "
    f"(`wall-friction-controls`, viscous pairs, μ_w = {JUDGED_MU:g} and ∞): a box 13 (1 + 10⁻⁴) d0 wide, which breaks "
    f"the commensurability of the rows with the box, and 5 % polydispersity, which frustrates the crystal; a control "
    f"changes the answer when its verdicts differ. Written before the runs.")


def _mu_text(mu: float) -> str:
    return "∞ (the paper's wall)" if math.isinf(mu) else f"{mu:g}"


def _paper_tcs(ds):
    from vibrobed.study.experiments import FIG4_CONTACT_TIMES

    keep = [t for t in ds["contact_time"].values.tolist() if any(math.isclose(t, f) for f in FIG4_CONTACT_TIMES)]
    return ds.sel(contact_time=keep)


def answer(v3: str, v5: str) -> str:
    """The section's answer from the verdicts of claims 3 and 5 at μ_w = 0.5."""
    if v3 == REPRODUCED and v5 == REPRODUCED:
        return "yes"
    return "no" if NOT_REPRODUCED in (v3, v5) else "open"


def verdict_rows(ds) -> tuple[list[list[str]], dict[str, tuple[str, str]]]:
    """Per variant and μ_w: claim 3's and claim 5's verdicts on the t_c of Fig. 4; and per variant the judged pair."""
    rows, judged = [], {}
    variants = ds["variant"].values.tolist() if "variant" in ds.dims else [None]
    for var in variants:
        sub = ds if var is None else ds.sel(variant=var)
        for mu in sub["wall_friction"].values.tolist():
            one = _paper_tcs(sub.sel(wall_friction=mu))
            pending = unfinished(one)
            if pending:
                rows.append([var or "", _mu_text(mu), f"not yet run ({pending})", "—", "—"])
                continue
            v3, v5 = claim3(one).verdict, claim5(one).verdict
            n = int((one["status"] == "ok").sum("seed").min())
            is_judged = math.isclose(mu, JUDGED_MU)
            if is_judged:
                judged[var or ""] = (v3, v5)
            mark = " (judged)" if is_judged else ""
            rows.append([var or "", _mu_text(mu) + mark, f"**{v3}**" if is_judged else v3,
                         f"**{v5}**" if is_judged else v5, str(n)])
    return rows, judged


def wall_friction_blocks(out: Path) -> list[tuple]:
    """The section, or its rule and "not yet run" until the sweep ``out/wall-friction`` has finished."""
    b: list[tuple] = [("h2", "Beyond the paper: wall friction against contact time"),
                      ("p", "**Rule.** " + WALL_FRICTION_RULE)]
    ds = sweep_or_none(out, "wall-friction")
    if ds is None or "wall_friction" not in ds.dims:
        b.append(("p", "Not yet run (`vibrobed reproduce --beyond` runs it; about 8 core-hours)."))
        return b
    rows, judged = verdict_rows(ds)
    b.append(("table", ["pair model", "side walls' μ_w", "claim 3: convection falls with t_c",
                        "claim 5: its rise where σ ≈ 1, σ ≫ 1 at small t_c", "seeds per point (least)"], rows))
    for var, (v3, v5) in judged.items():
        b.append(("p", f"**Answer ({var or 'all runs'}): {answer(v3, v5)}.** With side walls of μ_w = {JUDGED_MU:g}, "
                       f"claim 3's rule gives {v3} and claim 5's {v5}."))
    ctl = sweep_or_none(out, "wall-friction-controls")
    if ctl is not None and "wall_friction" in ctl.dims:
        crow, cj = verdict_rows(ctl)
        b.append(("table", ["control", "side walls' μ_w", "claim 3", "claim 5", "seeds per point (least)"], crow))
        base = judged.get(next(iter(judged), ""), None)
        for var, pair in cj.items():
            if base is not None:
                same = "the same answer" if answer(*pair) == answer(*base) else "a different answer"
                b.append(("p", f"Control {var}: {answer(*pair)} at μ_w = {JUDGED_MU:g}, {same} as the box of the paper."))
    b.append(("p", "The hard-disk counterpart (the event engine with Coulomb disks and walls) is not built yet, so no "
                   "event point stands beside these."))
    if (out / "wall-friction" / "wall_friction.png").exists():
        b.append(("img", "wall-friction/wall_friction.png", "J_u (the seed mean of Ĵ², signed square root) and σ "
                                                             "against t_c and the side walls' μ_w, at α = 2."))
    return b
