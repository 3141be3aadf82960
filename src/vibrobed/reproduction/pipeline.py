"""The ``vibrobed reproduce`` command's core: run the paper's experiments, draw the figures, judge the
claims, write the report.

:func:`reproduce` runs the five experiments of :mod:`vibrobed.study.experiments` (fig1, fig2,
fig3, fig4, walls) into ``out/<name>/``, all sharing one runs directory ``out/runs``
(identical configs run once), optionally adds seeds to the undecided claims
(:mod:`vibrobed.reproduction.adaptive`) and runs the experiments beyond the paper, draws every
figure (:mod:`vibrobed.viz.figures`) and writes ``out/REPORT.md`` and ``out/REPORT.html`` (figures
inline). :func:`write_report` rebuilds the report from the sweeps already in ``out`` (claim 4 needs
the runs of fig2).

Each claim of docs/report.md, "The paper's claims" gets a verdict — reproduced / not reproduced /
ambiguous — from a rule of :mod:`vibrobed.reproduction.claims`, stated in the report, by the
statistics of :mod:`vibrobed.reproduction.rules` (docs/report.md, "Statistics").
"""

from __future__ import annotations

import json
import math
import os
import platform
import sys
import time
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from vibrobed.analysis.sweeps import REFINE, sweep_or_none
from vibrobed.reproduction.beyond import beyond_blocks
from vibrobed.reproduction.claims import evaluate
from vibrobed.reproduction.render import render_html, render_markdown, splice_section
from vibrobed.reproduction.sections import build_blocks, why_undecided
from vibrobed.reproduction.wall_friction import wall_friction_blocks

META_FILE = "reproduce.json"
# report sections that can be rebuilt from their own sweeps alone (refresh_section; `vibrobed reproduce --section`)
SECTIONS = {"models": beyond_blocks, "wall-friction": wall_friction_blocks}
REFRESHABLE = tuple(SECTIONS)


def machine_info() -> dict[str, Any]:
    """Versions (vibrobed, Python, numpy, numba), platform, CPU count and git commit, for the report."""
    import numba

    from vibrobed._version import __version__

    return {
        "vibrobed": __version__, "python": sys.version.split()[0], "numpy": np.__version__, "numba": numba.__version__,
        "platform": platform.platform(), "processor": platform.processor() or platform.machine(),
        "cpu_count": os.cpu_count(), "git_commit": _git_commit(),
    }


def _git_commit() -> str | None:
    import subprocess

    try:
        r = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, timeout=5,
                           cwd=Path(__file__).parent)
    except (OSError, subprocess.SubprocessError):
        return None
    return (r.stdout.strip() or None) if r.returncode == 0 else None


def write_report(out: str | Path, meta: dict[str, Any] | None = None) -> Path:
    """Judge the claims from the sweeps in ``out`` and write ``REPORT.md`` and ``REPORT.html``; returns the .md path."""
    from vibrobed.runner.results import atomic_write_text

    out = Path(out)
    if meta is None:
        p = out / META_FILE
        meta = json.loads(p.read_text()) if p.exists() else {"machine": machine_info()}
    verdicts = evaluate(out)
    markdown = render_markdown(build_blocks(out, verdicts, meta))
    atomic_write_text(out / "REPORT.md", markdown)
    atomic_write_text(out / "REPORT.html", render_html(markdown, out))
    table = {str(v.claim): {"claim": v.text, "verdict": v.verdict, "parts": v.parts} for v in verdicts}
    record = meta.get("settle") or {}  # the adaptive seeds' record
    why = why_undecided(out, record) if record.get("claims") else {}
    for c, st in record.get("claims", {}).items():
        # the adaptive seeds' verdict leads; the fixed-margin rule's verdict on all seeds stays beside it
        table[c] = {"claim": table[c]["claim"], "verdict": st["verdict"], "parts": st["parts"], "seeds": st["seeds"],
                    "decided_at_look": st["look"], "verdict_fixed_margin": table[c]["verdict"]}
        if c in why:
            table[c]["undecided"] = f"not decided within {record['max_seeds']} seeds: " + "; ".join(why[c])
    atomic_write_text(out / "verdicts.json", json.dumps(table, indent=2) + "\n")
    return out / "REPORT.md"


