"""Do the kernels give the same bits compiled in this process as loaded from the cache?

numba compiles a fast-math kernel that another kernel calls twice: alone, and again inside its caller. In the
process that compiles them the caller runs the first copy; loaded from the cache, its own. Where the compiler
rounds the two copies differently, a run's last bits depend on whether its process compiled the kernels
(docs/reliability.md, "Determinism"). This check runs each model in a fresh process with an empty kernel cache
(every kernel compiled there), then in another that loads them all from that cache, and compares the summaries
bit for bit; it prints one line per model and exits 1 if any differs.

    python -m benchmarks.validation.cache_determinism [--models paper,verlet,hertz,...]

About 20-40 s per model on 2 cores (the compile).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile

BASE = dict(n_grains=20, width=5.0, contact_time=0.1, periods=3, transient=1, series_per_period=4, alpha=1.0, seed=0)
MODELS = {
    "paper": {},
    "verlet": {"integrator": "verlet"},
    "paper-alpha-2.5": {"alpha": 2.5},
    "coulomb-walls": {"wall_friction": 0.5},
    "friction-rotation": {"friction_coefficient": 0.5, "rotation": True, "wall_friction": 0.5},
    "hertz": {"contact_law": "hertz"},
    "polydisperse": {"diameter_spread": 0.1},
}
VALUES = ("J", "J_mm", "sigma", "h_cm", "h_cm0", "v0")

_CHILD = """
import json, sys
from vibrobed.config import RunConfig
from vibrobed.runner.protocol import run
s = run(RunConfig(**json.loads(sys.argv[1]))).summary
print(json.dumps({k: float(s[k]).hex() for k in json.loads(sys.argv[2])}))
"""


def summary_in_fresh_process(config: dict, cache_dir: str) -> dict:
    """The run's summary values (as float.hex) from a new Python process using ``cache_dir`` as the kernel cache."""
    env = dict(os.environ, NUMBA_CACHE_DIR=cache_dir)
    out = subprocess.run([sys.executable, "-c", _CHILD, json.dumps(config), json.dumps(VALUES)], env=env,
                         capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def compare(config: dict) -> tuple[dict, dict]:
    """(compiled here, loaded from the cache) summaries of one config."""
    with tempfile.TemporaryDirectory() as cache:
        return summary_in_fresh_process(config, cache), summary_in_fresh_process(config, cache)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--models", default=",".join(MODELS), help="comma-separated names of: " + ", ".join(MODELS))
    args = ap.parse_args(argv)
    bad = 0
    for name in args.models.split(","):
        cold, warm = compare({**BASE, **MODELS[name]})
        diff = [k for k in VALUES if cold[k] != warm[k]]
        bad += bool(diff)
        detail = "; ".join(f"{k} {float.fromhex(cold[k])!r} compiled, {float.fromhex(warm[k])!r} cached" for k in diff)
        print(f"{name:22s} {'differs: ' + detail if diff else 'identical'}", flush=True)
    return 1 if bad else 0


if __name__ == "__main__":
    raise SystemExit(main())
