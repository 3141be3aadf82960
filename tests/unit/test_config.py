"""Config validation: one-line errors naming the field, units at the edge, TOML round trip."""

import math

import pytest

from vibrobed import ConfigError, RunConfig
from vibrobed.config import default_toml, from_mapping, read_toml, to_toml, warnings_for


@pytest.mark.parametrize(
    "field,value",
    [
        ("restitution", 0.0), ("restitution", 1.0), ("restitution", 1.5), ("contact_time", 0.0),
        ("contact_time", -1.0), ("contact_time", math.nan), ("alpha", math.inf), ("n_grains", 0),
        ("n_grains", -3), ("n_grains", 2.5), ("amplitude", -1.0), ("periods", -1), ("transient", -2),
        ("dt_fraction", 0.0), ("width", 0.5), ("integrator", "rk4"), ("seed", "x"), ("clip_normal", 1),
        ("n_grains", True), ("contact_time", "3 kg"), ("n_grains", 10**9),
    ],
)
def test_bad_values_raise_one_line_naming_the_field(field, value):
    with pytest.raises(ConfigError) as info:
        RunConfig(**{field: value})
    msg = str(info.value)
    assert msg.startswith(field + ":")
    assert "\n" not in msg


def test_unknown_key():
    with pytest.raises(ConfigError, match="^bogus: unknown setting"):
        from_mapping({"bogus": 1})


def test_units_are_converted_once():
    c = RunConfig(contact_time="1e-4 s", amplitude="0.11 cm", gravity="10 m/s**2")
    assert c.contact_time == pytest.approx(0.01)
    assert c.amplitude == pytest.approx(1.1)
    assert c.gravity == pytest.approx(1.0)


@pytest.mark.parametrize("value", ["a", "ms", "cs", " year", "inf cs"])
def test_a_bare_unit_is_no_quantity(value):
    """pint reads a unit name alone as one of it ("a": a year); a setting must give its number."""
    with pytest.raises(ConfigError, match=r"^settle_time: cannot read .*\(a number and a unit"):
        RunConfig(settle_time=value)
    assert RunConfig(settle_time="2 s").settle_time == pytest.approx(200.0)
    assert RunConfig(settle_time=".5e3 ms").settle_time == pytest.approx(50.0)


def test_toml_roundtrip_and_default_file(tmp_path):
    c = RunConfig(contact_time=0.1, seed=7)
    p = tmp_path / "c.toml"
    p.write_text(to_toml(c))
    assert read_toml(p) == c
    p.write_text(default_toml())
    assert read_toml(p) == RunConfig()
    assert read_toml(p, alpha=1.5).alpha == 1.5


def test_missing_and_malformed_files(tmp_path):
    with pytest.raises(ConfigError, match="not found"):
        read_toml(tmp_path / "nope.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("alpha = = 2\n")
    with pytest.raises(ConfigError, match="not valid TOML"):
        read_toml(bad)


def test_warnings_for_dubious_but_legal_settings():
    assert warnings_for(RunConfig()) == []
    w = warnings_for(RunConfig(dt_fraction=17, contact_time=1.0, amplitude=0.1, periods=5))
    assert len(w) == 3  # (t_c = 2 cs with the default A0 is refused: its impacts would overlap by 1.5 d0)
    assert any("dt_fraction = 17 < 20" in x for x in w)
    assert any("overlap" in x for x in w) and any("periods" in x for x in w)


def test_tangential_resolution_warning_for_rotation_and_friction():
    from vibrobed.config import tangential_rate, warnings_for

    assert tangential_rate(RunConfig()) is None  # the paper's model: nothing to warn about
    c = RunConfig(friction_coefficient=0.5, rotation=True)
    # slip on a side wall: m/3 m_t, γ = 20 D_t m, K_t = 2/7 K m → overdamped, fastest rate 5.56 / t_c
    assert tangential_rate(c) * c.contact_time == pytest.approx(5.56, rel=1e-3)
    assert any("use dt_fraction >= 112" in w for w in warnings_for(c))
    assert not any("tangential slip" in w for w in warnings_for(c.replace(dt_fraction=200.0)))
    assert not any("tangential slip" in w for w in warnings_for(RunConfig(friction_coefficient=0.5)))  # no rotation: 1.19/t_c
    # a side walls' tangential dashpot stiffer than the paper's: rate f D_t (f = 100: 1054 cs⁻¹, 4.7 steps of t_c/50)
    # at t_c/50 it is beyond Gear-5's stable step for a dashpot (c dt = 0.21 > 0.163), refused; at t_c/70 it runs
    with pytest.raises(ConfigError, match="tangential dashpot"):
        RunConfig(wall_tangential_factor=100.0)
    fast = RunConfig(wall_tangential_factor=100.0, dt_fraction=70.0)
    assert tangential_rate(fast) == pytest.approx(100.0 * -math.log(0.9) / 0.01, rel=1e-12)
    assert any("wall_tangential_factor = 100" in w and "use dt_fraction >= 211" in w for w in warnings_for(fast))
    assert tangential_rate(RunConfig(wall_tangential_factor=10.0)) is None  # slower than the paper's walls


def test_the_step_warnings_concern_runs_that_step_only():
    # the event engine takes no step: its collisions are events (its soft preparation runs at its own t_c)
    rough = RunConfig(engine="event", friction_coefficient=0.5, rotation=True, contact_time=0.001)
    assert not any("dt_fraction" in w for w in warnings_for(rough))
    assert not any("dt_fraction" in w for w in warnings_for(rough.replace(dt_fraction=17)))
    assert any("use dt_fraction >= 112" in w for w in warnings_for(rough.replace(engine="soft")))
    # its resting rule holds grains that Coulomb friction cannot: said, and silent without the rule or the friction
    assert any("resting rule holds" in w and "--no-resting" in w for w in warnings_for(rough))
    assert not any("resting rule" in w for w in warnings_for(rough.replace(event_resting=False)))
    assert not any("resting rule" in w for w in warnings_for(RunConfig(engine="event", contact_time=0.001)))
