"""The report's sections beyond the paper's claims: the realistic contact time t_c = 0.001 cs, the
sensitivity to the preparation of the bed (docs/model.md, "The protocol of a run"), and the other
contact laws (docs/contact-laws.md). Each is judged by a rule stated before its data, printed with it,
or says "not yet run" until its sweep has finished.
"""

from __future__ import annotations

import math
from pathlib import Path

from vibrobed.analysis.stats import stat_of
from vibrobed.analysis.sweeps import at_contact_time, merged_fig1, paper_grid, sweep_or_none, unfinished
from vibrobed.reproduction.claims import SIGMA_BIG, claim2, claim3, claim5, onset_min_rise
from vibrobed.reproduction.rules import K, constant, greater, onset_not_earlier

REALISTIC_RULE = (f"The paper calls t_c ≈ 0.001 cs realistic (steel) and stops at 0.00316 cs; the full Fig. 1 and Fig. 4 "
                  f"sweeps add 0.001 cs, which the claims above leave out (their rules name the paper's grid). Three "
                  f"extrapolations of the paper's conclusions, stated before the runs: (i) J(α = 2) at 0.001 cs lies "
                  f"below J at 0.00316 cs, by the {K:g}-s.e. rule (claim 3 goes on); (ii) σ at 0.001 cs exceeds "
                  f"{SIGMA_BIG:g}, by the {K:g}-s.e. rule (claim 5's σ ≫ 1 at the realistic t_c); (iii) the onset "
                  f"at 0.001 cs is no earlier than at 0.00316 cs: reproduced when the 90 % interval of α_c(0.001) "
                  f"lies wholly at or above that of α_c(0.00316), not reproduced when wholly below, ambiguous when "
                  f"they overlap or neither t_c has an onset in the grid (an onset beyond the grid is an interval "
                  f"open to +∞). The realistic point keeps its first round's 3 seeds (it feeds no claim, so the "
                  f"settle rounds give it none); the 0.00316 cs side has the seeds its claims settled with. Fixed "
                  f"margins, not settled: read these as the first look.")


def realistic_blocks(out: Path) -> list[tuple]:
    """The realistic contact time t_c = 0.001 cs against the paper's smallest, or "not yet run"."""
    from vibrobed.analysis.onsets import onset_table
    from vibrobed.study.experiments import REALISTIC_TC

    b: list[tuple] = [("h2", f"The realistic contact time, t_c = {REALISTIC_TC:g} cs"), ("p", "**Rule.** " + REALISTIC_RULE)]
    fig4, fig1 = sweep_or_none(out, "fig4"), sweep_or_none(out, "fig1")
    rows = []

    def ready(ds):
        if ds is None or "contact_time" not in ds.dims or ds.sizes["contact_time"] < 2:
            return None
        one = at_contact_time(ds, REALISTIC_TC)
        return None if one is None or unfinished(one) or not (one["status"] == "ok").any() else one

    real4 = ready(fig4)
    if real4 is not None:
        small = min(t for t in fig4["contact_time"].values.tolist() if not math.isclose(t, REALISTIC_TC))
        ref4 = fig4.sel(contact_time=small)
        jr, js = stat_of(real4["J"].values), stat_of(ref4["J"].values)
        sr = stat_of(real4["sigma"].values)
        c1, c2 = greater(js, jr, K), greater(sr, constant(SIGMA_BIG), K)
        rows.append([f"(i) J(α = 2): {REALISTIC_TC:g} below {small:g} cs", f"{jr.text()} vs {js.text()}", c1.text(),
                     f"**{c1.verdict}**"])
        rows.append([f"(ii) σ({REALISTIC_TC:g} cs) > {SIGMA_BIG:g}",
                     f"σ = {sr.text()} (at {small:g} cs: {stat_of(ref4['sigma'].values).text()})", c2.text(),
                     f"**{c2.verdict}**"])
    else:
        rows += [["(i) J(α = 2)", "not yet run", "—", "—"], [f"(ii) σ > {SIGMA_BIG:g}", "not yet run", "—", "—"]]
    if ready(fig1) is not None and "alpha" in fig1.dims:
        merged = merged_fig1(out)
        table = onset_table(merged, onset_min_rise(paper_grid(fig1))[1])
        real = next((o for t, o in table.items() if math.isclose(t, REALISTIC_TC)), None)
        others = [t for t in table if not math.isclose(t, REALISTIC_TC)]
        ref_tc = min(others) if others else None
        ref = table[ref_tc] if ref_tc is not None else None
        if real is None or ref is None or real.n_seeds == 0 or ref.n_seeds == 0:
            rows.append(["(iii) onset α_c", "not yet run", "—", "—"])
        else:
            v = onset_not_earlier(real, ref)
            rows.append([f"(iii) onset α_c: {REALISTIC_TC:g} no earlier than {ref_tc:g} cs",
                         f"{real.text()} vs {ref.text()}", "90 % intervals", f"**{v}**"])
    else:
        rows.append(["(iii) onset α_c", "not yet run", "—", "—"])
    b.append(("table", ["extrapolation", "values (mean ± s.e.; α_c [90 % interval])", "margin", "verdict"], rows))
    b.append(("p", "Fig. 1 and Fig. 4 above show the point (the leftmost t_c of Fig. 4; its own curve in Fig. 1)."))
    return b


BEYOND_RULE = ("Each contact model of the experiment `models` (α = 2, the t_c of Fig. 4 and the realistic 0.001 cs) is "
               "judged by the rules of claims 3 and 5 exactly as stated above for the paper's model, fixed before its "
               "data: does J still fall with t_c, and does its rise still coincide with σ dropping below about 1?")


