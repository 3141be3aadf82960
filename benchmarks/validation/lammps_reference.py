"""LAMMPS reference benchmark for the vibrated 2D granular bed.

Optional benchmark only: nothing in ``vibrobed`` imports this file and this
file does not import ``vibrobed``.  It needs the PyPI packages ``lammps`` and
``mpich`` (the LAMMPS wheel links against ``libmpi.so.12``, which the
``mpich`` wheel puts in ``<venv>/lib``), e.g., from the repository root::

    python3 -m venv <venv>
    <venv>/bin/pip install lammps mpich numpy
    LD_LIBRARY_PATH=<venv>/lib OMP_NUM_THREADS=1 \\
        <venv>/bin/python -m benchmarks.validation.lammps_reference [REPEATS]

``benchmarks.speed.bench`` and ``benchmarks.speed.bench_laws`` time vibrobed beside it
(:func:`run_lammps`), and ``benchmarks.validation.lammps_granular`` builds its LAMMPS
instances with :func:`new_lammps`.

Units: length mm, time cs (0.01 s), mass m0 = 1, g = 1 mm/cs^2 (LAMMPS
``units lj`` used as a plain dimensionless system).

Model (same as vibrobed): linear spring-dashpot, purely viscous tangential
force, no rotation.  With mu = -ln(eps)/t_c, omega0^2 = (pi/t_c)^2 + mu^2,
K = (m0/2) omega0^2, D_n = D_t = mu, the pair force is
K*delta + D_n*m0*v_n (normal) and D_t*m0*v_t (tangential).  LAMMPS
``gran/hooke`` damps with m_eff*gamma*v, hence gamma = 2*D for disk pairs
(m_eff = m0/2) and gamma = D for walls (m_eff = m0).  Side walls use 20x
the wall damping.  Shaking is done in the container frame by a
time-dependent gravity g_eff(t) = g*(1 - alpha*sin(omega*t)),
omega = sqrt(alpha*g/A0), A0 = 1.1 mm.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time

D0 = 2.0  # disk diameter, mm
M0 = 1.0  # disk mass
G = 1.0  # gravity, mm/cs^2
A0 = 1.1  # shaking amplitude, mm
WALL_DISSIPATION = 20.0  # side-wall damping factor
WIDTH_D0_PER_100 = 13.0  # box width in d0 for N = 100 grains
LATTICE_D0 = 1.3  # initial lattice spacing in d0
JITTER_D0 = 0.15  # initial jitter amplitude in d0
XMU = 1.0e4  # LAMMPS maximum; Coulomb cap so large the tangential force is viscous
DEFAULT_SKIN_D0 = 0.15  # neighbour skin in d0 (0.05..0.3 d0 measured: all within ~2%)


_CMDARGS = ["-log", "none", "-screen", "none"]


def _preload_libmpi() -> bool:
    """The PyPI ``lammps`` wheel needs ``libmpi.so.12``, which the ``mpich``
    wheel installs in ``<venv>/lib`` (not on the loader path).  Load it
    globally so that LD_LIBRARY_PATH is not strictly needed."""
    import ctypes  # noqa: PLC0415

    for base in dict.fromkeys((sys.prefix, sys.exec_prefix)):
        lib = os.path.join(base, "lib", "libmpi.so.12")
        if os.path.exists(lib):
            try:
                ctypes.CDLL(lib, mode=ctypes.RTLD_GLOBAL)
                return True
            except OSError:
                pass
    return False


def new_lammps():
    """A LAMMPS instance without log file or screen output (loads ``libmpi.so.12`` from the
    environment's ``lib`` if the loader cannot find it)."""
    from lammps import lammps  # noqa: PLC0415  (optional dependency)

    try:
        return lammps(cmdargs=list(_CMDARGS))
    except OSError:
        if not _preload_libmpi():
            raise
        return lammps(cmdargs=list(_CMDARGS))


def lammps_available() -> bool:
    """True if the ``lammps`` module imports and can create an instance."""
    try:
        lmp = new_lammps()
    except Exception:  # ImportError, OSError (missing libmpi), ...
        return False
    try:
        lmp.close()
    except Exception:
        pass
    return True


def _contact_parameters(t_c: float, eps: float) -> tuple[float, float]:
    mu = -math.log(eps) / t_c
    omega0_sq = (math.pi / t_c) ** 2 + mu**2
    k = 0.5 * M0 * omega0_sq
    return k, mu


def _initial_positions(n_grains: int, width: float, seed: int) -> list[tuple[float, float]]:
    import random  # noqa: PLC0415

    rng = random.Random(seed)
    spacing = LATTICE_D0 * D0
    jitter = JITTER_D0 * D0
    per_row = max(1, int(width / spacing + 1e-9))
    dx = width / per_row
    y0 = 0.5 * D0 + jitter + 0.05 * D0  # lowest row just above the floor
    pos = []
    for i in range(n_grains):
        row, col = divmod(i, per_row)
        x = (col + 0.5) * dx + rng.uniform(-jitter, jitter)
        y = y0 + row * spacing + rng.uniform(-jitter, jitter)
        pos.append((x, y))
    return pos


def run_lammps(
    n_grains: int,
    t_c: float,
    alpha: float = 2.0,
    eps: float = 0.9,
    steps: int = 20000,
    settle_cs: float = 20.0,
    seed: int = 1,
    width_d0: float | None = None,
    *,
    skin_d0: float = DEFAULT_SKIN_D0,
    positions=None,
    velocities=None,
) -> dict:
    """Build the bed in LAMMPS, settle it (alpha = 0), then time ``steps``
    steps of the shaking phase.  Returns timing and a sanity value h_cm.

    ``positions`` / ``velocities`` ((N, 2) sequences, mm and mm/cs) replace the
    jittered-lattice start, so that another code's prepared bed can be timed from
    the identical state (then pass ``settle_cs=0``)."""
    if width_d0 is None:
        width_d0 = WIDTH_D0_PER_100 * n_grains / 100.0
    width = width_d0 * D0
    k, mu = _contact_parameters(t_c, eps)
    omega = math.sqrt(alpha * G / A0) if alpha > 0 else 0.0
    if omega > 0:
        period = 2.0 * math.pi / omega
        steps_per_period = math.ceil(period / (t_c / 50.0))
        dt = period / steps_per_period
    else:
        dt = t_c / 50.0

    pos = _initial_positions(n_grains, width, seed) if positions is None else [(float(p[0]), float(p[1])) for p in positions]
    if len(pos) != n_grains:
        raise ValueError(f"{len(pos)} positions for {n_grains} grains")
    y_top_init = max(p[1] for p in pos) + D0
    # Fixed bottom (floor wall at y = 0), shrink-wrapped top with a generous
    # minimum, so the lid is never hit and the binned region stays small.
    y_hi = y_top_init + 20.0 * D0

    lmp = new_lammps()
    try:
        cmds = [
            "units lj",
            "dimension 2",
            "atom_style sphere",
            "atom_modify map array",
            "boundary f fm p",
            "comm_modify vel yes",
            f"region box block 0 {width!r} 0 {y_hi!r} -0.5 0.5",
            "create_box 1 box",
        ]
        lmp.commands_list(cmds)
        flat = [c for p in pos for c in (p[0], p[1], 0.0)]
        lmp.create_atoms(n_grains, None, [1] * n_grains, flat)
        gn_pair, gt_pair = 2.0 * mu, 2.0 * mu
        gn_wall, gt_wall = mu, mu
        gs = WALL_DISSIPATION
        cmds = [
            f"set type 1 diameter {D0!r}",
            f"set type 1 mass {M0!r}",
            f"pair_style gran/hooke {k!r} 0.0 {gn_pair!r} {gt_pair!r} {XMU!r} 1",
            "pair_coeff * *",
            f"neighbor {skin_d0 * D0!r} bin",
            "neigh_modify delay 0 every 1 check yes",
            f"timestep {dt!r}",
            "fix integ all nve",
            f"fix floor all wall/gran hooke {k!r} 0.0 {gn_wall!r} {gt_wall!r} {XMU!r} 1 yplane 0.0 NULL",
            f"fix sides all wall/gran hooke {k!r} 0.0 {gs * gn_wall!r} {gs * gt_wall!r} {XMU!r} 1 xplane 0.0 {width!r}",
            "variable geff equal 1.0",
            "fix grav all gravity v_geff vector 0.0 -1.0 0.0",
            "fix twod all enforce2d",
            "thermo 0",
        ]
        lmp.commands_list(cmds)
        if velocities is not None:
            v = lmp.numpy.extract_atom("v")
            for a, (vx, vy) in enumerate(velocities):
                v[a, 0], v[a, 1] = vx, vy
        masses = lmp.numpy.extract_atom("rmass")
        if abs(float(masses.min()) - M0) > 1e-12 or abs(float(masses.max()) - M0) > 1e-12:
            raise RuntimeError(f"unexpected disk mass {masses.min()}..{masses.max()}")

        # settle in a still container
        settle_steps = int(round(settle_cs / dt))
        if settle_steps > 0:
            lmp.command(f"run {settle_steps}")

        # shaking phase: t = step*dt from the start of shaking
        lmp.commands_list(
            [
                "reset_timestep 0",
                f"variable geff equal {G!r}*(1.0-{alpha!r}*sin({omega!r}*step*{dt!r}))",
                "run 0 post no",  # setup outside the timed region
            ]
        )
        t0 = time.perf_counter()
        lmp.command(f"run {steps} pre no post no")
        wall_s = time.perf_counter() - t0

        natoms = lmp.get_natoms()
        if natoms != n_grains:
            raise RuntimeError(f"lost atoms: {natoms} of {n_grains}")
        x = lmp.numpy.extract_atom("x")
        h_cm = float(x[: lmp.extract_setting("nlocal"), 1].mean())
    finally:
        lmp.close()

    us_per_step = wall_s / steps * 1e6
    return {
        "n_grains": n_grains,
        "steps": steps,
        "wall_s": wall_s,
        "us_per_step": us_per_step,
        "particle_steps_per_s": n_grains * steps / wall_s,
        "t_c": t_c,
        "dt": dt,
        "h_cm": h_cm,
    }


def _median_run(repeats: int, **kw) -> dict:
    runs = [run_lammps(**kw) for _ in range(repeats)]
    runs.sort(key=lambda r: r["wall_s"])
    return runs[len(runs) // 2]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("repeats", type=int, nargs="?", default=3, help="runs per case; the median is printed (default 3)")
    repeats = ap.parse_args(argv).repeats
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    if not lammps_available():
        print("lammps is not available (pip install lammps mpich; set LD_LIBRARY_PATH to <venv>/lib)")
        return 1
    cases = [
        dict(n_grains=100, t_c=0.01, steps=20000),
        dict(n_grains=100, t_c=0.1, steps=20000),
        dict(n_grains=1000, t_c=0.01, steps=20000),
    ]
    print(f"LAMMPS reference, 1 MPI rank, median of {repeats}")
    print(f"{'N':>6} {'t_c':>6} {'dt':>10} {'steps':>7} {'us/step':>9} {'particle-steps/s':>17} {'h_cm':>7}")
    for case in cases:
        r = _median_run(repeats, **case)
        print(
            f"{r['n_grains']:>6} {r['t_c']:>6g} {r['dt']:>10.4g} {r['steps']:>7} {r['us_per_step']:>9.2f} {r['particle_steps_per_s']:>17.3e} {r['h_cm']:>7.2f}"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