def refresh_section(out: str | Path, name: str) -> Path:
    """Rebuild the report's section ``name`` (one of REFRESHABLE) from its own sweeps in ``out`` and set it into
    ``REPORT.md`` and ``REPORT.html`` in place of the old one; the other sections and their runs are not needed
    (``out/runs`` may lack them) and are left as they are. Returns the .md path."""
    from vibrobed.runner.results import atomic_write_text

    if name not in SECTIONS:
        raise ValueError(f"section {name!r}: only {', '.join(REFRESHABLE)} can be rebuilt alone")
    out = Path(out)
    md_path = out / "REPORT.md"
    if not md_path.exists():
        raise FileNotFoundError(f"{md_path}: no report to set the section into (run vibrobed reproduce first)")
    markdown = splice_section(md_path.read_text(), render_markdown(SECTIONS[name](out)))
    atomic_write_text(md_path, markdown)
    atomic_write_text(out / "REPORT.html", render_html(markdown, out))
    return md_path


def _claim2_after_bisection(out: Path, record: dict) -> None:
    """Claim 2 is judged on its bisected onsets: its rule needs no margin (bootstrap intervals), so the rounds
    leave it to their last look, and its verdict is taken again once the bisection has run."""
    from vibrobed.reproduction.rules import AMBIGUOUS

    st = record.get("claims", {}).get("2")
    if st is None:
        return
    v = evaluate(out)[1]
    st.update(verdict=v.verdict, parts=dict(v.parts),
              note=("on the bisected grid, after the last look" if v.verdict != AMBIGUOUS else
                    f"undecided within {record.get('max_seeds', '?')} seeds, on the bisected grid"))
    ls = record.get("looks") or [st.get("seeds")]
    st["look"] = None if v.verdict == AMBIGUOUS else len(ls)
    st["seeds"] = ls[-1]  # its parts need no margin, so the rounds took their points to the last look
    st["part_looks"] = {p: {"verdict": pv, "look": len(ls), "seeds": ls[-1]} for p, pv in v.parts.items()
                        if pv != AMBIGUOUS}
    from vibrobed.reproduction.adaptive import ROUNDS_FILE
    from vibrobed.runner.results import atomic_write_text

    f = out / ROUNDS_FILE  # the rounds' record on disk says the same
    if f.exists():
        rounds = json.loads(f.read_text())
        rounds.setdefault("claims", {})["2"] = st
        atomic_write_text(f, json.dumps(rounds, indent=2) + "\n")


def tiny_specs(n_grains: int = 20, width: float = 5.0, periods: int = 6, transient: int = 1, seeds=(0, 1, 2)) -> dict:
    """The five experiments shrunk to seconds per run (for tests and smoke checks; NOT the paper's system).

    The α = 2 sweeps share their configs, so in one runs directory most points run once.
    """
    from vibrobed.study.sweep import SweepSpec

    base = dict(n_grains=n_grains, width=width, periods=periods, transient=transient, displacement_periods=min(10, periods))
    a2 = {**base, "alpha": 2.0}
    seeds = tuple(seeds)
    return {
        "fig1": SweepSpec("fig1", base, {"contact_time": [0.222, 0.1], "alpha": [1.0, 2.0, 3.0]}, seeds, figure="fig1"),
        "fig2": SweepSpec("fig2", a2, {"contact_time": [0.222, 0.1, 0.0316]}, seeds, figure="fig2"),
        "fig3": SweepSpec("fig3", a2, {"contact_time": [0.222, 0.1]}, seeds, figure="fig3"),
        "fig4": SweepSpec("fig4", a2, {"contact_time": [0.0316, 0.1, 0.222]}, seeds, figure="fig4"),
        "walls": SweepSpec("walls", a2, {"wall_factor": [20.0, 1.0], "contact_time": [0.222, 0.1]}, seeds, figure="walls"),
        "models": SweepSpec("models", a2, {"contact_time": [0.0316, 0.1, 0.222]}, seeds, figure="models",
                            variants=_tiny_models()),
    }


def _tiny_models() -> dict:
    from vibrobed.study.experiments import MODELS

    return {k: {**v, "dt_fraction": min(v.get("dt_fraction", 50.0), 100.0)} for k, v in MODELS.items()}


