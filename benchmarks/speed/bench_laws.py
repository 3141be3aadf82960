"""Speed of vibrobed's contact laws, side by side with LAMMPS (and with an older vibrobed).

    python -m benchmarks.speed.bench_laws                        # 5 repeats, 100 000 steps each
    python -m benchmarks.speed.bench_laws --repeats 3 --steps 50000
    python -m benchmarks.speed.bench_laws --old-src /path/to/old/checkout/src   # before/after of the paper model

All on the paper's bed (N = 100, L = 13 d0, α = 2, ε = 0.9, A0 = 1.1 mm) at t_c = 0.01 cs,
dt = t_c/50 rounded to whole steps per period, shaking phase only, single-threaded
(OMP/NUMBA threads = 1), after JIT warm-up; medians of ``--repeats`` with the codes
alternating inside every repeat, so that drifts of a shared machine hit all alike.

1. The paper's model (linear, viscous, Gear-5): vibrobed now, an older vibrobed
   (``--old-src``: its ``src`` directory, run in a subprocess with PYTHONPATH pointing
   there, the same bed from an .npz), LAMMPS ``pair gran/hooke`` and LAMMPS
   ``pair granular`` with the same model (hooke / linear_nohistory / velocity damping).
2. Each new law vs LAMMPS ``pair granular`` with the same model (the mapping of
   ``benchmarks/validation/lammps_laws.py``), each from its own bed settled by vibrobed with that law;
   walton_braun has no LAMMPS counterpart (vibrobed only).
3. The cost of friction history and rotation (vibrobed, generic path): linear with
   friction (μ = 0.5), with rotation, with both, vs plain linear through the generic
   path; plain equal disks take the vectorised paper path, so the generic plain linear
   is reached by passing every grain's diameter (= d0, the polydisperse code path, which
   also does the per-pair mass and radius arithmetic). Timed twice: (a) the settled bed
   in a still container (every case integrates the same contacts, no list rebuilds: the
   cost per contact evaluation), (b) shaken (each case's own dynamics: the number of
   contacts and of list rebuilds differ, printed beside). The increments printed under
   each table are differences of medians between the cases named.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np  # noqa: E402

# no vibrobed at module level: the --worker mode imports this module under an older vibrobed
from benchmarks.paper_bed import A0, ALPHA, D0, EPS, WIDTH, G, settled_bed, shaking_dt  # noqa: E402

REPO = Path(__file__).resolve().parents[2]  # the worker runs as ``python -m`` from here
T_C = 0.01


def time_vibrobed(bed, contact, steps: int, diameters=None, still: bool = False, stats: dict | None = None) -> float:
    """µs/step of vibrobed (Gear-5) shaking ``bed`` with ``contact`` (a ContactModel or the
    paper's ContactParameters; the latter works with older vibrobeds too). ``still``: the
    container at rest (the settled bed stays put: the same contacts for every model, no
    list rebuilds). ``stats`` receives the list rebuilds per 1000 steps and the mean
    number of contacts at the chunk ends (where the engine reports them)."""
    from vibrobed import Container, Simulation  # noqa: PLC0415

    dt, nper = shaking_dt(T_C)
    kw = {} if diameters is None else {"diameters": diameters}
    box = Container(WIDTH) if still else Container.from_alpha(WIDTH, A0, ALPHA, G)
    sim = Simulation(bed, contact=contact, container=box, dt=dt, **kw)
    chunk = nper // 20  # as a run samples its time series
    sim.advance(chunk)  # compile (cached) and warm up
    rebuilds, contacts, chunks = 0, 0, 0
    t0 = time.perf_counter()
    done = 0
    while done < steps:
        st = sim.advance(chunk)
        done += chunk
        if stats is not None:
            rebuilds += getattr(st, "rebuilds", 0)
            contacts += getattr(st, "contacts", 0)
            chunks += 1
    us = (time.perf_counter() - t0) / done * 1e6
    if stats is not None:
        stats["rebuilds_per_1000"] = 1000.0 * rebuilds / done
        stats["contacts"] = contacts / max(chunks, 1)
    return us


def _worker(argv) -> int:
    """Subprocess entry: time the paper's model with whatever vibrobed is importable."""
    bed_file, steps = argv[0], int(argv[1])
    from vibrobed import ContactParameters  # noqa: PLC0415

    bed = np.load(bed_file)["positions"]
    us = time_vibrobed(bed, ContactParameters.from_restitution(EPS, T_C), steps)
    import vibrobed  # noqa: PLC0415

    print(json.dumps({"us_per_step": us, "file": vibrobed.__file__}))
    return 0


def time_old(old_src: str, bed_file: str, steps: int) -> float:
    env = {**os.environ, "PYTHONPATH": old_src}
    out = subprocess.run([sys.executable, "-m", "benchmarks.speed.bench_laws", "--worker", bed_file, str(steps)],
                         env=env, cwd=REPO, capture_output=True, text=True, check=True).stdout
    r = json.loads(out.strip().splitlines()[-1])
    if not r["file"].startswith(str(Path(old_src).resolve())) and not r["file"].startswith(old_src):
        raise RuntimeError(f"the old-engine worker imported {r['file']}, not {old_src}")
    return r["us_per_step"]


def time_lammps_hooke(bed, steps: int) -> float:
    from benchmarks.validation.lammps_reference import run_lammps  # noqa: PLC0415

    r = run_lammps(len(bed), T_C, alpha=ALPHA, eps=EPS, steps=steps, settle_cs=0.0, width_d0=WIDTH / D0, positions=bed)
    return r["us_per_step"]


def time_lammps_granular(bed, cm, steps: int) -> float:
    from benchmarks.validation.lammps_granular import LammpsBed  # noqa: PLC0415

    dt, _ = shaking_dt(T_C)
    b = LammpsBed(cm, bed, None, None, width=WIDTH, dt=dt, alpha=ALPHA)
    t0 = time.perf_counter()
    b.advance(steps)
    us = (time.perf_counter() - t0) / steps * 1e6
    b.close()
    return us


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv and argv[0] == "--worker":
        return _worker(argv[1:])
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--steps", type=int, default=100_000, help="timed steps per measurement")
    ap.add_argument("--old-src", help="src/ of an older vibrobed checkout, for the before/after of the paper model")
    ap.add_argument("--skip", default="", help="comma-separated sections to skip: paper,laws,cost")
    a = ap.parse_args(argv)
    skip = set(filter(None, a.skip.split(",")))

    import vibrobed  # noqa: PLC0415
    from benchmarks.validation.lammps_granular import MODELS, contact_model  # noqa: PLC0415
    from benchmarks.validation.lammps_reference import lammps_available  # noqa: PLC0415
    from vibrobed import ContactParameters  # noqa: PLC0415
    from vibrobed.contact.model import ContactModel  # noqa: PLC0415

    use_lammps = lammps_available()
    dt, nper = shaking_dt(T_C)
    print(f"# vibrobed {vibrobed.__version__} ({Path(vibrobed.__file__).parent}) — {platform.processor() or platform.machine()},"
          f" {os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f}, Python {platform.python_version()}")
    print(f"# t_c = {T_C} cs, dt = {dt:.6g} cs ({nper} steps/period), {a.steps} timed steps, median of {a.repeats}, "
          f"1 thread each; LAMMPS {'yes' if use_lammps else 'not available'}")
    med = statistics.median

    if "paper" not in skip:
        bed = settled_bed(ContactParameters.from_restitution(EPS, T_C), T_C)
        p = ContactParameters.from_restitution(EPS, T_C)
        rows: dict[str, list[float]] = {"vibrobed (this)": []}
        with tempfile.TemporaryDirectory() as tmp:
            bed_file = os.path.join(tmp, "bed.npz")
            np.savez(bed_file, positions=bed)
            if a.old_src:
                rows[f"vibrobed old ({a.old_src})"] = []
                time_old(a.old_src, bed_file, 2000)  # compile its kernels into its own cache
            if use_lammps:
                rows["LAMMPS gran/hooke"] = []
                rows["LAMMPS granular hooke"] = []
            time_vibrobed(bed, p, 2000)
            for _ in range(a.repeats):
                rows["vibrobed (this)"].append(time_vibrobed(bed, p, a.steps))
                if a.old_src:
                    rows[f"vibrobed old ({a.old_src})"].append(time_old(a.old_src, bed_file, a.steps))
                if use_lammps:
                    rows["LAMMPS gran/hooke"].append(time_lammps_hooke(bed, a.steps))
                    rows["LAMMPS granular hooke"].append(time_lammps_granular(bed, ContactModel(
                        restitution=EPS, contact_time=T_C), a.steps))
        ref = med(rows["LAMMPS gran/hooke"]) if use_lammps else None
        this = med(rows["vibrobed (this)"])
        print("\n## 1. The paper's model (linear, viscous, Gear-5), identical settled bed")
        print(f"{'code':>44} {'us/step':>9} {'runs (us/step)':>36} {'LAMMPS gran/hooke / code':>25} {'code / this':>12}")
        for code, us in rows.items():
            r = f"{ref / med(us):24.2f}x" if ref else f"{'-':>25}"
            print(f"{code:>44} {med(us):9.3f} {' '.join(f'{x:.3f}' for x in us):>36} {r} {med(us) / this:11.2f}x")
        sys.stdout.flush()

    if "laws" not in skip:
        print("\n## 2. New laws vs LAMMPS pair granular with the same model (each from its own settled bed)")
        print(f"{'model':>16} {'vibrobed us/step':>17} {'LAMMPS us/step':>15} {'LAMMPS / vibrobed':>18}   runs vibrobed | LAMMPS")
        names = list(MODELS) + ["walton_braun"]
        for name in names:
            cm = contact_model(name, T_C) if name in MODELS else ContactModel(law="walton_braun", restitution=EPS,
                                                                               contact_time=T_C)
            bed = settled_bed(cm, T_C)
            time_vibrobed(bed, cm, 2000)
            v, lm = [], []
            for _ in range(a.repeats):
                v.append(time_vibrobed(bed, cm, a.steps))
                if use_lammps and name in MODELS:
                    lm.append(time_lammps_granular(bed, cm, a.steps))
            ratio = f"{med(lm) / med(v):17.2f}x" if lm else f"{'(no LAMMPS law)':>18}"
            lcol = f"{med(lm):15.3f}" if lm else f"{'-':>15}"
            print(f"{name:>16} {med(v):17.3f} {lcol} {ratio}   {' '.join(f'{x:.3f}' for x in v)} | "
                  f"{' '.join(f'{x:.3f}' for x in lm)}")
            sys.stdout.flush()

    if "cost" not in skip:
        bed = settled_bed(ContactParameters.from_restitution(EPS, T_C), T_C)
        n = len(bed)
        eq = np.full(n, D0)
        cases = [
            ("linear, paper path", ContactModel(restitution=EPS, contact_time=T_C), None),
            ("linear, generic (diameters given)", ContactModel(restitution=EPS, contact_time=T_C), eq),
            ("linear + friction", ContactModel(restitution=EPS, contact_time=T_C, friction=0.5), None),
            ("linear + rotation", ContactModel(restitution=EPS, contact_time=T_C, rotation=True), None),
            ("linear + friction + rotation", ContactModel(restitution=EPS, contact_time=T_C, friction=0.5,
                                                          rotation=True), None),
        ]
        for _, cm, d in cases:
            time_vibrobed(bed, cm, 2000, diameters=d)
        for still in (True, False):
            runs = {c[0]: [] for c in cases}
            st = {c[0]: {} for c in cases}
            for _ in range(a.repeats):
                for label, cm, d in cases:
                    runs[label].append(time_vibrobed(bed, cm, a.steps, diameters=d, still=still, stats=st[label]))
            base = med(runs["linear, generic (diameters given)"])
            what = ("the settled bed at rest (container still: the same contacts for every case, no list rebuilds)"
                    if still else "shaken at α = 2 (the dynamics, and with them contacts and rebuilds, differ per case)")
            print(f"\n## 3{'a' if still else 'b'}. Cost of friction history and rotation (vibrobed Gear-5, paper bed): {what}")
            print(f"{'case':>36} {'us/step':>9} {'ns/particle-step':>17} {'vs generic linear':>18} "
                  f"{'extra ns/particle-step':>23} {'contacts':>9} {'rebuilds/1000 steps':>20}")
            for label, us in runs.items():
                m = med(us)
                print(f"{label:>36} {m:9.3f} {m * 1e3 / n:17.2f} {m / base:17.2f}x {(m - base) * 1e3 / n:23.2f} "
                      f"{st[label]['contacts']:9.1f} {st[label]['rebuilds_per_1000']:20.2f}")
            m = {k: med(v) for k, v in runs.items()}
            for what_, x, y in (("friction, vs the paper path", "linear + friction", "linear, paper path"),
                                ("rotation, with friction on", "linear + friction + rotation", "linear + friction"),
                                ("friction history, with rotation on", "linear + friction + rotation", "linear + rotation"),
                                ("friction + rotation, vs the paper path", "linear + friction + rotation",
                                 "linear, paper path")):
                print(f"   cost of {what_:>40}: {(m[x] - m[y]) * 1e3 / n:6.2f} ns/particle-step ({m[x] / m[y]:.2f}x)")
            sys.stdout.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main())
