"""Two source trees of vibrobed side by side: the soft kernel, a whole run, the event engine.

    python -m benchmarks.speed.compare_trees --old-src /path/to/old/checkout/src [--repeats 5]

Each measurement runs in a fresh worker process under one tree (``PYTHONPATH=<tree>``), the
trees alternating, ``--repeats`` times each after one warm-up (kernels compiled and cached);
it prints the medians and the ratio new/old of the medians. The worker uses only the API
that vibrobed 0.2 and 0.3 share (``vibrobed.run``, ``RunConfig``, ``Simulation``,
``ContactParameters``, ``Container``):

- **kernel**: the paper's bed (N = 100, L = 13 d0, t_c = 0.01 cs, α = 2), settled for 60 cs in the
  still box, then shaken at the run's dt in chunks of one twentieth of a period (as a run's
  series samples cut it), timed over 10 periods with nothing between the chunks [µs/step];
- **run**: ``vibrobed.run`` of the default config over 10 measured periods (no transient): the
  summary's shaking rate, observers included [µs/step];
- **generic**: as **run**, with Coulomb friction μ = 0.5 and rotation (the generic passes; dt = t_c/200,
  as the experiment ``models`` runs it) [µs/step];
- **event**: ``vibrobed.run`` with the event engine at t_c = 0.001 cs, 5 + 20 periods: the summary's
  collisions per second of shaking [events/s].
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

WORKER = r"""
import json, math, sys, time
import vibrobed
from vibrobed import ContactParameters, Container, RunConfig, Simulation

what = sys.argv[1]
if what == "kernel":
    c = RunConfig()
    p = ContactParameters.from_restitution(c.restitution, c.contact_time, c.wall_factor, c.tangential_ratio)
    shaken = Container.from_alpha(c.box_width, c.amplitude, c.alpha, c.gravity)
    n = 20 * math.ceil(shaken.period / c.dt / 20)
    cols = 12  # rows of 12 grains 0.17 mm apart, 2.1 mm above each other: no overlap, then they fall
    pos = [[(k % cols + 0.5) * c.box_width / cols, 1.2 + 2.1 * (k // cols)] for k in range(c.n_grains)]
    sim = Simulation(pos, contact=p, container=Container(c.box_width), dt=c.dt, diameter=c.diameter)
    sim.advance(int(60.0 / c.dt))  # settle
    sim.set_container(shaken, step=0)
    sim.set_dt(shaken.period / n)
    sim.advance(2 * n)  # into the shaking
    t0 = time.perf_counter()
    for _ in range(10 * 20):
        sim.advance(n // 20)
    print(json.dumps({"us_per_step": (time.perf_counter() - t0) / (10 * n) * 1e6}))
elif what == "run":
    s = vibrobed.run(RunConfig(periods=10, transient=0)).summary
    print(json.dumps({"us_per_step": 1e6 / s["steps_per_s"], "J": s["J"]}))
elif what == "generic":
    s = vibrobed.run(RunConfig(periods=10, transient=0, friction_coefficient=0.5, rotation=True, dt_fraction=200.0)).summary
    print(json.dumps({"us_per_step": 1e6 / s["steps_per_s"], "J": s["J"]}))
elif what == "event":
    s = vibrobed.run(RunConfig(engine="event", contact_time=0.001, periods=20, transient=5)).summary
    print(json.dumps({"events_per_s": s["events_per_s"], "J": s["J"]}))
"""

UNITS = {"kernel": "us_per_step", "run": "us_per_step", "generic": "us_per_step", "event": "events_per_s"}


def measure(src: str, what: str) -> dict:
    env = {**os.environ, "PYTHONPATH": src}
    r = subprocess.run([sys.executable, "-c", WORKER, what], env=env, capture_output=True, text=True, check=False)
    if r.returncode != 0:
        raise RuntimeError(f"worker {what} under {src} failed:\n{r.stderr[-2000:]}")
    return json.loads(r.stdout.strip().splitlines()[-1])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--old-src", required=True, help="the src/ folder of the tree to compare with")
    ap.add_argument("--new-src", default=str(Path(__file__).resolve().parents[2] / "src"))
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--only", default="kernel,run,event", help="comma-separated: kernel, run, generic, event")
    a = ap.parse_args(argv)
    trees = {"old": a.old_src, "new": a.new_src}
    print(f"# old: {a.old_src}\n# new: {a.new_src}\n# {a.repeats} repeats each, alternating, after one warm-up")
    for what in a.only.split(","):
        key = UNITS[what]
        for src in trees.values():
            measure(src, what)  # warm-up: compile and cache the kernels
        values = {name: [] for name in trees}
        for _ in range(a.repeats):
            for name, src in trees.items():
                values[name].append(measure(src, what)[key])
        med = {name: statistics.median(v) for name, v in values.items()}
        print(f"{what:>7} {key:>13}: old {med['old']:.4g}  new {med['new']:.4g}  new/old {med['new'] / med['old']:.3f}"
              f"   (old {', '.join(f'{v:.4g}' for v in values['old'])}; new {', '.join(f'{v:.4g}' for v in values['new'])})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
