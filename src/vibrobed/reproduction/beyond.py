"""The report's sections beyond the paper's claims: the realistic contact time t_c = 0.001 cs, the
sensitivity to the preparation of the bed (docs/model.md, "The protocol of a run"), and the other
contact laws (docs/contact-laws.md). Each is judged by a rule stated before its data, printed with it,
or says "not yet run" until its sweep has finished.
"""

from __future__ import annotations

import math
from pathlib import Path

from vibrobed.analysis.stats import stat_of
from vibrobed.analysis.sweeps import at_contact_time, paper_grid, sweep_or_none, unfinished
from vibrobed.reproduction.claims import SIGMA_BIG, claim2, claim3, claim5, onset_threshold, onsets
from vibrobed.reproduction.realistic import REALISTIC_ALPHA_MIN, REALISTIC_MAX_SEEDS, fig1_onsets, realistic_onset, reference_onset
from vibrobed.reproduction.rules import AMBIGUOUS, NOT_REPRODUCED, REPRODUCED, K, constant, greater, onset_not_earlier
from vibrobed.reproduction.verdict import PAPER_J, ju_text, measure

REALISTIC_RULE = (f"The paper calls t_c ≈ 0.001 cs realistic (steel) and stops at 0.00316 cs; the full Fig. 1 and Fig. 4 "
                  f"sweeps add 0.001 cs, which the claims above leave out (their rules name the paper's grid). Three "
                  f"extrapolations of the paper's conclusions, stated before the runs, on the seed mean of Ĵ²: (i) "
                  f"convection at 0.001 cs is no stronger than at 0.00316 cs (α = 2): Ĵ²(0.00316) − Ĵ²(0.001) > {K:g} "
                  f"s.e. → reproduced; < −{K:g} s.e. → not reproduced; in between, when both lie within {K:g} s.e. of 0 "
                  f"(no mean flow at either t_c, so nothing left to fall) → reproduced, otherwise ambiguous; (ii) σ at "
                  f"0.001 cs exceeds {SIGMA_BIG:g}, by the {K:g}-s.e. rule (claim 5's σ ≫ 1 at the realistic t_c); "
                  f"(iii) the onset at 0.001 cs, by claim 2's onset, is no earlier than at 0.00316 cs: reproduced when "
                  f"its 90 % interval lies wholly at or above that of 0.00316 cs, not reproduced when wholly below, "
                  f"ambiguous when they overlap or neither t_c has an onset in the grid (an onset beyond the grid is an "
                  f"interval open to +∞). The realistic point of (i) and (ii) keeps its first round's 3 seeds (it feeds no "
                  f"claim, so the adaptive rounds give it none); the onset of (iii) gets seeds of its own in rounds of 3, "
                  f"up to {REALISTIC_MAX_SEEDS}, until (iii) is decided, on Fig. 1's row from α = "
                  f"{REALISTIC_ALPHA_MIN:g} up with its bisection's α (the third amendment); the 0.00316 cs side has the "
                  f"seeds its claims were decided with. Fixed margins: read these as a first look.")


def no_stronger(small, real, k: float = K) -> tuple[str, str]:
    """Extrapolation (i): (verdict, evidence) of "Ĵ² at the realistic t_c is no larger than at the paper's smallest"."""
    c = greater(small, real, k)
    near0 = all(abs(s.mean) <= k * s.se for s in (small, real) if math.isfinite(s.se))
    if c.verdict == REPRODUCED:
        return REPRODUCED, c.text()
    if c.diff < -k * c.se:
        return NOT_REPRODUCED, c.text()
    if near0 and math.isfinite(small.se) and math.isfinite(real.se):
        return REPRODUCED, c.text() + "; both within 2 s.e. of 0: no mean flow at either t_c"
    return AMBIGUOUS, c.text()


