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


def shared_beds(ds) -> tuple[int, int]:
    """(runs that started from a bed prepared by a run with other side walls, finished runs) in a sweep over
    ``wall_friction``. Runs at one (variant, t_c, seed) whose rest heights h_cm0 are bit-identical across μ_w
    shared one prepared bed (the preparation key left μ_w out until it was fixed); one of each group made it."""
    import numpy as np

    if "h_cm0" not in ds or "wall_friction" not in ds.dims:
        return 0, 0
    h = ds["h_cm0"].where(ds["status"] == "ok").transpose(..., "wall_friction").values
    flat = h.reshape(-1, h.shape[-1])
    n_ok = int(np.isfinite(flat).sum())
    shared = sum(int(np.isfinite(row).sum()) - len(np.unique(row[np.isfinite(row)])) for row in flat)
    return shared, n_ok


def shared_beds_text(name: str, ds) -> str | None:
    """The section's caveat for a sweep whose runs shared beds across μ_w (None: none did)."""
    k, n = shared_beds(ds)
    if not k:
        return None
    return (f"**Caveat ({name}).** {k} of {n} runs started from a bed that a run with other side walls had prepared: "
            f"the preparation's key left out μ_w, so all μ_w at one (pair model, t_c, seed) shared the first one's bed "
            f"(found and fixed after these runs; a run repeated alone prepares its own). Their walls act from the first "
            f"shaken period, their rest state is another μ_w's. To replace them, remove their run directories "
            f"(`run_key` in `{name}/sweep.nc`) and run `vibrobed reproduce --beyond` again.")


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


EVENT_VALUES = (("J2_u", "Ĵ²"), ("sigma", "σ"), ("v0", "v0 [mm/cs]"), ("h_cm", "h_cm [mm]"))


def _pair_text(hard, soft) -> str:
    """``hard / soft (z)`` for two :class:`~vibrobed.analysis.stats.Stat` (z of their difference)."""
    if soft.n == 0:
        return f"{hard.text()} / not yet run"
    se = math.hypot(hard.se, soft.se)
    z = (hard.mean - soft.mean) / se if math.isfinite(se) and se > 0 else math.nan
    return f"{hard.text()} / {soft.text()} ({z:+.1f})" if math.isfinite(z) else f"{hard.text()} / {soft.text()}"


def _near(ds, dim: str, value: float):
    """``ds`` at the coordinate of ``dim`` equal to ``value`` within rounding, or None (also for ``ds`` None)."""
    if ds is None:
        return None
    hits = [v for v in ds[dim].values.tolist() if math.isclose(v, value)]
    return ds.sel({dim: hits[0]}) if hits else None


def _compare_row(var: str, mu: float, one, base) -> list[str]:
    """[variant, μ_w, finished seeds, then per EVENT_VALUES "one / base (z)"] for one point against another
    (``base`` None: "not yet run")."""
    from vibrobed.analysis.stats import stat_of

    ok = one["status"] == "ok"
    row = [var, _mu_text(mu), str(int(ok.sum()))]
    for key, _ in EVENT_VALUES:
        if key not in one:  # a sweep without the observable
            row.append("—")
            continue
        a = stat_of(one[key].where(ok).values)
        b = (stat_of(base[key].where(base["status"] == "ok").values) if base is not None and key in base
             else stat_of([]))
        row.append(_pair_text(a, b))
    return row


def event_rows(event, soft, tc: float) -> list[list[str]]:
    """Per pair model and finite μ_w: the event engine's point (sweep ``wall-friction-event``) against the soft
    bed at t_c = ``tc`` (sweep ``wall-friction``, or ``None``): mean ± s.e. over seeds of each, and z."""
    rows = []
    for var in event["variant"].values.tolist():
        soft_tc = (_near(soft.sel(variant=var), "contact_time", tc)
                   if soft is not None and var in soft["variant"].values.tolist() else None)
        for mu in event["wall_friction"].values.tolist():
            rows.append(_compare_row(var, mu, event.sel(variant=var, wall_friction=mu), _near(soft_tc, "wall_friction", mu)))
    return rows