def beyond_blocks(out: Path) -> list[tuple]:
    """"Beyond the paper": the verdicts of claims 3 and 5 per contact model (docs/contact-laws.md), or "not yet run"."""
    from vibrobed.study.experiments import MODELS

    b: list[tuple] = [("h2", "Beyond the paper: other contact laws"), ("p", "**Rule.** " + BEYOND_RULE)]
    ds = sweep_or_none(out, "models")
    rows = []
    for label in MODELS:
        if ds is None or "variant" not in ds.dims or label not in ds["variant"].values.tolist():
            rows.append([label, "not yet run", "not yet run", "—"])
            continue
        sub = ds.sel(variant=label)
        pending = unfinished(sub)
        if pending:
            rows.append([label, f"not yet run ({pending})", f"not yet run ({pending})", "—"])
            continue
        v3, v5 = claim3(sub), claim5(sub)
        n = int((sub["status"] == "ok").sum("seed").min())
        rows.append([label, f"**{v3.verdict}**", f"**{v5.verdict}**", str(n)])
    b.append(("table", ["contact model", "claim 3: J falls with t_c", "claim 5: rise where σ ≈ 1, σ ≫ 1 at small t_c",
                        "seeds per point (least)"], rows))
    b.append(("p", "The hard-disk limit t_c → 0 (the event-driven engine): not yet run. The engine runs "
                   "(`--engine event`) and agrees with the soft engine on J at four of six points with t_c ≤ 0.01 cs, "
                   "but not on h_cm, v0 and σ: the paper's side walls hold the soft bed as it rises (their viscous "
                   "tangential force grows as 1/t_c in a lasting contact, which hard disks do not have). Without the "
                   "walls' tangential dashpot h_cm, v0 and σ close in as t_c falls and agree at t_c = 0.001 cs, "
                   "except v0 at α = 2 (4 % high) (docs/event-engine.md). With the paper's walls the event engine "
                   "is not the soft model's limit, so it is not a point of this study."))
    if ds is not None and (out / "models" / "models.png").exists():
        b.append(("img", "models/models.png", "J and σ versus t_c at α = 2 for the five contact models "
                                              "(mean ± s.e. over seeds; single seeds faint)."))
    return b


PREPARATION_RULE = ("The rest state is a choice (docs/model.md, \"The protocol of a run\"; docs/report.md, \"Settling "
                    "the claims\"). The experiments `preparation` (α = 2, the t_c of Fig. 4) "
                    "and `preparation-onsets` (the grid of Fig. 1) repeat the claims' data for a tapped bed (the "
                    "default), a poured one (no taps) and a slightly polydisperse one (w = 0.05); each is judged by the "
                    "rules of claims 2, 3 and 5 as stated above, and a verdict *changes* when it differs from the "
                    "tapped bed's. Claims 1, 4 and 6 are not covered by these experiments.")


def preparation_blocks(out: Path) -> list[tuple]:
    """Preparation sensitivity: claims 2, 3, 5 and α_c per preparation, or "not yet run"."""
    from vibrobed.analysis.onsets import onset_table
    from vibrobed.study.experiments import PREPARATIONS

    b: list[tuple] = [("h2", "Preparation sensitivity"), ("p", "**Rule.** " + PREPARATION_RULE)]
    at2, grid = sweep_or_none(out, "preparation"), sweep_or_none(out, "preparation-onsets")
    labels = list(PREPARATIONS)

    def sub(ds, label):
        if ds is None or "variant" not in ds.dims or label not in ds["variant"].values.tolist():
            return None
        one = ds.sel(variant=label)
        return None if unfinished(one) else one

    rows, onset_rows = [], []
    for claim, fn, src in ((2, claim2, grid), (3, claim3, at2), (5, claim5, at2)):
        vs = {lab: (fn(sub(src, lab)).verdict if sub(src, lab) is not None else None) for lab in labels}
        ref = vs[labels[0]]
        cells = [f"**{v}**" if v else "not yet run" for v in vs.values()]
        ran = [v for v in vs.values() if v]
        change = ("not yet run" if ref is None or len(ran) < 2 else
                  "yes" if any(v and v != ref for v in vs.values()) else "no")
        rows.append([str(claim), *cells, change])
    if grid is not None:
        fig1 = paper_grid(sweep_or_none(out, "fig1"))  # claim 2's minimum rise, the same for every preparation
        rise = onset_min_rise(fig1 if fig1 is not None else grid)[1]
        for lab in labels:
            s_ = sub(grid, lab)
            if s_ is None:
                onset_rows.append([lab, "not yet run"])
                continue
            t = onset_table(s_, rise)
            onset_rows.append([lab, "; ".join(f"{tc:g}: {o.text()}" for tc, o in t.items())])
    b.append(("table", ["claim", *labels, "verdict changes?"], rows))
    b.append(("table", ["preparation", "onset α_c [90 % interval] per t_c (cs)"],
              onset_rows or [[lab, "not yet run"] for lab in labels]))
    b.append(("p", "The onsets here use claim 2's minimum rise for every preparation, on Fig. 1's grid without "
                   "bisection and with 3 seeds: compare the preparations with each other. Where J(α) has a kink "
                   "inside a grid interval the interpolated onset is biased low; the bisected onsets above (tapped "
                   "bed) remove that bias."))
    for name, cap in (("preparation", "J and σ versus t_c at α = 2 per preparation."),
                      ("preparation-onsets", "Onsets α_c(t_c) per preparation, with 90 % bootstrap intervals.")):
        fig = out / name / ("models.png" if name == "preparation" else "onsets.png")
        if fig.exists():
            b.append(("img", f"{name}/{fig.name}", cap))
    return b


