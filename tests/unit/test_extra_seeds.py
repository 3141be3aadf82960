"""Seeds added at some points only (the settled reproduction's rounds), and which points feed a claim part."""

import json

import pytest

from vibrobed.config import ConfigError
from vibrobed.reproduction.adaptive import add_seeds, feeds
from vibrobed.study.sweep import SweepSpec, gather, load_spec, point_label, write_spec

BASE = dict(n_grains=20, width=5.0, periods=2, transient=1)


def _spec(**kw):
    return SweepSpec("s", BASE, {"contact_time": [0.222, 0.1], "alpha": [1.0, 2.0]}, (0, 1, 2), **kw)


def test_extra_seeds_run_only_where_asked_and_the_seed_axis_is_the_union():
    spec = add_seeds(_spec(), [{"contact_time": 0.1, "alpha": 2.0}], 6)
    assert spec.seeds_at({"contact_time": 0.1, "alpha": 2.0}) == [0, 1, 2, 3, 4, 5]
    assert spec.seeds_at({"contact_time": 0.222, "alpha": 2.0}) == [0, 1, 2]
    points = list(spec.points())
    assert len(points) == 4 * 3 + 3  # three more runs, at one point
    assert spec.axis("seed") == [0, 1, 2, 3, 4, 5]
    assert {c["seed"] for c, _ in points if c["contact_time"] == 0.222} == {0, 1, 2}
    again = add_seeds(spec, spec.grid_points(), 6)  # raising to a count: the point that has 6 gets none
    assert again.seeds_at({"contact_time": 0.1, "alpha": 2.0}) == [0, 1, 2, 3, 4, 5]
    assert again.seeds_at({"contact_time": 0.222, "alpha": 1.0}) == [0, 1, 2, 3, 4, 5]


def test_extra_seeds_survive_the_spec_file_and_unasked_seeds_are_not_missing(tmp_path):
    spec = add_seeds(_spec(), [{"contact_time": 0.1, "alpha": 1.0}], 5)
    write_spec(spec, tmp_path / "s", tmp_path / "runs")
    back = load_spec(tmp_path / "s")
    assert back.extra_seeds == spec.extra_seeds and back.axis("seed") == [0, 1, 2, 3, 4]
    ds = gather(tmp_path / "s", back)  # nothing has run
    st = ds["status"]
    assert (st.sel(contact_time=0.1, alpha=1.0) == "missing").all()
    assert (st.sel(contact_time=0.222, alpha=1.0, seed=[3, 4]) == "not asked").all()
    assert int((st == "missing").sum()) == 4 * 3 + 2


def test_a_spec_needs_some_seed_and_extra_seeds_are_checked():
    with pytest.raises(ConfigError, match="seeds"):
        SweepSpec("s", BASE, {"alpha": [1.0]}, ())
    with pytest.raises(ConfigError, match="seeds"):
        SweepSpec("s", BASE, {"alpha": [1.0]}, (), extra_seeds={point_label({"alpha": 1.0}): [-1]})
    only = SweepSpec("s", BASE, {"alpha": [1.0, 2.0]}, (), extra_seeds={point_label({"alpha": 2.0}): [4, 7]})
    assert [(c["alpha"], c["seed"]) for c, _ in only.points()] == [(2.0, 4), (2.0, 7)]


def test_point_labels_ignore_the_seed_and_the_key_order():
    assert point_label({"alpha": 2.0, "contact_time": 0.1, "seed": 4}) == point_label({"contact_time": 0.1, "alpha": 2.0})
    assert json.loads(point_label({"alpha": 2.0})) == {"alpha": 2.0}


@pytest.mark.parametrize("part, coords, fed", [
    ("large t_c = 0.141", {"contact_time": 0.141, "alpha": 1.0}, True),
    ("large t_c = 0.141", {"contact_time": 0.1, "alpha": 1.0}, False),
    ("t_c = 0.222: lower half convects", {"contact_time": 0.222}, True),
    ("t_c = 0.222: lower half convects", {"contact_time": 0.1}, False),
    ("σ(t_c = 0.00316) > 3", {"contact_time": 0.00316}, True),
    ("σ(t_c = 0.00316) > 3", {"contact_time": 0.00562}, False),
    ("σ = 1 where J rises sharply", {"contact_time": 0.0562}, True),  # a trend: every point
    ("(a) rise with α", {"contact_time": 0.0316, "alpha": 5.0}, True),
    ("t_c = 0.222", {"wall_factor": 1.0, "contact_time": 0.222}, True),  # both wall factors of that t_c
    ("σ = 1 where J rises sharply", {"contact_time": 0.001}, False),  # the realistic t_c feeds no claim
])
def test_feeds(part, coords, fed):
    assert feeds(part, coords) is fed