def realistic_blocks(out: Path) -> list[tuple]:
    """The realistic contact time t_c = 0.001 cs against the paper's smallest, or "not yet run"."""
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
        var = measure(fig4)
        jr, js = stat_of(real4[var].values), stat_of(ref4[var].values)
        pr, ps = stat_of(real4[PAPER_J].values), stat_of(ref4[PAPER_J].values)
        sr = stat_of(real4["sigma"].values)
        v1, t1 = no_stronger(js, jr)
        c2 = greater(sr, constant(SIGMA_BIG), K)
        rows.append([f"(i) convection (α = 2) at {REALISTIC_TC:g} no stronger than at {small:g} cs",
                     f"J_u {ju_text(jr, var)} vs {ju_text(js, var)} (paper's J {pr.text()} vs {ps.text()})", t1,
                     f"**{v1}**"])
        rows.append([f"(ii) σ({REALISTIC_TC:g} cs) > {SIGMA_BIG:g}",
                     f"σ = {sr.text()} (at {small:g} cs: {stat_of(ref4['sigma'].values).text()})", c2.text(),
                     f"**{c2.verdict}**"])
    else:
        rows += [["(i) J(α = 2)", "not yet run", "—", "—"], [f"(ii) σ > {SIGMA_BIG:g}", "not yet run", "—", "—"]]
    if ready(fig1) is not None and "alpha" in fig1.dims:
        table = fig1_onsets(out)
        real = realistic_onset(out) or next((o for t, o in table.items() if math.isclose(t, REALISTIC_TC)), None)
        ref_tc, ref = reference_onset(table) or (None, None)
        if real is None or ref is None or real.n_seeds == 0 or ref.n_seeds == 0:
            rows.append(["(iii) onset α_c", "not yet run", "—", "—"])
        else:
            v = onset_not_earlier(real, ref)
            rows.append([f"(iii) onset α_c: {REALISTIC_TC:g} no earlier than {ref_tc:g} cs",
                         f"{real.text()} ({real.n_seeds} seeds) vs {ref.text()} ({ref.n_seeds} seeds)", "90 % intervals", f"**{v}**"])
    elif fig1 is not None and at_contact_time(fig1, REALISTIC_TC) is None:
        rows.append(["(iii) onset α_c", f"not run: Fig. 1 in this directory has no {REALISTIC_TC:g} cs row", "—", "—"])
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
        rows.append([label, f"**{v3.verdict}**", f"**{v5.verdict}**", str(n),
                     "Ĵ²" if measure(sub) != PAPER_J else "the paper's J (runs of vibrobed 0.2, without block fields)"])
    b.append(("table", ["contact model", "claim 3: J falls with t_c", "claim 5: rise where σ ≈ 1, σ ≫ 1 at small t_c",
                        "seeds per point (least)", "judged on"], rows))
    b.append(("p", "The hard-disk limit t_c → 0 (the event-driven engine) is not a point of this study. With the "
                   "paper's side walls it is not the soft model's limit: their viscous tangential force grows as 1/t_c "
                   "in a lasting contact and holds the soft bed as it rises, which hard disks do not have "
                   "(docs/event-engine.md, \"Where they part, and why\"). With Coulomb walls the soft bed comes to the "
                   "hard disks as t_c falls: with μ = μ_w = 0.5 and rotation, at t_c = 0.0001 cs, it agrees with "
                   "the event engine's rough disks on Ĵ², roll, h_cm, v0 and σ within the seed spread at α = 2 and 3 "
                   "(docs/event-engine.md, \"Rough disks: soft against hard as t_c falls\"). The event engine's "
                   "points at each finite μ_w are in \"Beyond the paper: wall friction against contact time\" below."))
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
    fig1 = paper_grid(sweep_or_none(out, "fig1"))  # claim 2's threshold, the same for every preparation
    rise = onset_threshold(fig1 if fig1 is not None else grid)[1] if (fig1 is not None or grid is not None) else None

    def same(ds):  # Fig. 1's threshold where the sweep has the same measure (a sweep of J only: its own)
        return rise if fig1 is not None and measure(ds) == measure(fig1) else None

    def claim2_fixed(ds):
        return claim2(ds, threshold=same(ds))

    for claim, fn, src in ((2, claim2_fixed, grid), (3, claim3, at2), (5, claim5, at2)):
        vs = {lab: (fn(sub(src, lab)).verdict if sub(src, lab) is not None else None) for lab in labels}
        ref = vs[labels[0]]
        cells = [f"**{v}**" if v else "not yet run" for v in vs.values()]
        ran = [v for v in vs.values() if v]
        change = ("not yet run" if ref is None or len(ran) < 2 else
                  "yes" if any(v and v != ref for v in vs.values()) else "no")
        rows.append([str(claim), *cells, change])
    if grid is not None:
        for lab in labels:
            s_ = sub(grid, lab)
            if s_ is None:
                onset_rows.append([lab, "not yet run"])
                continue
            t = onsets(s_, same(s_))
            onset_rows.append([lab, "; ".join(f"{tc:g}: {o.text()}" for tc, o in t.items())])
    b.append(("table", ["claim", *labels, "verdict changes?"], rows))
    if any(ds is not None and measure(ds) == PAPER_J for ds in (at2, grid)):
        b.append(("p", "**Judged on the paper's J.** These sweeps' runs are vibrobed 0.2's, which stored no block "
                       "fields, so they have no Ĵ²; their rules use the paper's J, claim 2's onset its baseline rule "
                       "(baseline + 0.05 × the largest mean J). Compare the preparations with each other, not with "
                       "the verdicts above."))
    b.append(("table", ["preparation", "onset α_c [90 % interval] per t_c (cs)"],
              onset_rows or [[lab, "not yet run"] for lab in labels]))
    b.append(("p", "The onsets here use claim 2's threshold (from the tapped bed's Fig. 1) for every preparation, on "
                   "Fig. 1's grid without bisection and with 3 seeds: compare the preparations with each other. Where "
                   "Ĵ²(α) has a kink inside a grid interval the interpolated onset is biased; the bisected onsets above "
                   "(tapped bed) remove that bias. With 3 seeds claim 2's bootstrap intervals are wide, so its verdicts "
                   "here are mostly ambiguous."))
    for name, cap in (("preparation", "J and σ versus t_c at α = 2 per preparation."),
                      ("preparation-onsets", "Onsets α_c(t_c) per preparation, with 90 % bootstrap intervals.")):
        fig = out / name / ("models.png" if name == "preparation" else "onsets.png")
        if fig.exists():
            b.append(("img", f"{name}/{fig.name}", cap))
    return b




