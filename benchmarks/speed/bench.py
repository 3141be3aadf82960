"""vibrobed speed benchmark, with LAMMPS side by side when it is importable.

    python -m benchmarks.speed.bench              # full: N = 100 (paper), scaling to 10^5, start-up
    python -m benchmarks.speed.bench --quick      # smaller sizes and fewer repeats
    python -m benchmarks.speed.bench --sizes 1000,10000 --repeats 5 --no-lammps

What it measures (all on one core, after JIT warm-up, shaking phase only, α = 2,
ε = 0.9, A0 = 1.1 mm, dt = t_c/50 rounded to whole steps per period):

1. The paper's bed, N = 100 in L = 13 d0, at t_c = 0.01 and 0.1 cs: a bed settled by
   vibrobed's protocol, then shaken; vibrobed (Gear-5 and Verlet) and LAMMPS are
   timed from the *identical* settled state, alternating, ``--repeats`` times each.
   Prints medians and the ratio of the medians.
2. Scaling: N = 10³ … 10⁵ in wider boxes at the paper's depth (L = 13 d0 · N/100),
   starting from a hexagonal bed at rest (no settling, the same for every N and code),
   timed over the same stretch of simulated time at every N (a quarter period; 0.1
   with --quick), so every N sees the same motion per grain;
   µs/step, particle-steps/s, cost per particle-step relative to N = 10³, and memory
   (traced NumPy allocations of the simulation, bytes per grain).
3. Start-up: time to the first step in a fresh process with an empty kernel cache
   (compilation) and again with the cache filled (warm start).

LAMMPS (optional): ``pip install lammps mpich`` in the same environment (see
``benchmarks/validation/lammps_reference.py``); it is never a runtime or test dependency.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
import tracemalloc

import numpy as np

import vibrobed
from benchmarks.paper_bed import A0, ALPHA, D0, EPS, G, hex_bed, settled_bed, shaking_dt
from benchmarks.validation.lammps_reference import lammps_available, run_lammps
from vibrobed import ContactParameters, Container, Simulation


def settled_paper_bed(t_c: float, seed: int = 1) -> np.ndarray:
    """The paper's bed settled with the paper's contact law at contact time ``t_c`` [cs]."""
    return settled_bed(ContactParameters.from_restitution(EPS, t_c), t_c, seed)


def time_vibrobed(positions: np.ndarray, width: float, t_c: float, steps: int, integrator: str) -> dict:
    p = ContactParameters.from_restitution(EPS, t_c)
    dt, per_period = shaking_dt(t_c)
    # memory: traced over construction and the first chunk, then tracing stops (it
    # would add ~25 us of Python overhead to every advance() call of the timing)
    tracemalloc.start()
    sim = Simulation(positions, contact=p, container=Container.from_alpha(width, A0, ALPHA, G), dt=dt, integrator=integrator)
    chunk = per_period // 20  # as a run samples its time series
    sim.advance(chunk)  # compile (cached) and warm up
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    t0 = time.perf_counter()
    done = 0
    while done < steps:
        sim.advance(chunk)
        done += chunk
    wall = time.perf_counter() - t0
    n = len(positions)
    return {"us_per_step": wall / done * 1e6, "psps": n * done / wall, "steps": done, "peak_bytes": peak, "h_cm": sim.mean_height()}


def time_lammps(positions: np.ndarray, width: float, t_c: float, steps: int) -> dict:
    r = run_lammps(len(positions), t_c, alpha=ALPHA, eps=EPS, steps=steps, settle_cs=0.0,
                   width_d0=width / D0, positions=positions)
    return {"us_per_step": r["us_per_step"], "psps": r["particle_steps_per_s"], "steps": steps, "h_cm": r["h_cm"]}


def lammps_ok(enabled: bool) -> bool:
    if not enabled:
        return False
    try:
        return lammps_available()
    except Exception:
        return False


def med(runs: list[dict], key: str) -> float:
    return statistics.median(r[key] for r in runs)


def section_paper(repeats: int, use_lammps: bool, steps: int) -> None:
    print("\n## 1. The paper's bed: N = 100, L = 13 d0, alpha = 2 (identical settled start; medians)")
    print(f"{'t_c [cs]':>9} {'code':>16} {'us/step':>9} {'particle-steps/s':>17} {'vs LAMMPS':>10}")
    for t_c in (0.01, 0.1):
        bed = settled_paper_bed(t_c)
        runs: dict[str, list[dict]] = {"vibrobed gear5": [], "vibrobed verlet": [], "LAMMPS": []}
        for _ in range(repeats):  # alternate the codes, so drifts of a shared machine hit all alike
            runs["vibrobed gear5"].append(time_vibrobed(bed, 13 * D0, t_c, steps, "gear5"))
            runs["vibrobed verlet"].append(time_vibrobed(bed, 13 * D0, t_c, steps, "verlet"))
            if use_lammps:
                runs["LAMMPS"].append(time_lammps(bed, 13 * D0, t_c, steps))
        ref = med(runs["LAMMPS"], "psps") if runs["LAMMPS"] else None
        for code, rs in runs.items():
            if not rs:
                continue
            ratio = f"{med(rs, 'psps') / ref:9.2f}x" if ref else "        -"
            print(f"{t_c:>9g} {code:>16} {med(rs, 'us_per_step'):9.3f} {med(rs, 'psps'):17.3e} {ratio:>10}")


def section_scaling(sizes: list[int], repeats: int, use_lammps: bool, lammps_max_n: int, fraction: float) -> None:
    t_c = 0.01
    scaling_steps = int(shaking_dt(t_c)[1] * fraction)
    print(f"\n## 2. Scaling: hexagonal bed at rest, then shaken; t_c = {t_c} cs, L = 13 d0 * N/100; "
          f"{scaling_steps} steps ({fraction:g} period) after the first chunk at every N (medians)")
    print(f"{'N':>7} {'code':>16} {'us/step':>10} {'particle-steps/s':>17} {'ns/particle-step':>17} "
          f"{'vs N=1000':>10} {'bytes/grain':>12} {'vs LAMMPS':>10}")
    base: dict[str, float] = {}
    for n in sizes:
        width = 13 * D0 * n / 100
        bed = hex_bed(n, width)
        steps = scaling_steps  # the same simulated time at every N: the same physics per grain
        rows = {}
        for integ in ("gear5", "verlet"):
            rows[f"vibrobed {integ}"] = [time_vibrobed(bed, width, t_c, steps, integ) for _ in range(repeats)]
        if use_lammps and n <= lammps_max_n:
            rows["LAMMPS"] = [time_lammps(bed, width, t_c, steps) for _ in range(max(1, repeats if n <= 10_000 else 1))]
        ref = med(rows["LAMMPS"], "psps") if "LAMMPS" in rows else None
        for code, rs in rows.items():
            ns = 1e9 / med(rs, "psps")
            if n == 1000 or code not in base:
                base.setdefault(code, ns)
            rel = ns / base[code]
            mem = f"{med(rs, 'peak_bytes') / n:12.0f}" if "peak_bytes" in rs[0] else f"{'-':>12}"
            ratio = f"{med(rs, 'psps') / ref:9.2f}x" if ref and code != "LAMMPS" else f"{'-':>10}"
            print(f"{n:>7} {code:>16} {med(rs, 'us_per_step'):10.2f} {med(rs, 'psps'):17.3e} {ns:17.2f} "
                  f"{rel:9.2f}x {mem} {ratio:>10}")


_STARTUP = """
import time
t0 = time.perf_counter()
import vibrobed
from vibrobed import ContactParameters, Container, Simulation
p = ContactParameters.from_restitution(0.9, 0.01)
s = Simulation([[5.0, 1.0], [7.1, 1.0]], contact=p, container=Container.from_alpha(26.0, 1.1, 2.0, 1.0), dt=2e-4)
s.advance(10)
s2 = Simulation([[5.0, 1.0], [7.1, 1.0]], contact=p, container=Container(26.0), dt=2e-4, integrator="verlet")
s2.advance(10)
print(time.perf_counter() - t0)
"""


def section_startup() -> None:
    print("\n## 3. Start-up: a fresh process until both integrators have stepped")
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        cold = float(subprocess.run([sys.executable, "-c", _STARTUP], env=env, capture_output=True, text=True, check=True).stdout)
        warm = [float(subprocess.run([sys.executable, "-c", _STARTUP], env=env, capture_output=True, text=True, check=True).stdout)
                for _ in range(3)]
    print(f"  first compile (empty cache): {cold:.2f} s")
    print(f"  warm start (cached kernels), median of 3: {statistics.median(warm):.2f} s")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="sizes up to 10^4, 3 repeats, shorter timings")
    ap.add_argument("--sizes", help="comma-separated N for the scaling section")
    ap.add_argument("--repeats", type=int)
    ap.add_argument("--no-lammps", action="store_true")
    ap.add_argument("--lammps-max-n", type=int, default=10_000, help="largest N to time LAMMPS at (default 10^4)")
    ap.add_argument("--skip", default="", help="comma-separated sections to skip: paper,scaling,startup")
    a = ap.parse_args(argv)
    repeats = a.repeats or (3 if a.quick else 5)
    sizes = [int(s) for s in a.sizes.split(",")] if a.sizes else ([1000, 10_000] if a.quick else [1000, 10_000, 100_000])
    use_lammps = lammps_ok(not a.no_lammps)
    skip = set(a.skip.split(",")) if a.skip else set()
    for integ in ("gear5", "verlet"):  # compile (or load) the kernels outside any timing or memory trace
        time_vibrobed(hex_bed(20, 26.0), 26.0, 0.01, 100, integ)
    print(f"# vibrobed {vibrobed.__version__} benchmark — {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} cores, Python {platform.python_version()}, numpy {np.__version__}")
    print(f"# LAMMPS: {'yes, side by side' if use_lammps else 'not available (pip install lammps mpich)'}")
    if "startup" not in skip:
        section_startup()
    if "paper" not in skip:
        section_paper(repeats, use_lammps, steps=20_000 if a.quick else 60_000)
    if "scaling" not in skip:
        section_scaling(sizes, max(1, repeats // 2), use_lammps, a.lammps_max_n, 0.1 if a.quick else 0.25)
    return 0


if __name__ == "__main__":
    sys.exit(main())
