"""``vibrobed ramp``: α up and then down through the onset at fixed A0, per contact time and seed (thin:
parse, call the study, print and draw).

    vibrobed ramp --tc 0.141,0.1,0.00316 --alpha-min 0.8 --alpha-max 2.4 --step 0.1 --seeds 0-7 --out ramps/

writes, per t_c, ``DIR/tc_<t_c>/`` (``seed_<s>.nc`` per seed, ``ramp.nc`` gathered, ``hysteresis.json``),
and ``DIR/ramp.png``/``.pdf`` with every loop.
"""

from __future__ import annotations

import json
from pathlib import Path

from vibrobed.cli.errors import UsageError


def _numbers(flag: str, text: str) -> list[float]:
    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise UsageError(f"{flag}: expected numbers separated by commas, got {text!r}") from None
    if not values or not all(v > 0 for v in values):
        raise UsageError(f"{flag}: expected positive numbers, got {text!r}")
    return values


def _seeds(text: str) -> list[int]:
    try:
        if "-" in text and "," not in text:
            a, b = (int(v) for v in text.split("-"))
            seeds = list(range(a, b + 1))
        else:
            seeds = [int(v) for v in text.split(",")]
    except ValueError:
        raise UsageError(f"--seeds: expected A-B or a comma-separated list of seeds, got {text!r}") from None
    if not seeds or min(seeds) < 0:
        raise UsageError(f"--seeds: expected seeds >= 0, got {text!r}")
    return seeds


def cmd_ramp(args) -> int:
    from vibrobed.analysis.hysteresis import hysteresis
    from vibrobed.cli.sweep import _workers
    from vibrobed.config import ConfigError
    from vibrobed.files import atomic_write_text
    from vibrobed.study.ramp import ramp_alphas, run_ramp
    from vibrobed.viz.common import save
    from vibrobed.viz.ramp import plot_ramp

    tcs = _numbers("--tc", args.tcs)
    seeds = _seeds(args.seeds)
    workers = _workers(args.workers) if args.workers is not None else None
    if not (isinstance(args.periods_per_step, int) and args.periods_per_step >= 2):
        raise UsageError(f"--periods-per-step: expected an integer >= 2, got {args.periods_per_step!r}")
    try:
        alphas, branch = ramp_alphas(args.alpha_min, args.alpha_max, args.step)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    base = args.build_config(args)  # the run command's flags and --config, as main reads them
    configs = {}
    for tc in tcs:  # every point is checked before the first run
        for a in (alphas.min(), alphas.max()):
            try:
                configs[tc] = base.replace(contact_time=tc, alpha=float(a))
            except ConfigError as exc:
                raise UsageError(f"t_c = {tc:g} cs, alpha = {a:g}: {exc}") from None
        configs[tc] = base.replace(contact_time=tc, alpha=float(alphas[0]))
    out = Path(args.out)
    ramps = {}
    for tc in tcs:
        d = out / f"tc_{tc:g}"
        ds = run_ramp(configs[tc], alphas, branch, seeds, d, periods_per_step=args.periods_per_step,
                      scheduler=args.scheduler, workers=workers, progress=not args.quiet)
        hy = hysteresis(ds)
        atomic_write_text(d / "hysteresis.json", json.dumps(hy, indent=2) + "\n")
        ramps[tc] = (ds, hy)
        up, down = hy["onset_up"], hy["onset_down"]
        print(f"t_c = {tc:g} cs ({hy['seeds']} seeds): onset up {_fmt(up)} [{_iv(hy['onset_up_90'])}], "
              f"down {_fmt(down)} [{_iv(hy['onset_down_90'])}] (J_u threshold {hy['threshold_J_u']:.3g}); {hy['verdict']}")
        r = hy["roll"]
        print(f"  from the roll amplitude R: up {_fmt(r['onset_up'])} [{_iv(r['onset_up_90'])}], down "
              f"{_fmt(r['onset_down'])} [{_iv(r['onset_down_90'])}] (R threshold {r['threshold']:.3g}); {r['verdict']}")
    for p in save(plot_ramp(ramps), out / "ramp"):
        print(f"wrote {p}")
    return 0


def _fmt(v) -> str:
    return "none" if v is None else f"{v:.3g}"


def _iv(iv) -> str:
    return ", ".join("inf" if v == float("inf") else f"{v:.3g}" for v in iv)


def add_parsers(sub, number, run_flags, build_config) -> None:
    r = sub.add_parser("ramp", help="alpha up and then down through the onset at fixed A0: the hysteresis loop")
    r.add_argument("--tc", dest="tcs", default="0.141,0.1,0.00316", help="contact times [cs], comma-separated "
                   "(default: 0.141,0.1,0.00316)")
    r.add_argument("--alpha-min", type=float, default=0.8, help="first alpha of the ramp (default 0.8)")
    r.add_argument("--alpha-max", type=float, default=2.4, help="turning point of the ramp (default 2.4)")
    r.add_argument("--step", type=float, default=0.1, help="step in alpha (default 0.1)")
    r.add_argument("--periods-per-step", type=int, default=20, help="periods measured at each alpha (default 20)")
    r.add_argument("--seeds", default="0-7", help="seeds: A-B or a comma-separated list (default 0-7)")
    r.add_argument("--out", required=True, metavar="DIR", help="output directory")
    for field, (flag, helptext) in run_flags.items():
        if field not in ("contact_time", "alpha", "seed", "periods"):
            r.add_argument(flag, dest=field, type=number, default=None, help=helptext)
    r.add_argument("--config", help="TOML config file of the bed (flags override it)")
    r.add_argument("--rotation", action="store_true", help="grains rotate")
    r.add_argument("--limit-damping", action="store_true", help="no attractive normal force")
    r.add_argument("--scheduler", metavar="ADDRESS|local", default=None,
                   help="run the seeds on a Dask scheduler at ADDRESS, or 'local' (default: a process pool)")
    r.add_argument("--workers", metavar="N", type=str, default=None, help="worker processes (default: all CPUs)")
    r.add_argument("--quiet", action="store_true", help="no progress lines")
    r.set_defaults(func=cmd_ramp, build_config=build_config)
