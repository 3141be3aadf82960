"""Subcommands ``vibrobed sweep``, ``vibrobed plot`` and ``vibrobed reproduce``.

* ``vibrobed sweep WHAT --out DIR [--quick] [--scheduler ADDRESS|local] [--workers N]``:
  WHAT is an experiment name (fig1, fig2, fig3, fig4, walls) or a TOML grid file.
  Exit code 0 when every point finished, 1 when some point failed.
* ``vibrobed plot DIR``: draw the figure that fits the sweep in DIR.
* ``vibrobed reproduce [--out DIR] [--quick] [--scheduler ...] [--workers N]``: every
  experiment, every figure, and REPORT.md / REPORT.html with a verdict per claim.

Imports of numpy, xarray and matplotlib stay inside the functions (a fast ``--help``).
"""

from __future__ import annotations

import sys
from pathlib import Path


def _workers(text: str) -> int:
    from vibrobed.cli.errors import UsageError

    try:
        n = int(text)
    except ValueError:
        raise UsageError(f"--workers: expected a positive integer, got {text!r}") from None
    if n < 1:
        raise UsageError(f"--workers: expected a positive integer, got {n}")
    return n


def _add_executor_args(p) -> None:
    p.add_argument("--scheduler", metavar="ADDRESS|local", default=None,
                   help="run on a Dask scheduler at ADDRESS, or 'local' for a Dask LocalCluster (default: a process pool)")
    p.add_argument("--workers", metavar="N", type=str, default=None, help="number of worker processes (default: all CPUs)")


def spec_for(what: str, quick: bool = False):
    """The sweep spec named by WHAT: an experiment name or a TOML grid file."""
    from vibrobed.cli.errors import UsageError
    from vibrobed.study.experiments import BEYOND, NAMES, experiment
    from vibrobed.study.sweep import read_grid_file

    if what in NAMES + BEYOND:
        return experiment(what, quick)
    p = Path(what)
    if p.suffix == ".toml" or p.exists():
        if not p.is_file():
            raise UsageError(f"sweep: no such grid file: {p}")
        if quick:
            raise UsageError("sweep: --quick applies to the named experiments only, not to a grid file")
        return read_grid_file(p)
    return experiment(what, quick)  # raises ConfigError naming the known experiments


def cmd_sweep(args) -> int:
    from vibrobed.study.sweep import run_sweep

    workers = _workers(args.workers) if args.workers is not None else None
    spec = spec_for(args.what, args.quick)
    out = Path(args.out)
    points = list(spec.points())  # every point is checked (ranges, periods, step budget) before the first run
    print(f"sweep {spec.name!r}: {len(points)} runs ({' × '.join(f'{len(spec.axis(d))} {d}' for d in spec.dims[:-1])} × "
          f"{len(spec.seeds)} seeds) into {out}; {_budget_line([cfg for _, cfg in points])}", file=sys.stderr)
    ds = run_sweep(spec, out, scheduler=args.scheduler, workers=workers, progress=not args.quiet)
    status = [x for x in ds["status"].values.ravel().tolist() if x != "not asked"]
    ok = status.count("ok")
    print(f"wrote {out / 'sweep.nc'} and {out / 'sweep.csv'} ({ok} of {len(status)} runs finished)")
    print(f"cost: {ds.attrs['core_hours']:.3g} core-hours over {ds.attrs['runs_timed']} runs, "
          f"{100 * ds.attrs['preparation_share']:.0f} % of it in preparation (settling and taps)")
    if args.plot:
        from vibrobed.viz.figures import plot_sweep

        for p in plot_sweep(out):
            print(f"wrote {p}")
    import json

    failed = json.loads(ds.attrs.get("failed", "[]"))
    if failed:
        print(f"{len(failed)} point(s) failed:")
        for f in failed:
            print(f"  {f}")
    missing = status.count("missing")
    if missing:
        print(f"{missing} point(s) missing (not finished)")
    return 0 if ok == len(status) else 1


def _budget_line(configs) -> str:
    """Steps and estimated CPU time of the distinct runs (finished ones included)."""
    from vibrobed.config import duration_text, step_budget

    budgets = [step_budget(c) for c in {c.key(): c for c in configs}.values()]
    steps = sum(b["total"] for b in budgets)
    seconds = sum(b["seconds"] for b in budgets)
    return f"up to {steps:.3g} steps, about {duration_text(seconds)} of CPU time (rough estimate)"


