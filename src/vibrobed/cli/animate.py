"""``vibrobed animate`` and ``vibrobed export``: the trajectory of a stored run, watched or exported."""

from __future__ import annotations

from pathlib import Path

EXPORT_FORMATS = {"extxyz": ".extxyz", "lammps": ".lammpstrj"}
# output suffix -> format, when --format is not given
SUFFIX_FORMATS = {".extxyz": "extxyz", ".xyz": "extxyz", ".lammpstrj": "lammps", ".dump": "lammps", ".lammps": "lammps"}


def _usage_error(message: str):
    from vibrobed.cli.errors import UsageError

    return UsageError(message)


def _load(command: str, directory: str):
    """The dataset of a finished run in ``directory``, or a UsageError."""
    from vibrobed.runner.results import RESULT_FILE, Result

    d = Path(directory)
    if not d.is_dir():
        raise _usage_error(f"{command}: {d} is not a directory")
    if not (d / RESULT_FILE).exists():
        raise _usage_error(f"{command}: {d} holds no finished result ({RESULT_FILE} missing)")
    try:
        return Result.load(d).dataset
    except (OSError, ValueError) as exc:
        raise _usage_error(f"{command}: cannot read {d / RESULT_FILE}: {exc}") from None


def _positive_int(text: str) -> int:
    import argparse

    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if v < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {v}")
    return v


def cmd_animate(args) -> int:
    from vibrobed.viz.trajectory import TrajectoryError, animate

    ds = _load("animate", args.dir)
    out = Path(args.output) if args.output else Path(args.dir) / "animation.gif"
    if out.suffix.lower() not in (".gif", ".mp4"):
        raise _usage_error(f"animate --output: {out.name} must end in .gif or .mp4")
    try:
        path = animate(ds, out, frame=args.frame, fps=args.fps, overlay_flux=args.flux, every=args.every)
    except TrajectoryError as exc:
        raise _usage_error(f"animate: {exc}") from None
    n = len(range(0, ds.sizes["frame"], args.every))
    print(f"wrote {path} ({n} frames at {args.fps} fps, {args.frame} frame)")
    return 0


def cmd_export(args) -> int:
    from vibrobed.viz.trajectory import TrajectoryError, export_extxyz, export_lammps_dump

    fmt = args.format
    if fmt is None:
        if args.output:
            suffix = Path(args.output).suffix.lower()
            fmt = SUFFIX_FORMATS.get(suffix)
            if fmt is None:
                raise _usage_error(
                    f"export: cannot tell the format from {Path(args.output).name!r}; "
                    f"give --format ({' or '.join(EXPORT_FORMATS)})"
                )
        else:
            fmt = "extxyz"
    if fmt not in EXPORT_FORMATS:
        raise _usage_error(f"export --format: {fmt!r} is not one of {', '.join(EXPORT_FORMATS)}")
    ds = _load("export", args.dir)
    out = Path(args.output) if args.output else Path(args.dir) / f"trajectory{EXPORT_FORMATS[fmt]}"
    writer = export_extxyz if fmt == "extxyz" else export_lammps_dump
    try:
        path = writer(ds, out, frame=args.frame)
    except TrajectoryError as exc:
        raise _usage_error(f"export: {exc}") from None
    print(f"wrote {path} ({ds.sizes['frame']} frames, {fmt}, {args.frame} frame)")
    return 0


def add_parsers(sub) -> None:
    """Add this module's subcommands to the ``vibrobed`` parser."""
    frames = ("lab", "container")

    a = sub.add_parser("animate", help="animate the trajectory of a stored run (run it with --trajectory)")
    a.add_argument("dir", help="run directory (vibrobed run --trajectory --out DIR)")
    a.add_argument("--output", "-o", metavar="FILE", help="FILE.gif or FILE.mp4 (mp4 needs ffmpeg); default DIR/animation.gif")
    a.add_argument("--frame", choices=frames, default="lab",
                   help="lab: the box moves with z0(t) (default); container: the box at rest")
    a.add_argument("--fps", type=_positive_int, default=20, help="frames per second (default 20)")
    a.add_argument("--every", type=_positive_int, default=1, help="use every k-th stored frame (default 1)")
    a.add_argument("--flux", action="store_true", help="overlay the flux field J~ as arrows at the cell centres")
    a.set_defaults(func=cmd_animate)

    e = sub.add_parser("export", help="export the trajectory of a stored run for OVITO / ParaView")
    e.add_argument("dir", help="run directory (vibrobed run --trajectory --out DIR)")
    e.add_argument("--format", "-f", default=None,
                   help="extxyz (default) or lammps (text dump); without it, taken from --output's suffix")
    e.add_argument("--output", "-o", metavar="FILE",
                   help="default DIR/trajectory.extxyz or DIR/trajectory.lammpstrj")
    e.add_argument("--frame", choices=frames, default="lab", help="lab (default) or container")
    e.set_defaults(func=cmd_export)
