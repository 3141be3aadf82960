"""Adaptive seeds: seeds added in rounds until every claim is decided (docs/report.md, "Settling the claims").

``vibrobed reproduce --settle [--max-seeds K]`` (``reproduce(adaptive_seeds=True)``,
:func:`add_seed_rounds`). After the first round (3 seeds at every point) each claim's parts are judged with the margins of the group-sequential design of
:mod:`vibrobed.analysis.sequential` for look 1. A part that is decided (reproduced or not reproduced)
keeps that verdict; before the last look a part is decided only where the look's margin
established it (:func:`established`); a claim is decided when all its parts are, or when one is decided "not
reproduced". The undecided parts get 3 more seeds at exactly the points that feed them
(:func:`feeds`: a part named for one t_c is fed by that t_c's points, any other part by every
point of its sweep on the paper's grid), and are judged again at the next look, up to K
seeds. The realistic t_c = 0.001 cs is not on the paper's grid, so it feeds no claim and gets
no seeds here. The runs of every round go to the shared ``runs`` directory, so a killed
study loses only the runs in flight and resumes: the rounds are recomputed from the same
runs and reach the same decisions.

:func:`refine_onsets` then bisects the α grid of Fig. 1 near each onset (the sweep
``fig1-refine``), with the seeds each t_c's row has finished at every α.
"""

from __future__ import annotations

import dataclasses
import json
import math
import re
import warnings
from pathlib import Path

from vibrobed.analysis.sequential import DEFAULT_MAX_SEEDS, describe, look_margins, looks
from vibrobed.analysis.sweeps import REFINE, merged_fig1, paper_grid
from vibrobed.reproduction.claims import evaluate, onset_threshold, onsets
from vibrobed.reproduction.rules import AMBIGUOUS, K_SCAN, NOT_REPRODUCED, Judge, K, combine

CLAIM_SWEEPS = {1: ("fig1",), 2: ("fig1",), 3: ("fig4",), 4: ("fig2",), 5: ("fig4",), 6: ("walls",)}
ROUNDS_FILE = "settle.json"  # the record of the rounds (its 0.2 name kept: committed studies hold it)
SETTLE_FILE = ROUNDS_FILE  # vibrobed 0.2's name of ROUNDS_FILE; goes in 0.4
REFINE_LEVELS = 2  # bisections per onset: the grid interval that holds α_c shrinks fourfold
_TC = re.compile(r"t_c = ([0-9.]+(?:e-?[0-9]+)?)")


def feeds(part: str, coords: dict) -> bool:
    """Whether the grid point ``coords`` feeds the claim part named ``part``: a part named for one t_c
    ("large t_c = 0.141", "t_c = 0.222: lower half convects") is fed by that t_c's points, any other part
    (a trend over the sweep) by all; the realistic t_c feeds none (the claims leave it out)."""
    from vibrobed.study.experiments import REALISTIC_TC

    tc = coords.get("contact_time")
    if tc is not None and math.isclose(tc, REALISTIC_TC):
        return False
    m = _TC.search(part)
    return m is None or tc is None or math.isclose(tc, float(m.group(1)), rel_tol=1e-6)


def add_seeds(spec, points: list[dict], target: int):
    """``spec`` with the seeds at ``points`` raised to ``target`` (new seeds: the next unused integers)."""
    from vibrobed.study.sweep import point_label

    extra = {k: list(v) for k, v in spec.extra_seeds.items()}
    for p in points:
        have = spec.seeds_at(p)
        nxt = max(have) + 1
        new = list(range(nxt, nxt + max(0, target - len(have))))
        if new:
            extra[point_label(p)] = [*extra.get(point_label(p), []), *new]
    return dataclasses.replace(spec, extra_seeds=extra)


def established(verdict: str, at_last_margin: str | None, without_margin: str | None) -> bool:
    """Whether a part's verdict at a look before the last may stand (:func:`vibrobed.analysis.sequential.describe`):
    the look's margin must have established it, so the last look's narrower margins give the same verdict
    and infinite margins (every comparison ambiguous) do not: a verdict that needs no margin (a wrong sign,
    a rank correlation, an onset pushed beyond a threshold by a wide margin) waits for the last look."""
    return verdict == at_last_margin and without_margin != verdict


def _key(k) -> str:
    return f"{k[0]:g} (threshold)" if isinstance(k, tuple) else f"{k:g}"