def cmd_plot(args) -> int:
    from vibrobed.cli.errors import UsageError
    from vibrobed.study.sweep import SWEEP_FILE
    from vibrobed.viz.figures import plot_sweep

    d = Path(args.dir)
    if not (d / SWEEP_FILE).exists():
        raise UsageError(f"plot: {d} holds no sweep ({SWEEP_FILE} missing)")
    if not (d / "sweep.nc").exists():
        raise UsageError(f"plot: {d} holds no gathered results (sweep.nc missing; run the sweep first)")
    for p in plot_sweep(d):
        print(f"wrote {p}")
    return 0


def _int_or_text(text: str):
    try:
        n = int(text)
    except ValueError:
        return text
    return n if n >= 3 else text


def cmd_reproduce(args) -> int:
    import json

    from vibrobed.cli.errors import UsageError
    from vibrobed.reproduction.pipeline import reproduce

    workers = _workers(args.workers) if args.workers is not None else None
    out = Path(args.out)
    if args.section is not None:
        from vibrobed.reproduction.pipeline import REFRESHABLE, refresh_section

        if args.section not in REFRESHABLE:
            raise UsageError(f"--section: one of {', '.join(REFRESHABLE)} (got {args.section!r})")
        try:
            report = refresh_section(out, args.section)
        except (FileNotFoundError, ValueError) as exc:
            raise UsageError(f"--section: {exc}") from None
        print(f"rebuilt the section {args.section!r} of {report} and {report.with_suffix('.html')} from its sweeps")
        return 0
    mode = "quick" if args.quick else "full"
    print(f"reproducing the paper ({mode} parameters) into {out}", file=sys.stderr)
    if args.max_seeds is not None and (isinstance(args.max_seeds, str) or not args.settle):
        raise UsageError(f"--max-seeds: takes a whole number of seeds >= 3, with --settle (got {args.max_seeds!r})")
    report = reproduce(out, quick=args.quick, scheduler=args.scheduler, workers=workers, progress=not args.quiet,
                       adaptive_seeds=args.settle, max_seeds=args.max_seeds or 12, beyond=args.beyond)
    print(f"wrote {report} and {report.with_suffix('.html')}")
    verdicts = json.loads((out / "verdicts.json").read_text())
    for k, v in verdicts.items():
        print(f"  claim {k}: {v['verdict']}")
    meta = json.loads((out / "reproduce.json").read_text())
    if meta.get("failed"):
        print(f"{len(meta['failed'])} point(s) failed; see {report}")
        return 1
    return 0


def add_parsers(sub) -> None:
    """Add ``sweep``, ``plot`` and ``reproduce`` to the ``vibrobed`` parser."""
    s = sub.add_parser("sweep", help="run a grid of configs × seeds (an experiment name or a TOML grid file)")
    s.add_argument("what", metavar="WHAT", help="fig1, fig2, fig3, fig4, walls, or a grid file FILE.toml")
    s.add_argument("--out", required=True, metavar="DIR", help="sweep directory (sweep.json, sweep.nc, sweep.csv, runs/)")
    s.add_argument("--quick", action="store_true", help="the coarse smoke-test version of a named experiment")
    _add_executor_args(s)
    s.add_argument("--plot", action="store_true", help="draw the sweep's figure when done")
    s.add_argument("--quiet", action="store_true", help="no progress bar")
    s.set_defaults(func=cmd_sweep)

    p = sub.add_parser("plot", help="draw the figure of a sweep directory (DIR/<figure>.png and .pdf)")
    p.add_argument("dir", metavar="DIR")
    p.set_defaults(func=cmd_plot)

    r = sub.add_parser("reproduce", help="run every experiment of the paper, draw the figures, write REPORT.md/.html")
    r.add_argument("--out", default="docs/paper", metavar="DIR", help="output directory (default: docs/paper)")
    r.add_argument("--quick", action="store_true", help="coarse smoke-test versions of the experiments")
    _add_executor_args(r)
    r.add_argument("--quiet", action="store_true", help="no progress bars")
    r.add_argument("--settle", action="store_true",
                   help="add seeds in rounds of 3 to the sweeps of undecided claims (group-sequential design)")
    r.add_argument("--max-seeds", type=_int_or_text, default=None, help="with --settle: at most this many seeds (12)")
    r.add_argument("--beyond", action="store_true",
                   help="also run the experiments beyond the paper (preparation, preparation-onsets, models)")
    r.add_argument("--section", default=None, metavar="NAME",
                   help="only rebuild the report's section NAME (models, wall-friction) from its sweeps in DIR; no runs")
    r.set_defaults(func=cmd_reproduce)