def ramp_blocks(out: Path) -> list[tuple]:
    """Onset hysteresis (`vibrobed ramp`, docs/cli/ramp.md), from ``out/ramp`` where it was run; else nothing."""
    import json

    files = sorted((out / "ramp").glob("hysteresis_tc_*.json"), key=lambda p: -float(p.stem.split("_")[-1])) \
        if (out / "ramp").is_dir() else []
    if not files:
        return []

    def iv(h, key):
        if h.get(key) is None:
            return "none"
        lo, hi = h[f"{key}_90"]
        return f"{h[key]:.3g} [{lo:.3g}, {hi:.3g}]"

    rows = []
    for f in files:
        h = json.loads(f.read_text())
        r = h.get("roll", {})
        rows.append([f.stem.split("_")[-1], str(h.get("seeds", "?")), iv(h, "onset_up"), iv(h, "onset_down"),
                     iv(r, "onset_up"), iv(r, "onset_down"), "yes" if h.get("hysteretic") or r.get("hysteretic") else "no"])
    b: list[tuple] = [
        ("h2", "Beyond the paper: onset hysteresis"),
        ("p", "**Rule** (docs/cli/ramp.md, stated before the runs). At fixed A0, α steps up from 0.8 to 2.4 and back in "
              "steps of 0.1, 20 periods per step, the bed carried from step to step; J_u and the roll amplitude R are "
              "measured per step. The up and down onsets are the first crossings of the seed-mean J_u (and R) through "
              "their thresholds, with 90 % bootstrap intervals over seeds; the onset is hysteretic (subcritical) when "
              "the two intervals are disjoint. These ramps were run by `vibrobed ramp --tc 0.141,0.1,0.00316 "
              "--alpha-min 0.8 --alpha-max 2.4 --step 0.1 --seeds 0-7` (seeds 0–3 at 0.00316 cs), not by `vibrobed "
              "reproduce`; their summaries are in `ramp/`."),
        ("table", ["t_c [cs]", "seeds", "onset up (J_u)", "onset down (J_u)", "onset up (R)", "onset down (R)",
                   "hysteretic"], rows)]
    if (out / "ramp" / "ramp.png").exists():
        b.append(("img", "ramp/ramp.png", "J_u and R per step as α rises (up) and falls (down), mean ± s.e. over "
                                          "seeds."))
    return b


def fields_blocks(out: Path) -> list[tuple]:
    """The phase-resolved fields of one run (`vibrobed run --fields`), from ``out/fields`` where it was run."""
    d = out / "fields"
    if not (d / "fields.png").exists():
        return []
    what = ""
    if (d / "result.nc").exists():
        from vibrobed.runner.results import Result

        cfg = Result.load(d).config
        what = (f"α = {cfg.alpha:g}, t_c = {cfg.contact_time:g} cs, seed {cfg.seed}, {cfg.periods} periods after "
                f"{cfg.transient}; `vibrobed run --fields --alpha {cfg.alpha:g} --tc {cfg.contact_time:g} --seed "
                f"{cfg.seed} --periods {cfg.periods} --transient {cfg.transient} --out fields`")
    return [("h2", "Beyond the paper: phase-resolved fields"),
            ("p", f"One run with `--fields` ({what}; docs/model.md, \"Observables\"): at 20 phases of the period, "
                  "the packing fraction, the granular temperature and the mean velocity, coarse-grained with a "
                  "Gaussian of width d0/2 mirrored at the walls and averaged over the measured periods. It shows where "
                  "in the cycle the bed detaches, dilates and convects."),
            ("img", "fields/fields.png", "Packing fraction and granular temperature against height and phase, with "
                                         "the mean flow's arrows.")]