def _seed_counts(out: Path, names) -> tuple[dict, dict]:
    from vibrobed.study.sweep import load_sweep, point_label

    per_point, span = {}, {}
    for name in names:
        ds = load_sweep(out / name)
        ok = (ds["status"] == "ok").sum("seed")
        dims = [d for d in ok.dims]
        flat = ok.stack(point=dims) if dims else ok.expand_dims("point")
        counts = [int(v) for v in flat.values.ravel()]
        labels = [point_label({d: v if isinstance(v, str) else float(v) for d, v in zip(dims, p)}) if dims else "all"
                  for p in (flat["point"].values if dims else ["all"])]
        per_point[name] = dict(zip(labels, counts))
        span[name] = (min(counts), max(counts))
    return per_point, span


def add_seed_rounds(out: str | Path, specs: dict, *, max_seeds: int = DEFAULT_MAX_SEEDS, scheduler=None,
                    workers=None, progress: bool = True) -> dict:
    """Run the rounds (the first round's runs may already exist) and return their record (written to
    ``out/settle.json`` with every point's seed count).

    ``specs`` is updated in place with the seeds the rounds added (``extra_seeds``)."""
    from vibrobed.study.sweep import gather, run_configs, write_spec

    out = Path(out)
    ls = looks(max_seeds)
    for name, spec in specs.items():
        if len(spec.seeds) != ls[0]:
            raise ValueError(f"adaptive seeds: sweep {name!r} starts with {len(spec.seeds)} seeds, the design with "
                             f"{ls[0]}")
    runs = out / "runs"
    parts: dict[int, dict[str, dict]] = {}  # claim -> part -> {"verdict", "look", "seeds"} once decided
    claims: dict[int, dict] = {}
    rounds = []
    computed = 0
    last_look = len(ls) - 1
    judge_last = Judge.sequential(look_margins((K, K_SCAN), ls, last_look))
    judge_none = Judge.sequential({k: math.inf for k in (K, K_SCAN, (K, "threshold"), (K_SCAN, "threshold"))})
    for i, n in enumerate(ls):
        if i > 0:
            configs = [cfg for spec in specs.values() for _, cfg in spec.points()]
            computed += run_configs(configs, runs, scheduler=scheduler, workers=workers, progress=progress,
                                    desc=f"adaptive seeds, look {i + 1} ({n} seeds)")
        for name, spec in specs.items():
            write_spec(spec, out / name, runs)
            gather(out / name, spec)
        m = look_margins((K, K_SCAN), ls, i)
        verdicts = evaluate(out, Judge.sequential(m))
        at_last = {v.claim: v.parts for v in evaluate(out, judge_last)} if i < last_look else {}
        no_margin = {v.claim: v.parts for v in evaluate(out, judge_none)} if i < last_look else {}
        now, still_open = {}, {}
        for v in verdicts:
            now[v.claim] = v.verdict
            if v.claim in claims:
                continue
            got = parts.setdefault(v.claim, {})
            for part, pv in v.parts.items():
                if part in got or pv == AMBIGUOUS:  # intermediate is decided, as reproduced is
                    continue
                if i < last_look and not established(pv, at_last[v.claim].get(part), no_margin[v.claim].get(part)):
                    continue
                got[part] = {"verdict": pv, "look": i + 1, "seeds": n}
            current = {p: got[p]["verdict"] if p in got else AMBIGUOUS for p in v.parts}
            verdict = combine(current.values())
            if verdict != AMBIGUOUS and (verdict == NOT_REPRODUCED or all(p in got for p in v.parts)):
                claims[v.claim] = {"verdict": verdict, "parts": current, "look": i + 1, "seeds": n,
                                   "note": f"at look {i + 1} ({n} seeds at the points of its last part)"}
            else:
                still_open[v.claim] = [p for p in v.parts if p not in got]
        rounds.append({"look": i + 1, "seeds": n, "margins": {_key(k): c for k, c in m.items()}, "verdicts": now,
                       "open_parts": {str(c): ps for c, ps in still_open.items()}})
        if not still_open or i == len(ls) - 1:
            break
        for c, open_parts in still_open.items():
            for name in CLAIM_SWEEPS[c]:
                if name in specs:
                    pts = [p for p in specs[name].grid_points() if any(feeds(part, p) for part in open_parts)]
                    specs[name] = add_seeds(specs[name], pts, ls[i + 1])
    last = rounds[-1]
    for c in CLAIM_SWEEPS:
        if c not in claims:
            got = parts.get(c, {})
            open_parts = last["open_parts"].get(str(c), [])
            claims[c] = {"verdict": AMBIGUOUS, "parts": {**{p: d["verdict"] for p, d in got.items()},
                                                         **{p: AMBIGUOUS for p in open_parts}}, "look": None,
                         "seeds": ls[-1] if len(rounds) == len(ls) else last["seeds"],
                         "note": f"undecided within {ls[-1]} seeds (still ambiguous at look {last['look']}: "
                                 f"{', '.join(open_parts) or 'no data'})"}
    for c, d in claims.items():
        d["part_looks"] = {p: g for p, g in parts.get(c, {}).items()}
    per_point, span = _seed_counts(out, [n for n in specs if (out / n / "sweep.nc").exists()])
    record = {"design": describe(max_seeds), "max_seeds": max_seeds, "looks": list(ls), "rounds": rounds,
              "claims": {str(c): claims[c] for c in sorted(claims)}, "seeds_per_point": span, "computed": computed}
    from vibrobed.runner.results import atomic_write_text

    atomic_write_text(out / ROUNDS_FILE, json.dumps({**record, "per_point": per_point}, indent=2) + "\n")
    return record


