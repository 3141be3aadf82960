"""``vibrobed collide``: one two-body collision in the real engine (thin: parse, call, print)."""

from __future__ import annotations

import argparse
import json

from vibrobed.cli.errors import UsageError
from vibrobed.contact.registry import law_help, parameter_flags

# config field -> (flag, help): the law and its laws' parameters (from the registry), the tangential law, the grains
LAW_FLAGS = {
    "contact_law": ("--law", law_help()),
    **parameter_flags(),
    "friction_coefficient": ("--friction", "Coulomb friction coefficient mu (unset: the paper's viscous law)"),
    "wall_friction": ("--wall-friction", "side walls' Coulomb coefficient mu_w, with a tangential spring (unset: as the "
                      "pairs; inf: the paper's viscous wall)"),
    "bottom_friction": ("--bottom-friction", "the bottom's Coulomb coefficient (unset: as the pairs; inf: viscous)"),
    "diameter_spread": ("--polydispersity", "w: diameters uniform in d0 (1 +- w)"),
}


def add_law_arguments(p, number) -> None:
    for field, (flag, helptext) in LAW_FLAGS.items():
        p.add_argument(flag, dest=field, type=number, default=None, help=helptext)
    p.add_argument("--rotation", action="store_true", default=None, help="grains rotate (I = m d^2/8)")
    p.add_argument("--limit-damping", dest="clip_normal", action="store_true", default=None,
                   help="no attractive normal force: the dashpot cannot pull (limit_damping)")


def model_from(args):
    """The checked contact settings of the flags (no vibration or step budget is involved), and
    the ContactModel they make."""
    from vibrobed.config import FIELDS, check_settings, contact_parameters_or_error
    from vibrobed.runner.protocol import contact_model

    data = {"restitution": args.eps, "contact_time": args.tc, "wall_factor": args.wall_factor}
    for field in list(LAW_FLAGS) + ["rotation", "clip_normal", "wall_tangential_factor"]:
        v = getattr(args, field, None)
        if v is not None:
            data[field] = v
    s = {k: f.default for k, f in FIELDS.items()} | check_settings(**data)
    contact_parameters_or_error(s["restitution"], s["contact_time"], s["wall_factor"])  # K within the float range
    cfg = argparse.Namespace(**s)  # the settings a run would have: the same mapping to a ContactModel
    return cfg, contact_model(cfg)


def cmd_collide(args) -> int:
    from vibrobed.study.collide import collide

    cfg, model = model_from(args)
    for name in ("speed", "tangential", "dt_fraction"):
        v = getattr(args, name)
        if isinstance(v, str):
            raise UsageError(f"--{name.replace('_', '-')}: expected a number, got {v!r}")
    if not args.dt_fraction >= 20:
        raise UsageError(f"--dt-fraction: must be >= 20 (steps per contact), got {args.dt_fraction!r}")
    try:
        out = collide(model, args.partner, float(args.speed), float(args.tangential), float(args.dt_fraction),
                      diameter=cfg.diameter)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    who = {"grain": "grain on grain", "bottom": "grain on the bottom", "side": "grain on a side wall"}[out["partner"]]
    print(f"{who}, law {out['law']}, v_n = {out['speed']:g} mm/cs, v_t = {out['tangential']:g} mm/cs, "
          f"dt = {out['dt']:.4g} cs")
    print(f"  contact time  t_c = {out['t_c']:.6g} cs   (model: {out['t_c_expected']:.6g})")
    print(f"  restitution   eps = {out['eps']:.6g}      (model: {out['eps_expected']:.6g})")
    lim = out["sliding_limit"]
    print(f"  dvt/vn = {out['dvt_over_vn']:.6g}" + (f"   (sliding throughout: mu (1 + eps) = {lim:.6g})" if lim else ""))
    print(f"  attraction    pull/push = {out['attractive_share']:.4g}   (the normal impulse pulling at the end of "
          f"the contact over the pushing one)")
    print("  final angular velocities: " + ", ".join(f"{w:.6g}" for w in out["omega"]) + " rad/cs")
    if args.json:
        print(json.dumps(out))
    return 0


def add_parsers(sub, number) -> None:
    c = sub.add_parser("collide", help="one two-body collision in the engine: measured t_c, eps, tangential change")
    c.add_argument("--partner", choices=("grain", "bottom", "side"), default="grain")
    c.add_argument("--speed", type=number, default=1.0, help="normal impact speed v_n [mm/cs]")
    c.add_argument("--tangential", type=number, default=0.0, help="initial tangential relative speed [mm/cs]")
    c.add_argument("--eps", type=number, default=0.9, help="restitution of a d0 pair")
    c.add_argument("--tc", type=number, default=0.01, help="contact time of a d0 pair [cs]")
    c.add_argument("--wall-factor", type=number, default=20.0)
    c.add_argument("--wall-tangential-factor", dest="wall_tangential_factor", type=number, default=None,
                   help="lateral walls' tangential dashpot D~_t/D_t (unset: the wall factor)")
    c.add_argument("--dt-fraction", type=number, default=1000.0, help="dt = t_c / this (default 1000)")
    add_law_arguments(c, number)
    c.add_argument("--json", action="store_true", help="print the results as one JSON line at the end")
    c.set_defaults(func=cmd_collide)
