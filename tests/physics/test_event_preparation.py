"""The event engine's own preparation (event_preparation = "hard"): a resting, overlap-free bed as dense as the
soft engine's, where the resting rule alone from the pour freezes a loose one.

Bounds (N = 100 in the paper's box, 13 d0 wide): the densest bed, hexagonal rows of 13 and 12 disks, has its
centre of mass at d0/2 + (√3/2) d0 · 3.48 = 7.03 mm; the soft preparations of seeds 0-9 lie at 7.04-7.44 mm
(benchmarks/results/event_engine/hard_preparation.txt), and beds that the resting rule froze where they landed,
with no TC-alone stage, at 7.50-8.16 mm. A hard bed below 7.45 mm is therefore as compacted as a soft one.
"""

import math

import numpy as np
import pytest

from vibrobed.config import RunConfig
from vibrobed.container import Container
from vibrobed.engines.event import kind as event
from vibrobed.engines.event.kind import hard_preparation
from vibrobed.runner.protocol import run

CRYSTAL_H = 1.0 + math.sqrt(3.0) * 348 / 100  # rows 13, 12, ... of d0 = 2 mm: mean row index 3.48


def _config(seed: int, **kw) -> RunConfig:
    return RunConfig(engine="event", contact_time=0.001, alpha=2.0, seed=seed, event_preparation="hard", **kw)


@pytest.mark.parametrize("seed", [0, 3])
def test_the_hard_bed_rests_without_overlaps_and_is_compacted(seed):
    c = _config(seed)
    bed = hard_preparation(c)
    assert bed.settled and bed.engine.kinetic_energy() == 0.0 and bed.engine.resting_now == c.n_grains
    pos = bed.rest_positions
    d = np.hypot(*(pos[:, None, :] - pos[None, :, :]).transpose(2, 0, 1))[np.triu_indices(c.n_grains, 1)]
    core = c.diameter * (1.0 - c.event_core_slack)
    assert d.min() >= core * (1.0 - 1e-9)  # hard disks: the pairs are at least a core diameter apart
    assert np.all(pos[:, 1] >= 0.5 * core * (1.0 - 1e-9))
    assert CRYSTAL_H - 1e-6 <= bed.h_cm0 < 7.45


def test_a_run_prepared_by_the_event_engine_is_keyed_apart_and_records_its_preparation():
    soft, hard = _config(0, periods=2, transient=0).replace(event_preparation="soft"), _config(0, periods=2, transient=0)
    assert soft.key() != hard.key()
    res = run(hard)
    assert res.config.event_preparation == "hard" and math.isfinite(res.summary["h_cm0"])
    shaken = Container.from_alpha(hard.box_width, hard.amplitude, hard.alpha, hard.gravity)
    again = event.prepare(hard, shaken, shaken.period / 100)
    assert again.h_cm0 == res.summary["h_cm0"]  # the preparation is a function of the config (its seed)
