"""Command line: ``vibrobed run | params | config | show | sweep | plot | reproduce | animate``.

Thin: parse, call the API, print. Bad input exits with code 2 and one line on
stderr naming the parameter; a simulation that blows up exits with code 3.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from vibrobed.cli.collide import LAW_FLAGS
from vibrobed.cli.errors import EXIT_BLOWUP, EXIT_USAGE, UsageError
from vibrobed.contact.registry import law_help, parameter_flags
from vibrobed.engines.registry import ENGINE_NAMES, engine_kind

__all__ = ["EXIT_BLOWUP", "EXIT_USAGE", "UsageError", "main"]

# CLI flag -> config field
RUN_FLAGS = {
    "alpha": ("--alpha", "dimensionless acceleration α = A0 ω²/g"),
    "contact_time": ("--tc", "contact time t_c [cs] (or with units, e.g. '1e-4 s')"),
    "restitution": ("--eps", "restitution ε"),
    "n_grains": ("--grains", "number of grains N"),
    "width": ("--width", "box width L [d0]"),
    "amplitude": ("--amplitude", "amplitude A0 [mm]"),
    "wall_factor": ("--wall-factor", "lateral-wall dissipation factor D̃/D"),
    "wall_tangential_factor": ("--wall-tangential-factor", "lateral walls' tangential dashpot D̃_t/D_t (unset: the wall "
                               "factor; 0: free sliding along the side walls)"),
    "periods": ("--periods", "measured periods"),
    "transient": ("--transient", "transient periods"),
    "seed": ("--seed", "random seed"),
    "integrator": ("--integrator", "gear5 or verlet"),
    "dt_fraction": ("--dt-fraction", "dt = t_c / this"),
    "trajectory_every": ("--trajectory-every", "store a frame every this many series samples"),
    "checkpoint_every": ("--checkpoint-every", "checkpoint every this many periods (default 0: about once a minute)"),
    "contact_law": ("--law", law_help()),
    **parameter_flags(),  # each law's own settings, as the law declares them
    **{k: LAW_FLAGS[k] for k in ("friction_coefficient", "wall_friction", "bottom_friction")},  # as collide's
    "diameter_spread": ("--polydispersity", "w: diameters uniform in d0 (1 +- w), masses ~ d^2"),
    "engine": ("--engine", " or ".join(f"{n} ({engine_kind(n).DESCRIPTION})" for n in ENGINE_NAMES)),
    "max_steps": ("--max-steps", "refuse a run that needs more steps than this (default 1e10)"),
}
FLAG_OF = {field: flag for field, (flag, _) in RUN_FLAGS.items()} | {
    "rotation": "--rotation", "clip_normal": "--limit-damping", "event_resting": "--no-resting",
    "event_preparation": "--hard-preparation"}


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, exit 2, no usage dump
        raise UsageError(message)


def _number_or_text(text: str):
    """A CLI value: int, float or (for quantities with units) the text itself."""
    for conv in (int, float):
        try:
            return conv(text)
        except ValueError:
            pass
    return text


def _config_error_text(exc) -> str:
    """The message with the config field it opens with named by its flag: ``--eps (restitution): ...``;
    a list of fields (``alpha, amplitude, gravity: ...``) becomes their flags (``--alpha, --amplitude, gravity: ...``)."""
    from vibrobed.config import FIELDS

    msg = str(exc)
    head, sep, rest = msg.partition(":")
    names = head.split(", ")
    if not sep or not all(n in FIELDS for n in names) or not any(n in FLAG_OF for n in names):
        return msg
    if len(names) == 1:
        return f"{FLAG_OF[head]} ({head}){sep}{rest}"
    return ", ".join(FLAG_OF.get(n, n) for n in names) + sep + rest


def _progress_factory(quiet: bool):
    if quiet:
        return None, lambda: None
    from tqdm import tqdm

    bars: dict[str, tqdm] = {}

    def progress(stage: str, done: float, total: float) -> None:
        if stage not in bars:
            for b in bars.values():
                b.close()
            unit = "cs" if stage == "settle" else "period"
            desc = "settling" if stage == "settle" else "shaking"
            fmt = None if stage != "settle" else "{desc}: {n:.0f} cs [{elapsed}]"
            bars[stage] = tqdm(total=total, unit=unit, desc=desc, file=sys.stderr, bar_format=fmt, leave=False)
        b = bars[stage]
        b.update(done - b.n)

    def close() -> None:
        for b in bars.values():
            b.close()

    return progress, close


# -- subcommands -----------------------------------------------------------------
def _build_config(args):
    from vibrobed.config import RunConfig, from_mapping, load_toml

    data = load_toml(args.config) if getattr(args, "config", None) else {}
    for field in RUN_FLAGS:
        v = getattr(args, field, None)
        if v is not None:
            data[field] = v
    if getattr(args, "rotation", False):
        data["rotation"] = True
    if getattr(args, "no_resting", False):
        data["event_resting"] = False
    if getattr(args, "hard_preparation", False):
        data["event_preparation"] = "hard"
    if getattr(args, "limit_damping", False):  # the flag overrides the file, in either spelling
        data.pop("limit_damping", None)
        data["clip_normal"] = True
    if getattr(args, "fields", False) and not data.get("field_phases"):
        data["field_phases"] = data.get("series_per_period", 20)
    if getattr(args, "trajectory", False) and not data.get("trajectory_every"):
        data["trajectory_every"] = 1
    return from_mapping(data) if data else RunConfig()


def cmd_run(args) -> int:
    from vibrobed.engines.base import EngineError
    from vibrobed.runner.protocol import CONFIG_FILE, run
    from vibrobed.runner.results import is_finished

    resume = args.resume is not None
    if resume:
        from vibrobed.config import read_toml

        rdir = Path(args.resume)
        cfg_file = rdir / CONFIG_FILE
        if not cfg_file.exists():
            raise UsageError(f"--resume: {rdir} holds no run ({CONFIG_FILE} missing)")
        config = read_toml(cfg_file)
        out = rdir
        if is_finished(out):
            from vibrobed.runner.results import SUMMARY_FILE

            summary = json.loads((out / SUMMARY_FILE).read_text())
            print(f"{out} already holds a finished result; nothing to do")
            print(human_summary(summary, out))
            if args.json:
                print(json.dumps(summary))
            return 0
    else:
        config = _build_config(args)
        out = Path(args.out) if args.out else None
    _warn(config)  # also the step budget, when it is large
    progress, close = _progress_factory(args.quiet)
    try:
        result = run(config, progress=progress, run_dir=out, resume=resume)
    except EngineError as exc:
        close()
        print(f"vibrobed: {exc}", file=sys.stderr)
        return EXIT_BLOWUP
    finally:
        close()
    summary = result.summary
    if out is not None and "field_packing" in result.dataset:
        from vibrobed.viz.common import save
        from vibrobed.viz.fields import plot_fields

        for p in save(plot_fields(result.dataset), out / "fields"):
            print(f"wrote {p}")
    print(human_summary(summary, out))
    if args.json:
        print(json.dumps(summary))
    return 0


def _warn(config) -> None:
    from vibrobed.config import warnings_for

    for w in warnings_for(config):
        print(f"vibrobed: warning: {w}", file=sys.stderr)


def _fmt(v, spec=".4g") -> str:
    return "nan" if v is None or (isinstance(v, float) and math.isnan(v)) else format(v, spec)


def _walls_text(s: dict) -> str:
    """The walls' Coulomb coefficients where they are set (the contact record), for the summary's head line."""
    c = s.get("contact") or {}
    parts = [f"{label} mu = {c[k]:g}" if isinstance(c[k], int | float) else f"{label} viscous (mu = {c[k]})"
             for k, label in (("wall_friction", "side walls"), ("bottom_friction", "bottom")) if c.get(k) is not None]
    return "".join(", " + p for p in parts)


def human_summary(s: dict, out: Path | None = None) -> str:
    lines = [
        f"vibrobed {s['version']}: N = {s['n_grains']}, L = {s['width_mm']:g} mm, alpha = {s['alpha']:g}, "
        f"t_c = {s['t_c']:g} cs, eps = {s['eps']:g}, wall factor {s['wall_factor']:g}{_walls_text(s)}, seed {s['seed']}",
        f"  J = {_fmt(s['J'])} ± {_fmt(s['J_block_sem'], '.2g')} cells/sample  ({s['flux_samples']} samples, "
        f"{s['flux_samples_per_period']} per period, {s['flux_frame']} cells)",
        f"  unbiased: J_u = {_fmt(s.get('J_u'))} (J2_u = {_fmt(s.get('J2_u'))} ± {_fmt(s.get('J2_u_sem'), '.2g')}, "
        f"p(no mean flow) = {_fmt(s.get('J2_u_p'), '.2g')}); roll R = {_fmt(s.get('roll'))} ± {_fmt(s.get('roll_sem'), '.2g')}"
        f" (> 0: down at the walls)",
        f"  sigma = {_fmt(s['sigma'])} ± {_fmt(s['sigma_block_sem'], '.2g')} (CM frame {_fmt(s['sigma_cm'])}); "
        f"h_cm - h_cm0 = {_fmt(s['h_cm'] - s['h_cm0'])} mm (h_cm0 = {_fmt(s['h_cm0'])} mm); v0 = {_fmt(s['v0'])} mm/cs",
        f"  {s['steps']} steps of dt = {_fmt(s['dt'])} cs at {_fmt(s['steps_per_s'], '.3g')} steps/s "
        f"({_fmt(s['steps_per_s'] * s['n_grains'], '.3g')} particle-steps/s); wall time {_fmt(s['wall_time_s'], '.3g')} s",
    ]
    if s.get("events") is not None:  # an event engine counts collisions, not steps
        lines[-1] = (f"  event engine: {s['events']} collisions at {_fmt(s['events_per_s'], '.3g')} events/s, "
                     f"TC model made {_fmt(s['tc_elastic_fraction'], '.3g')} of them elastic, "
                     f"{_fmt(s.get('rest_fraction'), '.3g')} ended at rest; "
                     f"wall time {_fmt(s['wall_time_s'], '.3g')} s")
    if s.get("compacted"):
        lines.append("  note: h_cm < h_cm0 — shaking compacted the bed, so sigma < 0")
    if not s.get("settled", True):
        lines.append("  note: the bed had not come to rest when shaking began (settle_time reached)")
    if out is not None:
        lines.append(f"  wrote {out}/result.nc and {out}/summary.json")
    return "\n".join(lines)


def cmd_show(args) -> int:
    from vibrobed.runner.results import SUMMARY_FILE

    d = Path(args.dir)
    try:
        summary = json.loads((d / SUMMARY_FILE).read_text())
    except FileNotFoundError:
        raise UsageError(f"show: {d} holds no finished result ({SUMMARY_FILE} missing)") from None
    except ValueError:
        raise UsageError(f"show: {d / SUMMARY_FILE} is not valid JSON") from None
    print(json.dumps(summary) if args.json else human_summary(summary))
    return 0


def cmd_params(args) -> int:
    from vibrobed.cli.collide import model_from
    from vibrobed.config import check_settings

    cfg, model = model_from(args)
    dtf = check_settings(dt_fraction=args.dt_fraction)["dt_fraction"]
    if (cfg.contact_law != "linear" or cfg.friction_coefficient is not None or cfg.rotation
            or cfg.wall_friction is not None or cfg.bottom_friction is not None):
        return _print_model(model.summary(dtf), args.json)
    from vibrobed.contact.params import ContactParameters

    p = ContactParameters.from_restitution(cfg.restitution, cfg.contact_time, cfg.wall_factor, cfg.tangential_ratio,
                                           wall_tangential_factor=cfg.wall_tangential_factor)
    s = p.summary(dtf)
    s["dt"] = s.pop("dt_suggested")
    if args.json:
        print(json.dumps(s))
        return 0
    print(f"pair:        t_c = {s['t_c']:.6g} cs, eps = {s['eps']:.6g}")
    print(f"             K/m0 = {s['K_over_m0']:.6g} cs^-2, D_n = {s['D_n']:.6g} cs^-1, D_t = {s['D_t']:.6g} cs^-1")
    print(f"bottom:      t_c = {s['t_c_wall']:.6g} cs, eps = {s['eps_wall']:.6g}  (mu = D_n/2)")
    tf = f", tangential factor {s['wall_tangential_factor']:g}" if "wall_tangential_factor" in s else ""
    print(f"side walls:  D~_n = {s['D_n_side_wall']:.6g}, D~_t = {s['D_t_side_wall']:.6g} cs^-1 "
          f"(factor {s['wall_factor']:g}{tf}); t_c = {s['t_c_side_wall']:.6g} cs, eps = {s['eps_side_wall']:.6g}")
    print(f"suggested dt = t_c/{dtf:g} = {s['dt']:.6g} cs")
    return 0


def _print_model(s: dict, as_json: bool) -> int:
    """Every derived constant of a contact model, then the head-on (t_c, eps) of each partner."""
    s = dict(s)
    s["dt"] = s.pop("dt_suggested")
    if as_json:
        print(json.dumps(s))
        return 0
    print(f"law {s['law']}: pair t_c = {s['t_c']:.6g} cs, eps = {s['eps']:.6g}; bottom t_c = {s['t_c_wall']:.6g} cs, "
          f"eps = {s['eps_wall']:.6g}; side walls t_c = {s['t_c_side_wall']:.6g} cs, eps = {s['eps_side_wall']:.6g}")
    for k, v in s.items():
        if k not in ("law", "t_c", "eps", "t_c_wall", "eps_wall", "t_c_side_wall", "eps_side_wall"):
            print(f"  {k} = {v:.6g}" if isinstance(v, float) else f"  {k} = {v}")
    return 0


def cmd_config(args) -> int:
    from vibrobed.config import default_toml

    text = default_toml()
    if args.write is None:
        print(text, end="")
        return 0
    p = Path(args.write)
    if p.exists() and not args.force:
        raise UsageError(f"config --write: {p} exists (use --force to overwrite)")
    from vibrobed.runner.results import atomic_write_text

    atomic_write_text(p, text)
    print(f"wrote {p}")
    return 0


# -- parser ------------------------------------------------------------------------
def build_parser() -> argparse.ArgumentParser:
    from vibrobed._version import __version__

    ap = _Parser(prog="vibrobed", description="Soft-sphere simulation of vertically vibrated granular beds.")
    ap.add_argument("--version", action="version", version=f"vibrobed {__version__}")
    sub = ap.add_subparsers(dest="command", parser_class=_Parser)

    r = sub.add_parser("run", help="run one shaken bed (defaults: the paper's system, alpha = 2, t_c = 0.01 cs)")
    for field, (flag, helptext) in RUN_FLAGS.items():
        r.add_argument(flag, dest=field, type=_number_or_text, default=None, help=helptext)
    r.add_argument("--config", help="TOML config file (flags override it)")
    r.add_argument("--out", help="write DIR/result.nc and DIR/summary.json")
    r.add_argument("--resume", metavar="DIR", help="continue the run in DIR from its checkpoint")
    r.add_argument("--rotation", action="store_true", help="grains rotate (moment of inertia m d^2/8)")
    r.add_argument("--no-resting", action="store_true",
                   help="event engine: no resting rule, the TC model alone (event_resting = false)")
    r.add_argument("--hard-preparation", action="store_true",
                   help="event engine: it prepares its own bed (event_preparation = hard), in seconds where the soft "
                        "engine takes minutes for a wide bed")
    r.add_argument("--limit-damping", action="store_true",
                   help="no attractive normal force: the dashpot cannot pull (limit_damping; off in the paper's model)")
    r.add_argument("--fields", action="store_true",
                   help="phase-resolved fields at every series sample (field_phases = series_per_period, 20): packing, "
                        "velocity, temperature, stress, psi6; with --out also DIR/fields.png")
    r.add_argument("--trajectory", action="store_true",
                   help="store trajectory frames in result.nc (every series sample unless --trajectory-every)")
    r.add_argument("--json", action="store_true", help="print the summary as one JSON line at the end")
    r.add_argument("--quiet", action="store_true", help="no progress bar")
    r.set_defaults(func=cmd_run)

    s = sub.add_parser("show", help="print the summary of a stored result")
    s.add_argument("dir")
    s.add_argument("--json", action="store_true")
    s.set_defaults(func=cmd_show)

    p = sub.add_parser("params", help="contact parameters from (eps, t_c)")
    p.add_argument("--eps", type=_number_or_text, default=0.9)
    p.add_argument("--tc", type=_number_or_text, default=0.01)
    p.add_argument("--wall-factor", type=_number_or_text, default=20.0)
    p.add_argument("--wall-tangential-factor", dest="wall_tangential_factor", type=_number_or_text, default=None,
                   help=RUN_FLAGS["wall_tangential_factor"][1])
    p.add_argument("--dt-fraction", type=_number_or_text, default=50.0)
    from vibrobed.cli.collide import add_law_arguments

    add_law_arguments(p, _number_or_text)
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_params)

    c = sub.add_parser("config", help="print or write the full default config")
    c.add_argument("--write", metavar="FILE.toml")
    c.add_argument("--force", action="store_true")
    c.set_defaults(func=cmd_config)

    from vibrobed.cli import animate as cli_animate
    from vibrobed.cli import collide as cli_collide
    from vibrobed.cli import ramp as cli_ramp
    from vibrobed.cli import sweep as cli_sweep

    cli_collide.add_parsers(sub, _number_or_text)
    cli_sweep.add_parsers(sub)
    cli_ramp.add_parsers(sub, _number_or_text, RUN_FLAGS, _build_config)
    cli_animate.add_parsers(sub)

    return ap


def main(argv: list[str] | None = None) -> int:
    from vibrobed.config import ConfigError

    try:
        ap = build_parser()
        args = ap.parse_args(argv)
        if not getattr(args, "func", None):
            ap.print_help()
            return EXIT_USAGE
        return args.func(args)
    except UsageError as exc:
        print(f"vibrobed: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except ConfigError as exc:
        print(f"vibrobed: error: {_config_error_text(exc)}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("vibrobed: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # e.g. `vibrobed show DIR | head`: the reader left, nothing to report
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0


if __name__ == "__main__":
    sys.exit(main())
