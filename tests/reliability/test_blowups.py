"""Numerical safety: NaN, a grain through a wall or the bottom, and excessive overlap are
each detected and reported with time, step and grain."""

import math

import numpy as np
import pytest

from vibrobed import ContactParameters, Container, Simulation, SimulationError

P = ContactParameters.from_restitution(0.9, 0.01)
DT = 0.01 / 50


def _sim(pos, vel, **kw):
    return Simulation(pos, vel, contact=P, container=Container(26.0), dt=DT, gravity=0.0, **kw)


@pytest.mark.parametrize("integrator", ["gear5", "verlet"])
def test_nan_detected(integrator):
    sim = _sim([[5.0, 5.0], [10.0, 5.0], [15.0, 5.0]], None, integrator=integrator)
    sim.advance(10)
    sim.g[1, 1, 2] = math.nan  # a NaN velocity of grain 2
    with pytest.raises(SimulationError) as e:
        sim.advance(100)
    err = e.value
    assert err.code == 1 and err.grain == 2 and err.step == 11
    assert err.time == pytest.approx(11 * DT)
    assert "NaN" in str(err) and "grain 2" in str(err) and "step 11" in str(err)


@pytest.mark.parametrize("integrator", ["gear5", "verlet"])
def test_through_side_wall(integrator):
    # 1e4 mm/cs moves 2 mm in one step: straight through the left wall
    sim = _sim([[10.0, 5.0], [1.5, 9.0]], [[0, 0], [-1e4, 0]], integrator=integrator)
    with pytest.raises(SimulationError) as e:
        sim.advance(50)
    assert e.value.code == 2 and e.value.grain == 1 and 1 <= e.value.step <= 3
    assert "lateral wall" in str(e.value)


def test_through_bottom():
    sim = _sim([[10.0, 5.0], [4.0, 1.5]], [[0, 0], [0, -1e4]])
    with pytest.raises(SimulationError) as e:
        sim.advance(50)
    assert e.value.code == 3 and e.value.grain == 1 and "bottom" in str(e.value)


def test_excessive_overlap():
    # approach at 400 mm/cs: the spring would stop them only at 400/omega0 ~ 1.3 mm > d0/2
    sim = _sim([[10.0, 5.0], [12.5, 5.0]], [[200.0, 0], [-200.0, 0]])
    with pytest.raises(SimulationError) as e:
        sim.advance(200)
    err = e.value
    assert err.code == 4 and {err.grain, err.other} == {0, 1}
    assert "overlaps" in str(err) and err.step > 0
    d = np.hypot(*(sim.positions[1] - sim.positions[0]))
    assert d < 1.0  # centres closer than d0/2 when it stopped


def test_a_run_that_blows_up_reports_and_writes_no_result(tmp_path, capsys, monkeypatch):
    """A step beyond the stability bound is refused before the run (tests/physics/test_stability.py); here the
    check is bypassed, as for a cause it cannot foresee, to reach the engine's own report: exit 3, the time, step
    and grain, the likely cause the check names afterwards, and no result."""
    from vibrobed.cli.main import main
    from vibrobed.engines.soft import kind

    args = ["run", "--tc", "0.1", "--grains", "20", "--width", "5", "--periods", "2", "--transient", "0",
            "--dt-fraction", "0.5", "--quiet", "--out", str(tmp_path / "refused")]
    assert main(args) == 2 and "unstable for the side wall" in capsys.readouterr().err
    assert not (tmp_path / "refused").exists()
    monkeypatch.setattr(kind, "check", lambda config: None)
    out = tmp_path / "o"
    code = main([*args[:-1], str(out)])
    err = capsys.readouterr().err
    assert code == 3
    assert "blew up at t =" in err and "step" in err and "grain" in err
    assert "likely cause: stiffness: dt is 27× gear5's stable step for the side wall" in err
    assert not (out / "result.nc").exists() and not (out / "summary.json").exists()