def study_span(out: Path, names) -> dict[str, Any]:
    """When the finished runs behind the sweeps ``names`` of ``out`` were computed, whatever the invocations
    (a study resumed after a stop spans several): the first start (a run's end minus its wall time), the last
    end, the wall time between them, and the core-hours (each distinct run once)."""
    from vibrobed.runner.results import SUMMARY_FILE
    from vibrobed.study.sweep import runs_dir_of

    ends, walls = {}, {}
    for name in names:
        ds = sweep_or_none(out, name)
        if ds is None:
            continue
        runs = runs_dir_of(out / name)
        for key, st in zip(ds["run_key"].values.ravel(), ds["status"].values.ravel()):
            f = runs / str(key) / SUMMARY_FILE
            if st == "ok" and f.exists():
                w = json.loads(f.read_text()).get("wall_time_s")
                if isinstance(w, int | float):
                    ends[str(key)], walls[str(key)] = f.stat().st_mtime, float(w)
    if not ends:
        return {"runs": 0}
    start = min(ends[k] - walls[k] for k in ends)
    end = max(ends.values())
    fmt = "%Y-%m-%d %H:%M:%S UTC"
    return {"runs": len(ends), "first_start": time.strftime(fmt, time.gmtime(start)),
            "last_end": time.strftime(fmt, time.gmtime(end)), "wall_s": end - start,
            "core_hours": sum(walls.values()) / 3600.0, "sweeps": list(names)}


def _count_finished(runs: Path) -> int:
    from vibrobed.runner.results import is_finished

    return sum(1 for d in runs.iterdir() if d.is_dir() and is_finished(d)) if runs.exists() else 0


