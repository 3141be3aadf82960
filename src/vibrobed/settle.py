"""The settled reproduction: seeds added in rounds until every claim is decided (SPEC §13).

``vibrobed reproduce --settle [--max-seeds K]``. After the first round (3 seeds at every
point) each claim is judged with the margins of the group-sequential design of
:mod:`vibrobed.sequential` for look 1; a decided claim (reproduced or not reproduced)
stops there. The sweeps that feed an undecided claim get 3 more seeds at every point (the
whole sweep: claims 1–5 use trends over all its points), and the claims still open are
judged again at the next look, up to K seeds. The runs of every round go to the shared
``runs`` directory, so a killed settle loses only the runs in flight and resumes.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

from .sequential import DEFAULT_MAX_SEEDS, ROUND, boundary, describe, looks

CLAIM_SWEEPS = {1: ("fig1",), 2: ("fig1",), 3: ("fig4",), 4: ("fig2",), 5: ("fig4",), 6: ("walls",)}
SETTLE_FILE = "settle.json"


def _seed_counts(out: Path, names) -> tuple[dict, dict]:
    from .sweep import load_sweep

    per_point, span = {}, {}
    for name in names:
        ds = load_sweep(out / name)
        ok = (ds["status"] == "ok").sum("seed")
        dims = [d for d in ok.dims]
        flat = ok.stack(point=dims) if dims else ok.expand_dims("point")
        counts = [int(v) for v in flat.values.ravel()]
        labels = [str(dict(zip(dims, p))) if dims else "all" for p in (flat["point"].values if dims else ["all"])]
        per_point[name] = dict(zip(labels, counts))
        span[name] = (min(counts), max(counts))
    return per_point, span


def settle(out: str | Path, specs: dict, *, max_seeds: int = DEFAULT_MAX_SEEDS, scheduler=None, workers=None,
           progress: bool = True) -> dict:
    """Run the rounds (the first round's runs may already exist) and return the settle record."""
    from .report import AMBIGUOUS, K_SCAN, K, evaluate, margins
    from .sweep import gather, run_configs, write_spec

    out = Path(out)
    ls = looks(max_seeds)
    specs = dict(specs)
    for name, spec in specs.items():
        if len(spec.seeds) != ls[0]:
            raise ValueError(f"settle: sweep {name!r} starts with {len(spec.seeds)} seeds, the design with {ls[0]}")
    runs = out / "runs"
    decided: dict[int, dict] = {}
    rounds = []
    computed = 0
    for i, n in enumerate(ls):
        if i > 0:
            configs = [cfg for spec in specs.values() for _, cfg in spec.points()]
            computed += run_configs(configs, runs, scheduler=scheduler, workers=workers, progress=progress,
                                    desc=f"settle, look {i + 1} ({n} seeds)")
        for name, spec in specs.items():
            write_spec(spec, out / name, runs)
            gather(out / name, spec)
        m = {K: boundary(K, ls)[i], K_SCAN: boundary(K_SCAN, ls)[i]}
        with margins(m):
            verdicts = evaluate(out)
        now = {}
        for v in verdicts:
            now[v.claim] = v.verdict
            if v.claim not in decided and v.verdict != AMBIGUOUS:
                decided[v.claim] = {"verdict": v.verdict, "parts": v.parts, "look": i + 1,
                                    "seeds": len(specs[CLAIM_SWEEPS[v.claim][0]].seeds),
                                    "note": f"at look {i + 1} ({n} seeds)"}
        rounds.append({"look": i + 1, "seeds": n, "margins": {str(k): c for k, c in m.items()}, "verdicts": now})
        open_claims = [c for c in CLAIM_SWEEPS if c not in decided]
        if not open_claims or i == len(ls) - 1:
            break
        for name in sorted({s for c in open_claims for s in CLAIM_SWEEPS[c]}):
            if name in specs:
                sp = specs[name]
                nxt = max(sp.seeds) + 1
                specs[name] = dataclasses.replace(sp, seeds=tuple(sp.seeds) + tuple(range(nxt, nxt + ROUND)))
    last = rounds[-1]
    for c in CLAIM_SWEEPS:
        if c not in decided:
            name = CLAIM_SWEEPS[c][0]
            decided[c] = {"verdict": AMBIGUOUS, "parts": {}, "look": None,
                          "seeds": len(specs[name].seeds) if name in specs else 0,
                          "note": f"undecided within {ls[-1]} seeds (still ambiguous at look {last['look']})"}
    per_point, span = _seed_counts(out, [n for n in specs if (out / n / "sweep.nc").exists()])
    record = {"design": describe(max_seeds), "max_seeds": max_seeds, "looks": list(ls), "rounds": rounds,
              "claims": {str(c): decided[c] for c in sorted(decided)}, "seeds_per_point": span,
              "computed": computed}
    from .results import atomic_write_text

    atomic_write_text(out / SETTLE_FILE, json.dumps({**record, "per_point": per_point}, indent=2) + "\n")
    return record
