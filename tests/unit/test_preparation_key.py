"""The preparation key: every setting that shapes the settled bed is in it, so that runs sharing a
``prepared_dir`` (the points of a sweep) share a bed only when its preparation would be the same.

The side walls' and the bottom's Coulomb friction were missing from it: in a sweep over ``wall_friction`` every
μ_w at one (t_c, seed) started from the bed that the first of them prepared, and a run repeated alone, from its own
config, gave other numbers (docs/paper run 00c1af193c9d8ae4: h_cm0 7.251 in the sweep, 7.149 alone).
"""

from __future__ import annotations

from dataclasses import fields

import numpy as np

from vibrobed.config import RunConfig
from vibrobed.engines.soft.preparation import PREPARATION_FIELDS, preparation_key
from vibrobed.runner.protocol import Runner

# the settings that do not shape the soft engine's settled bed: the vibration, the measurement, the event engine's
# own settings (its soft preparation is the soft engine's at its preparation's t_c) and the operational ones
NOT_PREPARATION = {
    "alpha", "periods", "transient", "engine", "event_samples_per_period", "event_cap_per_period",
    "event_prepare_contact_time", "event_preparation", "event_resting", "event_tc_time", "event_core_slack",
    "moreau_steps_per_period", "moreau_tolerance", "moreau_sweeps", "moreau_prepare_contact_time",
    "cell_size", "flux_samples_per_period", "flux_frame", "field_phases", "flux_blocks", "series_per_period",
    "displacement_periods", "trajectory_every", "checkpoint_every", "max_steps",
}


def test_every_setting_is_either_in_the_preparation_key_or_known_not_to_shape_the_bed():
    names = {f.name for f in fields(RunConfig)}
    assert not set(PREPARATION_FIELDS) & NOT_PREPARATION
    assert names == set(PREPARATION_FIELDS) | NOT_PREPARATION, "classify a new setting: does it shape the settled bed?"


def test_the_walls_friction_keys_the_bed_and_leaves_the_papers_key_alone():
    base = RunConfig()
    assert preparation_key(base) == preparation_key(RunConfig(wall_friction=None, bottom_friction=None))
    keys = {preparation_key(RunConfig(wall_friction=mu)) for mu in (0.0, 0.5, float("inf"))}
    keys |= {preparation_key(RunConfig(bottom_friction=0.5)), preparation_key(base)}
    assert len(keys) == 5


def test_beds_prepared_with_other_walls_are_not_shared(tmp_path):
    """Two small beds that differ only in μ_w, prepared into one prepared_dir, are each the bed prepared alone."""
    small = dict(n_grains=20, width=5.0, settle_time=40.0, compaction_taps=2, contact_time=0.01, periods=1, transient=0)
    for mu in (0.0, 1.0):
        cfg = RunConfig(wall_friction=mu, **small)
        shared, alone = Runner(cfg), Runner(cfg)
        shared.prepare(tmp_path)
        alone.prepare(None)
        assert np.array_equal(shared.sim.positions, alone.sim.positions)
    assert len(list(tmp_path.glob("*.npz"))) == 2
