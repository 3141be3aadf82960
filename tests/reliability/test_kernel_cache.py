"""A run gives the same bits whether its process compiled the kernels or loaded them from the cache.

numba compiles a fast-math kernel that another kernel calls twice, alone and again inside its caller, and the
caller runs the first copy in the process that compiled it and its own when loaded from the cache. A product of
three loop constants in ``forces.wall_forces`` was rounded one way in one copy and the other way in the other on
an AMD EPYC machine (v0 ...632912 against ...631951 for the config below), so the first runs of a sweep with an
empty cache differed from later ones in their last bits. The check needs a cache of its own: the suite's may be
warm already.
"""

import json
import os
import subprocess
import sys

CONFIG = dict(n_grains=20, width=5.0, contact_time=0.1, periods=3, transient=1, series_per_period=4, alpha=1.0, seed=0)
VALUES = ("J", "J_mm", "sigma", "h_cm", "h_cm0", "v0")
CHILD = """
import json, sys
from vibrobed.config import RunConfig
from vibrobed.runner.protocol import run
s = run(RunConfig(**json.loads(sys.argv[1]))).summary
print(json.dumps({k: float(s[k]).hex() for k in json.loads(sys.argv[2])}))
"""


def _summary(cache_dir) -> dict:
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache_dir))
    out = subprocess.run([sys.executable, "-c", CHILD, json.dumps(CONFIG), json.dumps(VALUES)], env=env,
                         capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_kernels_compiled_in_the_process_and_loaded_from_the_cache_give_the_same_bits(tmp_path):
    compiled = _summary(tmp_path)  # an empty cache: every kernel is compiled in this process
    assert any(tmp_path.rglob("*.nbc"))
    cached = _summary(tmp_path)  # every kernel loaded from the cache the first process wrote
    assert cached == compiled
