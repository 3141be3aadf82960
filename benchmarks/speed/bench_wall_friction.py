"""The cost of Coulomb walls in the soft engine, side by side with the paper's walls.

    python -m benchmarks.speed.bench_wall_friction                  # 5 repeats, 100 000 steps each
    python -m benchmarks.speed.bench_wall_friction --repeats 3 --steps 50000

On the paper's bed (benchmarks/paper_bed.py: N = 100, L = 13 d0, α = 2, ε = 0.9) at t_c = 0.01 cs, Gear-5,
shaking phase only, one thread, after JIT warm-up; medians of ``--repeats``, the cases alternating inside
every repeat so that a shared machine's drifts hit all alike. Cases, each from the same settled bed:

1. the paper's model (viscous pairs, the paper's walls: the vectorised pass of both);
2. the paper's pairs with Coulomb walls (μ_w = 0.5 at the side walls and the bottom): the fast pair pass
   beside the generic wall pass with its per grain and wall history;
3. pair friction and rotation with the paper's viscous walls (``wall_friction = bottom_friction = inf``);
4. the same with Coulomb walls (μ = μ_w = 0.5): the walls following the pairs, as before the setting existed.

The ratios 2/1 and 4/3 are what Coulomb walls cost. Timed twice: (a) the settled bed in a still box (every
case integrates the same contacts, no list rebuilds: the cost per contact evaluation), (b) shaken (each case's
own dynamics: the number of wall contacts, printed beside, differs).
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("NUMBA_NUM_THREADS", "1")

from benchmarks.paper_bed import A0, ALPHA, EPS, WIDTH, G, settled_bed, shaking_dt  # noqa: E402

T_C = 0.01
CASES = {
    "paper walls, viscous pairs": {},
    "Coulomb walls, viscous pairs": dict(wall_friction=0.5, bottom_friction=0.5),
    "viscous walls, friction + rotation": dict(friction=0.5, rotation=True, wall_friction=math.inf,
                                               bottom_friction=math.inf),
    "Coulomb walls, friction + rotation": dict(friction=0.5, rotation=True),
}


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--steps", type=int, default=100_000)
    args = ap.parse_args(argv)
    from vibrobed import Container, Simulation
    from vibrobed.contact.model import ContactModel

    bed = settled_bed(ContactModel(restitution=EPS, contact_time=T_C), T_C)
    dt, nper = shaking_dt(T_C)
    chunk = nper // 20
    for still in (True, False):
        sims = {}
        for name, kw in CASES.items():
            m = ContactModel(restitution=EPS, contact_time=T_C, **kw)
            box = Container(WIDTH) if still else Container.from_alpha(WIDTH, A0, ALPHA, G)
            sims[name] = Simulation(bed, contact=m, container=box, dt=dt)
            sims[name].advance(chunk)  # compile (cached) and warm up
        times = {n: [] for n in CASES}
        walls = {n: [] for n in CASES}
        for _ in range(args.repeats):
            for name, sim in sims.items():
                t0 = time.perf_counter()
                done = 0
                while done < args.steps:
                    st = sim.advance(chunk)
                    done += chunk
                    walls[name].append(st.wall_contacts)
                times[name].append((time.perf_counter() - t0) / done * 1e6)
        med = {n: statistics.median(v) for n, v in times.items()}
        print(f"# ({'a' if still else 'b'}) {'still box' if still else 'shaken'}: Coulomb walls against the paper's "
              f"walls, t_c = {T_C} cs, N = {len(bed)}, {args.steps} steps x {args.repeats} repeats, medians (us/step)")
        for name in CASES:
            print(f"  {name:38s} {med[name]:8.3f} us/step   wall contacts {statistics.mean(walls[name]):5.1f}")
        names = list(CASES)
        print(f"  ratio Coulomb/paper walls, viscous pairs:       {med[names[1]] / med[names[0]]:.3f}")
        print(f"  ratio Coulomb/viscous walls, friction+rotation: {med[names[3]] / med[names[2]]:.3f}")


if __name__ == "__main__":
    main()