def control_rows(ctl, soft, tc: float) -> list[list[str]]:
    """Per control and μ_w at t_c = ``tc``: the control's bed against the paper's box with viscous pairs (sweep
    ``wall-friction``) at the same μ_w: mean ± s.e. over seeds of each, and z of their difference."""
    c_tc = _near(ctl, "contact_time", tc)
    if c_tc is None:
        return []
    s_tc = (_near(soft.sel(variant="viscous pairs"), "contact_time", tc)
            if soft is not None and "viscous pairs" in soft["variant"].values.tolist() else None)
    return [_compare_row(var, mu, c_tc.sel(variant=var, wall_friction=mu), _near(s_tc, "wall_friction", mu))
            for var in c_tc["variant"].values.tolist() for mu in c_tc["wall_friction"].values.tolist()]


def control_blocks(ctl, soft) -> list[tuple]:
    """The controls at the realistic t_c, beside the paper's box (shown, not judged)."""
    from vibrobed.study.experiments import REALISTIC_TC

    rows = control_rows(ctl, soft, REALISTIC_TC)
    if not rows:
        return []
    head = (f"**The controls at t_c = {REALISTIC_TC:g} cs** (shown, not judged: the rule looks at the t_c of Fig. 4). "
            f"Each cell is control / the paper's box with viscous pairs at the same μ_w, mean ± s.e. over seeds, and z "
            f"of their difference.")
    cols = ["control", "side walls' μ_w", "seeds", *[name + ": control / paper's box (z)" for _, name in EVENT_VALUES]]
    return [("p", head), ("table", cols, rows)]


def event_blocks(out: Path, soft) -> list[tuple]:
    """The hard-disk counterparts of the section's beds at each finite μ_w, beside the soft bed at the same t_c."""
    from vibrobed.study.experiments import REALISTIC_TC

    event = sweep_or_none(out, "wall-friction-event")
    if event is None or "wall_friction" not in event.dims:
        return [("p", "The hard-disk counterparts (`wall-friction-event`) are not yet run.")]
    pending = unfinished(event)
    head = (f"**The hard-disk counterparts.** The event engine with the same walls (rough disks without the resting "
            f"rule, which holds grains that μ = 0.5 cannot), at t_c = {REALISTIC_TC:g} cs, α = 2, beside the soft "
            f"bed there: each cell is event / soft, mean ± s.e. over seeds, and z of their difference."
            + (f" Not finished: {pending}." if pending else ""))
    cols = ["pair model", "side walls' μ_w", "event seeds", *[name + ": event / soft (z)" for _, name in EVENT_VALUES]]
    return [("p", head), ("table", cols, event_rows(event, soft, REALISTIC_TC))]


def wall_friction_blocks(out: Path) -> list[tuple]:
    """The section, or its rule and "not yet run" until the sweep ``out/wall-friction`` has finished."""
    b: list[tuple] = [("h2", "Beyond the paper: wall friction against contact time"),
                      ("p", "**Rule.** " + WALL_FRICTION_RULE)]
    ds = sweep_or_none(out, "wall-friction")
    if ds is None or "wall_friction" not in ds.dims:
        b.append(("p", "Not yet run (`vibrobed reproduce --beyond` runs it; about 8 core-hours)."))
        return b
    for name, sweep in (("wall-friction", ds), ("wall-friction-controls", sweep_or_none(out, "wall-friction-controls")),
                        ("wall-friction-event", sweep_or_none(out, "wall-friction-event"))):
        caveat = None if sweep is None else shared_beds_text(name, sweep)
        if caveat:
            b.append(("p", caveat))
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
                a, a0 = answer(*pair), answer(*base)
                b.append(("p", f"Control {var}: {a} at μ_w = {JUDGED_MU:g}, the same answer as the box of the paper."
                          if a == a0 else
                          f"Control {var}: {a} at μ_w = {JUDGED_MU:g} (claim 3 {pair[0]}, claim 5 {pair[1]}), where "
                          f"the box of the paper gives {a0}: the control changes the answer."))
        b += control_blocks(ctl, ds)
    b += event_blocks(out, ds)
    if (out / "wall-friction" / "wall_friction.png").exists():
        b.append(("img", "wall-friction/wall_friction.png", "J_u (the seed mean of Ĵ², signed square root) and σ "
                                                             "against t_c and the side walls' μ_w, at α = 2."))
    return b
