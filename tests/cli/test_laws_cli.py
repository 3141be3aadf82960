"""The contact-law flags and ``vibrobed collide`` from the command line."""

import json
import math
import subprocess
import sys

import pytest

CLI = [sys.executable, "-m", "vibrobed.cli"]


def _run(*args, cwd=None):
    return subprocess.run([*CLI, *args], capture_output=True, text=True, cwd=cwd)


@pytest.mark.parametrize("args,field", [
    (["run", "--friction", "-1"], "--friction"),
    (["run", "--polydispersity", "0.5"], "--polydispersity"),
    (["run", "--law", "hertz", "--v-ref", "0"], "--v-ref"),
    (["run", "--law", "foo"], "--law"),
    (["collide", "--law", "foo"], "--law"),
    (["params", "--friction", "-0.1"], "--friction"),
    (["collide", "--speed", "-1"], "speed"),
    (["run", "--wall-friction", "-0.5"], "--wall-friction"),
    (["collide", "--bottom-friction", "nan"], "--bottom-friction"),
])
def test_bad_law_input_exits_2_with_one_line_and_writes_nothing(tmp_path, args, field):
    r = _run(*args, "--out", str(tmp_path / "o")) if args[0] == "run" else _run(*args)
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and field in lines[0], r.stderr
    assert not (tmp_path / "o").exists()


def test_collide_json_reports_the_measured_contact():
    r = _run("collide", "--law", "hertz", "--speed", "2", "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert set(out) >= {"t_c", "eps", "dvt_over_vn", "omega"}
    assert out["eps"] == pytest.approx(0.9, rel=1e-3)
    assert out["t_c"] == pytest.approx(0.01 * 2 ** -0.2, rel=1e-3)  # t_c ∝ v^(-1/5), v_ref = 1


def test_the_wall_friction_flags_reach_the_contact_model():
    r = _run("params", "--wall-friction", "0.5", "--bottom-friction", "inf", "--json")
    assert r.returncode == 0, r.stderr
    s = json.loads(r.stdout.strip().splitlines()[-1])
    assert s["wall_friction"] == 0.5 and s["bottom_friction"] == math.inf and s["friction"] is None


@pytest.mark.slow
def test_collide_on_a_coulomb_side_wall_reports_walton_s_sliding_limit():
    # slow: compiles the Coulomb-wall kernels in a subprocess (30 s of a cold suite); the same figures are
    # checked in process by tests/physics/test_wall_friction.py
    # the side wall's own μ_w and ε_w (0.184 with the paper's wall factor 20); the pairs stay viscous
    r = _run("collide", "--partner", "side", "--wall-friction", "0.5", "--bottom-friction", "0.5", "--rotation", "--speed",
             "1", "--tangential", "1", "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert out["sliding_limit"] == pytest.approx(0.5 * (1 + out["eps_expected"]), rel=1e-12)
    assert out["eps_expected"] == pytest.approx(0.18429, rel=1e-4) and "mu (1 + eps)" in r.stdout


def test_params_reports_every_partner_of_a_law():
    r = _run("params", "--law", "hertz", "--json")
    assert r.returncode == 0, r.stderr
    s = json.loads(r.stdout.strip().splitlines()[-1])
    for where in ("pair", "bottom", "side_wall"):
        for tag in ("quarter", "ref", "four"):
            assert s[f"t_c_{where}_at_{tag}_v_ref"] > 0
    assert s["t_c_pair_at_quarter_v_ref"] / s["t_c_pair_at_four_v_ref"] == pytest.approx(16 ** 0.2, rel=1e-9)


def test_no_resting_runs_the_event_engine_without_its_resting_rule():
    from vibrobed.cli.main import _build_config, build_parser

    args = build_parser().parse_args(["run", "--engine", "event", "--friction", "0.5", "--no-resting"])
    assert _build_config(args).event_resting is False
    assert _build_config(build_parser().parse_args(["run", "--engine", "event"])).event_resting is True
