"""A soft preparation stopped part of the way goes on from its checkpoint and ends bit-identical."""

import numpy as np
import pytest

from vibrobed import RunConfig
from vibrobed.container import Container
from vibrobed.engines.soft import preparation
from vibrobed.engines.soft.preparation import preparation_key, prepare_bed

# pair and wall friction keep contact history, so the checkpoint must carry the springs too
CFG = RunConfig(n_grains=30, width=6.0, contact_time=0.05, friction_coefficient=0.5, rotation=True,
                compaction_taps=3, periods=2, transient=0)


class Stop(Exception):
    pass


def _prepare(cfg, d):
    shaken = Container.from_alpha(cfg.box_width, cfg.amplitude, cfg.alpha, cfg.gravity)
    return prepare_bed(cfg, shaken, cfg.contact_time / cfg.dt_fraction, prepared_dir=d)


def _spy(monkeypatch, seen, stop_at=None):
    """Record (stage, calm, step) at each chance to keep a checkpoint; raise Stop after writing the one at ``stop_at``."""
    keep = preparation._Stages.keep

    def spy(self, calm=0):
        keep(self, calm)
        seen.append((self.stage, calm, self.sim.step))
        if seen[-1] == stop_at:
            raise Stop

    monkeypatch.setattr(preparation._Stages, "keep", spy)


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    seen = []
    with pytest.MonkeyPatch.context() as mp:
        _spy(mp, seen)
        bed = _prepare(CFG, tmp_path_factory.mktemp("ref"))
    return bed, seen


# stopped early in the first rest and in the rest again; between the first rest and the taps ("1 start") and
# after the taps ("2 start"); and at the last check of each rest, when it has counted one calm check of the two
# that end it
@pytest.mark.parametrize("where", ["0 early", "1 start", "2 start", "2 early", "0 last", "2 last"])
def test_a_preparation_stopped_in_any_stage_goes_on_bit_identically(reference, tmp_path, monkeypatch, where):
    bed, trace = reference
    stage, when = int(where[0]), where[2:]
    in_stage = [t for t in trace if t[0] == stage]
    stop_at = in_stage[{"start": 0, "early": 1, "last": -1}[when]]
    if when == "last":
        assert stop_at[1] == 1  # the rest ended at the next check
    monkeypatch.setattr(preparation, "PARTIAL_SECONDS", 0.0)  # every chance is taken
    _spy(monkeypatch, [], stop_at)
    with pytest.raises(Stop):
        _prepare(CFG, tmp_path)
    partial = tmp_path / f"{preparation_key(CFG)}.partial.npz"
    with np.load(partial) as z:
        assert (int(z["stage"]), int(z["calm"]), int(z["step"])) == stop_at
    monkeypatch.undo()

    went_on = _prepare(CFG, tmp_path)
    assert not partial.exists()  # removed once the settled bed is stored
    assert (tmp_path / f"{preparation_key(CFG)}.npz").exists()
    a, b = bed.engine.get_state(), went_on.engine.get_state()
    for k in ("g", "pairs", "pair_hist", "wall_hist"):
        np.testing.assert_array_equal(a[k], b[k])
    assert (went_on.h_cm0, went_on.settled, went_on.settle_time) == (bed.h_cm0, bed.settled, bed.settle_time)


def test_a_preparation_without_a_directory_keeps_no_checkpoint(tmp_path, monkeypatch):
    monkeypatch.setattr(preparation, "PARTIAL_SECONDS", 0.0)
    monkeypatch.chdir(tmp_path)
    _prepare(CFG.replace(compaction_taps=0), None)
    assert not list(tmp_path.iterdir())


def test_a_run_stopped_while_it_prepares_goes_on_from_its_own_bed(tmp_path, monkeypatch):
    import vibrobed
    from vibrobed.runner.protocol import OWN_BED_DIR

    cfg = CFG.replace(periods=3)
    whole = vibrobed.run(cfg, run_dir=tmp_path / "whole")
    assert not (tmp_path / "whole" / OWN_BED_DIR).exists()  # a finished run keeps no bed of its own

    monkeypatch.setattr(preparation, "PARTIAL_SECONDS", 0.0)
    _spy(monkeypatch, [], (2, 0, 0))  # stopped after the taps
    with pytest.raises(Stop):
        vibrobed.run(cfg, run_dir=tmp_path / "cut")
    assert (tmp_path / "cut" / OWN_BED_DIR / f"{preparation_key(cfg)}.partial.npz").exists()
    monkeypatch.undo()
    went_on = vibrobed.run(cfg, run_dir=tmp_path / "cut", resume=True)
    for k in ("J", "sigma", "h_cm", "h_cm0", "v0", "settle_time"):
        assert went_on[k] == whole[k], k
    assert not (tmp_path / "cut" / OWN_BED_DIR).exists()
