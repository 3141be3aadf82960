"""Where vibrobed's Gear-5 at dt = t_c/50 parts from LAMMPS for hertz+fric+rot (Hertz with friction and rotation).

    python -m benchmarks.studies.friction_dt_study                 # both sections
    python -m benchmarks.studies.friction_dt_study --only twobody  # needs LAMMPS (see validation/lammps_laws.py)
    python -m benchmarks.studies.friction_dt_study --only walls    # vibrobed alone

* ``twobody``: one grain onto the left (side) wall, v_n = 1, v_t = 4 mm/cs, no gravity, t_c = 0.1 cs:
  Δv_t/v_n against dt for vibrobed Gear-5, vibrobed Verlet and LAMMPS (the oblique checks of
  ``benchmarks.validation.lammps_laws --only twobody`` use the bottom wall and dt = t_c/2000).
* ``walls``: the bed of ``benchmarks.validation.lammps_laws --only beds`` (seeds 1,2,3, 20 + 180 periods) in vibrobed
  alone with the side walls' dashpot factor 1, 5 and 20 (the paper's): J for Gear-5 and Verlet
  at dt = t_c/50 and Gear-5 at t_c/200.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import sys
from concurrent.futures import ProcessPoolExecutor

from benchmarks.paper_bed import settled_bed
from benchmarks.validation.lammps_granular import contact_model
from benchmarks.validation.lammps_laws import collide, shake
from benchmarks.validation.lammps_reference import lammps_available

NAME = "hertz+fric+rot"
T_C = 0.1


def section_twobody(fractions=(50.0, 100.0, 200.0, 500.0, 2000.0)) -> None:
    print(f"\n## {NAME}, t_c = {T_C} cs: one grain onto the side wall (v_n = 1, v_t = 4 mm/cs, no gravity); "
          "Δv_t/v_n of the centre")
    print(f"{'dt':>12} {'vibrobed gear5':>15} {'vibrobed verlet':>16} {'LAMMPS':>10}")
    cm = contact_model(NAME, T_C)
    for frac in fractions:
        row = []
        for code, integ in (("vibrobed", "gear5"), ("vibrobed", "verlet"), ("lammps", "gear5")):
            row.append(collide(code, cm, "side", 1.0, tangential=4.0, dt_fraction=frac, integrator=integ)["dvt_over_vn"])
        print(f"{'t_c/' + format(frac, 'g'):>12} {row[0]:15.4f} {row[1]:16.4f} {row[2]:10.4f}", flush=True)


def _bed_job(args):
    wall_factor, integrator, fraction, seed = args
    cm = contact_model(NAME, T_C, wall_factor=wall_factor)
    bed = settled_bed(cm, T_C, seed)
    return shake("vibrobed", cm, bed, 20, 180, integrator, fraction)["J"]


def section_walls(factors=(1.0, 5.0, 20.0), seeds=(1, 2, 3), workers=2) -> None:
    print(f"\n## {NAME}, t_c = {T_C} cs, vibrobed alone: J (mean ± s.e. over seeds {','.join(map(str, seeds))}; "
          "20 + 180 periods) against the side walls' dashpot factor")
    print(f"{'wall factor':>11} {'integrator':>10} {'dt':>9} {'J':>17}   per seed")
    cases = [(wf, integ, frac) for wf in factors for integ, frac in (("gear5", 50.0), ("verlet", 50.0), ("gear5", 200.0))]
    with ProcessPoolExecutor(workers) as ex:
        js = list(ex.map(_bed_job, [c + (s,) for c in cases for s in seeds]))
    for k, (wf, integ, frac) in enumerate(cases):
        j = js[k * len(seeds):(k + 1) * len(seeds)]
        m, se = statistics.fmean(j), statistics.stdev(j) / math.sqrt(len(j))
        print(f"{wf:11g} {integ:>10} {'t_c/' + format(frac, 'g'):>9} {m:8.4f} ± {se:6.4f}   "
              + " ".join(f"{x:.3f}" for x in j), flush=True)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--only", choices=("twobody", "walls"))
    a = ap.parse_args(argv)
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    if a.only in (None, "twobody"):
        if not lammps_available():
            print("lammps is not available (pip install lammps mpich)")
            return 1
        section_twobody()
    if a.only in (None, "walls"):
        section_walls()
    return 0


if __name__ == "__main__":
    sys.exit(main())