def reproduce(out: str | Path = "docs/paper", quick: bool = False, scheduler: str | None = None,
              workers: int | None = None, *, specs=None, progress: bool = True, mode: str | None = None,
              adaptive_seeds: bool = False, max_seeds: int = 12, beyond: bool | dict = False,
              settle: bool | None = None) -> Path:
    """Run fig1, fig2, fig3, fig4 and walls into ``out/<name>/`` (shared runs in ``out/runs``), plot, report.

    ``specs``: replace the experiments (a dict name → SweepSpec, or a list of SweepSpecs);
    claims are judged from the sweeps named fig1 … walls. Finished runs are reused, so an
    interrupted reproduction resumes. With ``adaptive_seeds``, seeds are then added in rounds to the
    points of undecided claims, up to ``max_seeds``, and the onsets are bisected
    (:mod:`vibrobed.reproduction.adaptive`; docs/report.md, "Settling the claims"); ``settle`` is its
    name of vibrobed 0.2, accepted with a DeprecationWarning until 0.4. With ``beyond``, the experiments beyond the paper (``preparation``,
    ``preparation-onsets``, ``models``; or a dict name → SweepSpec in their place) run too, into
    ``out/<name>/`` on the same runs directory, a sweep with variants one variant at a time.
    Returns the path of ``REPORT.md``.
    """
    from vibrobed.reproduction.realistic import REALISTIC_SWEEP
    from vibrobed.study.experiments import NAMES, REALISTIC_TC, experiment
    from vibrobed.study.sweep import gather, run_configs, write_spec
    from vibrobed.viz.figures import plot_sweep

    if settle is not None:
        warnings.warn("reproduce(settle=...) is deprecated since vibrobed 0.3 and goes in 0.4: "
                      "use reproduce(adaptive_seeds=...)", DeprecationWarning, stacklevel=2)
        adaptive_seeds = adaptive_seeds or settle
    out = Path(out)
    if specs is None:
        specs = {n: experiment(n, quick) for n in NAMES}
        mode = mode or ("quick" if quick else "full")
    elif not isinstance(specs, dict):
        specs = {s.name: s for s in specs}
    mode = mode or "custom"
    configs = [cfg for spec in specs.values() for _, cfg in spec.points()]  # every point checked before anything runs
    out.mkdir(parents=True, exist_ok=True)
    started = time.strftime("%Y-%m-%d %H:%M:%S %Z")
    t0 = time.perf_counter()
    computed = [0]
    failed: list[str] = []

    # every point of every experiment on one executor, so both cores stay busy to the end
    runs = out / "runs"
    computed[0] = run_configs(configs, runs, scheduler=scheduler, workers=workers, progress=progress, desc="reproduce")
    phases = {"first round": time.perf_counter() - t0}
    for name, spec in specs.items():
        write_spec(spec, out / name, runs)
        ds = gather(out / name, spec)
        failed += [f"{name}: {f}" for f in json.loads(ds.attrs.get("failed", "[]"))]
    record = None
    if adaptive_seeds:
        from vibrobed.reproduction.adaptive import add_seed_rounds, refine_onsets

        t1 = time.perf_counter()
        record = add_seed_rounds(out, specs, max_seeds=max_seeds, scheduler=scheduler, workers=workers,
                                 progress=progress)
        computed[0] += record["computed"]
        phases["settle rounds"] = time.perf_counter() - t1
        if "fig1" in specs and "alpha" in specs["fig1"].grid:
            n0 = _count_finished(out / "runs")
            record["bisection"] = {f"{tc:g}": a for tc, a in refine_onsets(
                out, specs["fig1"], scheduler=scheduler, workers=workers, progress=progress).items()}
            computed[0] += _count_finished(out / "runs") - n0
            phases["onset bisection"] = time.perf_counter() - t1 - phases["settle rounds"]
            _claim2_after_bisection(out, record)
            if any(math.isclose(t, REALISTIC_TC) for t in specs["fig1"].grid.get("contact_time", [])):
                from vibrobed.reproduction.realistic import add_realistic_rounds

                t2 = time.perf_counter()
                record["realistic"] = add_realistic_rounds(out, specs["fig1"], scheduler=scheduler, workers=workers,
                                                           progress=progress)
                computed[0] += record["realistic"]["computed"]
                phases["realistic onset"] = time.perf_counter() - t2
    beyond_names = []
    if beyond:
        from vibrobed.study.experiments import BEYOND
        from vibrobed.study.sweep import run_sweep

        n0 = _count_finished(out / "runs")
        chosen = beyond if isinstance(beyond, dict) else {n: experiment(n, quick) for n in BEYOND}
        for name in sorted(chosen, key=lambda n: n == "models"):  # the parts of the adaptive seeds' study first
            spec = chosen[name]
            if spec.variants:  # one variant after another, cheapest first: a stopped study leaves whole variants
                from vibrobed.study.sweep import _cost

                by_variant: dict[str, list] = {}
                for coords, cfg in spec.points():
                    by_variant.setdefault(coords["variant"], []).append(cfg)
                for label, cfgs in sorted(by_variant.items(), key=lambda kv: sum(_cost(c) for c in kv[1])):
                    run_configs(cfgs, runs, scheduler=scheduler, workers=workers, progress=progress,
                                desc=f"{name}: {label}")
            ds = run_sweep(spec, out / name, scheduler=scheduler, workers=workers, progress=progress, runs_dir=runs)
            failed += [f"{name}: {f}" for f in json.loads(ds.attrs.get("failed", "[]"))]
            beyond_names.append(name)
        computed[0] += _count_finished(out / "runs") - n0
        phases["beyond the paper"] = time.perf_counter() - t0 - sum(phases.values())
    for name in [*specs, *beyond_names]:
        plot_sweep(out / name, if_changed=True)  # a sweep that gained no run keeps its figure
    wall = time.perf_counter() - t0
    per_run: dict[str, float] = {}  # runs shared between sweeps count once
    asked: set[str] = set()
    for name in [*specs, *([REFINE, REALISTIC_SWEEP] if adaptive_seeds else []), *beyond_names]:
        ds = sweep_or_none(out, name) if (out / name).exists() else None
        if ds is not None:
            asked |= {str(k) for k, st in zip(ds["run_key"].values.ravel(), ds["status"].values.ravel())
                      if st != "not asked"}
            for key, w in zip(ds["run_key"].values.ravel(), ds["wall_time_s"].values.ravel()):
                if math.isfinite(w):
                    per_run[str(key)] = float(w)
    run_seconds = sum(per_run.values())
    present = [n for n in [*specs, REFINE, REALISTIC_SWEEP, "preparation", "preparation-onsets", "models", "wall-friction",
                           "wall-friction-controls", "wall-friction-event"]
               if (out / n / "sweep.nc").exists()]
    study = {"without models": study_span(out, [n for n in present if n != "models" and not n.startswith("wall-friction")]),
             "all": study_span(out, present)}
    argv = " ".join(sys.argv[1:]) if Path(sys.argv[0]).name == "vibrobed" else ""
    meta = {
        "mode": mode, "wall_time_s": wall, "started": started, "computed": computed[0], "reused": max(0, len(asked) - computed[0]),
        "run_seconds": run_seconds, "phases_s": phases, "study": study, "scheduler": scheduler, "workers": workers, "failed": failed,
        "machine": machine_info(), "command": f"vibrobed {argv}" if argv else "vibrobed.reproduction.reproduce(...)",
    }
    if record is not None:
        meta["settle"] = record
    from vibrobed.runner.results import atomic_write_text

    atomic_write_text(out / META_FILE, json.dumps(meta, indent=2) + "\n")
    return write_report(out, meta)
