"""Compare two full reproductions point by point: did an engine change alter the physics?

    git worktree add /tmp/v01 cbec756        # the reproduction made by vibrobed 0.1.0
    python -m benchmarks.validation.compare_reproductions /tmp/v01/docs/paper docs/paper

Runs of two engine versions are not bit-identical (the order of floating-point
operations differs, and the dynamics are chaotic), so they are compared statistically:
for every point (t_c, α, wall factor) the seed means of J, σ and h_cm, and
z = (new − old) / sqrt(se_old² + se_new²) with se = s.d./sqrt(seeds). With 3 seeds z
follows roughly a t distribution with ~4 degrees of freedom (|z| > 2.8 in 5 % of the
points by chance). Also the speed of the shaking phase (steps/s, new over old).
"""

from __future__ import annotations

import argparse
import csv
import math
import statistics
import sys
from collections import defaultdict
from pathlib import Path

SWEEPS = ("fig1", "fig2", "fig3", "fig4", "walls")
QUANTITIES = ("J", "sigma", "h_cm")


def load(root: Path) -> dict[tuple, dict[int, dict]]:
    """{(t_c, alpha, wall_factor): {seed: row}} over all sweeps (shared runs once)."""
    points: dict[tuple, dict[int, dict]] = defaultdict(dict)
    for name in SWEEPS:
        f = root / name / "sweep.csv"
        if not f.exists():
            continue
        with f.open() as fh:
            for row in csv.DictReader(fh):
                if row.get("status") != "ok":
                    continue
                key = (float(row["contact_time"]), float(row.get("alpha") or 2.0), float(row.get("wall_factor") or 20.0))
                points[key][int(row["seed"])] = {k: float(row[k]) for k in (*QUANTITIES, "steps_per_s")}
    return points


def mean_se(values: list[float]) -> tuple[float, float]:
    m = statistics.fmean(values)
    return m, (statistics.stdev(values) / math.sqrt(len(values)) if len(values) > 1 else 0.0)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("old", type=Path, help="the older reproduction's directory (holding fig1/sweep.csv, ...)")
    ap.add_argument("new", type=Path, help="the newer one's")
    a = ap.parse_args(argv)
    old, new = load(a.old), load(a.new)
    keys = sorted(set(old) & set(new))
    if not keys:
        print("no points in common")
        return 1
    print(f"{len(keys)} points in common ({a.old} -> {a.new})")
    worst = []
    for q in QUANTITIES:
        zs = []
        for k in keys:
            mo, so = mean_se([r[q] for r in old[k].values()])
            mn, sn = mean_se([r[q] for r in new[k].values()])
            se = math.hypot(so, sn)
            z = (mn - mo) / se if se > 0 else (0.0 if mn == mo else math.inf)
            zs.append(z)
            worst.append((abs(z), q, k, mo, mn, se))
        az = [abs(z) for z in zs]
        print(f"  {q:6s} |z| < 2 at {sum(z < 2 for z in az)}/{len(az)} points, < 3 at {sum(z < 3 for z in az)}; "
              f"max |z| {max(az):.2f}; mean z {statistics.fmean(zs):+.2f}")
    print("  largest differences:")
    for z, q, k, mo, mn, se in sorted(worst, reverse=True)[:5]:
        print(f"    {q:6s} t_c={k[0]:g} alpha={k[1]:g} wall={k[2]:g}: {mo:.4g} -> {mn:.4g} (combined s.e. {se:.2g}, |z| = {z:.1f})")
    by_tc = defaultdict(list)
    for k in keys:
        ro = statistics.fmean(r["steps_per_s"] for r in old[k].values())
        rn = statistics.fmean(r["steps_per_s"] for r in new[k].values())
        by_tc[k[0]].append(rn / ro)
    print("  shaking-phase speed, new / old (median over the points of each t_c):")
    print("    " + ", ".join(f"t_c={t:g}: {statistics.median(v):.2f}x" for t, v in sorted(by_tc.items())))
    return 0


if __name__ == "__main__":
    sys.exit(main())