def settle(out: str | Path, specs: dict, **kw) -> dict:
    """vibrobed 0.2's name of :func:`add_seed_rounds` (it collides with settling a bed); goes in 0.4."""
    warnings.warn("vibrobed.reproduction.adaptive.settle is deprecated since vibrobed 0.3 and goes in 0.4: "
                  "use add_seed_rounds", DeprecationWarning, stacklevel=2)
    return add_seed_rounds(out, specs, **kw)


def refine_onsets(out: str | Path, fig1_spec, *, levels: int = REFINE_LEVELS, scheduler=None, workers=None,
                  progress: bool = True) -> dict:
    """Bisect the α grid of Fig. 1 near each onset, ``levels`` times, into the sweep ``fig1-refine``.

    Each level: α_c(t_c) from the merged data (:mod:`vibrobed.analysis.onsets`, the report's rule), and one
    new α per t_c at the midpoint of the interval that holds it, run with the seeds that t_c's
    row has finished at every α of Fig. 1 (the bootstrap resamples seeds in pairs across α).
    Returns {t_c: [the bisection α]}."""
    import numpy as np

    from vibrobed.analysis.onsets import bisection_alpha
    from vibrobed.study.sweep import SweepSpec, gather, load_sweep, point_label, run_configs, write_spec

    out = Path(out)
    runs = out / "runs"
    if (out / REFINE).exists():  # an earlier call's points are not this call's levels
        import shutil

        shutil.rmtree(out / REFINE)
    added: dict[float, list[float]] = {}
    extra: dict[str, list[int]] = {}
    fig1 = load_sweep(out / "fig1")
    rise = onset_threshold(paper_grid(fig1))[1]  # claim 2's, as in the report
    for level in range(levels):
        ds = fig1 if level == 0 else merged_fig1(out)  # this call's points only: a rerun bisects the same way
        table = onsets(ds, rise)
        new = {}
        for tc, o in table.items():
            row = ds["J"].sel(contact_time=tc).dropna("alpha", how="all")
            a = bisection_alpha(row["alpha"].values.tolist(), o)
            if a is None:
                continue
            base_row = ds["J"].sel(contact_time=tc, alpha=fig1_spec.grid["alpha"])
            seeds = [int(s) for s in base_row["seed"].values if np.isfinite(base_row.sel(seed=s).values).all()]
            if len(seeds) >= 2:
                new[tc] = (round(float(a), 6), seeds)
        if not new:
            break
        for tc, (a, seeds) in new.items():
            added.setdefault(tc, []).append(a)
            extra[point_label({"contact_time": tc, "alpha": a})] = seeds
        grid = {"contact_time": sorted(added, reverse=True), "alpha": sorted({a for v in added.values() for a in v})}
        spec = SweepSpec(REFINE, fig1_spec.base, grid, seeds=(), figure="", extra_seeds=extra)
        run_configs([cfg for _, cfg in spec.points()], runs, scheduler=scheduler, workers=workers, progress=progress,
                    desc="onsets, bisection")
        write_spec(spec, out / REFINE, runs)
        gather(out / REFINE, spec)
    return added
