"""The command line: the default run (shortened), --json keys, params, show, config, bad input."""

import json
import math
import subprocess
import sys

import pytest

from vibrobed.cli.main import main

JSON_KEYS = {
    "J", "sigma", "h_cm", "h_cm0", "v0", "alpha", "omega", "t_c", "eps", "K_over_m0", "D_n", "t_c_wall",
    "eps_wall", "t_c_side_wall", "eps_side_wall", "dt", "steps", "steps_per_s", "periods", "seed",
    "n_grains", "wall_time_s", "version",
}
FAST = ["--tc", "0.1", "--grains", "30", "--width", "6", "--periods", "3", "--transient", "1", "--quiet"]


def test_default_run_shortened_writes_results(tmp_path, capsys):
    # the paper defaults (N = 100, alpha = 2, t_c = 0.01 cs), only fewer periods
    out = tmp_path / "run"
    assert main(["run", "--periods", "2", "--transient", "1", "--out", str(out), "--json"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    summary = json.loads(lines[-1])
    assert JSON_KEYS <= set(summary)
    assert summary["n_grains"] == 100 and summary["t_c"] == pytest.approx(0.01) and summary["alpha"] == 2.0
    assert summary["periods"] == 2 and summary["steps"] > 0 and summary["steps_per_s"] > 0
    assert "J =" in "\n".join(lines[:-1]) and "sigma =" in "\n".join(lines[:-1])
    assert (out / "result.nc").exists() and (out / "summary.json").exists() and (out / "config.toml").exists()
    assert not (out / "checkpoint.npz").exists()
    # show prints the stored summary
    assert main(["show", str(out), "--json"]) == 0
    assert json.loads(capsys.readouterr().out) == summary
    assert main(["show", str(out)]) == 0
    assert "J =" in capsys.readouterr().out


def test_params_json_keys_match_run(capsys):
    tc = 10**-2.5  # the paper's "0.00316 cs"
    assert main(["params", "--eps", "0.9", "--tc", str(tc), "--json"]) == 0
    p = json.loads(capsys.readouterr().out)
    assert {"K_over_m0", "D_n", "D_t", "t_c_wall", "eps_wall", "t_c_side_wall", "eps_side_wall", "dt"} <= set(p)
    mu = -math.log(0.9) / tc
    assert p["K_over_m0"] == pytest.approx(0.5 * ((math.pi / tc) ** 2 + mu**2), rel=1e-12)
    # the paper quotes K/m0 < 493 500 cs^-2: it rounds omega0 ~ pi/t_c, neglecting mu^2/omega0^2 = 1.1e-3
    assert p["K_over_m0"] == pytest.approx(493500, rel=2e-3)
    assert p["D_n"] == pytest.approx(33.3, rel=2e-3)
    assert main(["params", "--tc", "0.316"]) == 0
    text = capsys.readouterr().out
    assert "49.4" in text and "0.333" in text


def test_config_write_then_read_with_override(tmp_path, capsys):
    f = tmp_path / "c.toml"
    assert main(["config", "--write", str(f)]) == 0
    assert main(["config", "--write", str(f)]) == 2  # refuses to overwrite
    text = f.read_text().replace("n_grains = 100", "n_grains = 30").replace("width = 13.0", "width = 6.0")
    f.write_text(text)
    assert main(["run", "--config", str(f), "--tc", "0.1", "--periods", "2", "--transient", "0", "--quiet", "--json"]) == 0
    s = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert s["n_grains"] == 30 and s["t_c"] == pytest.approx(0.1)


@pytest.mark.parametrize(
    "args,names",
    [
        (["--eps", "1.2"], "--eps"), (["--eps", "0"], "--eps"), (["--tc", "0"], "--tc"), (["--tc", "nan"], "--tc"),
        (["--alpha", "inf"], "--alpha"), (["--grains", "0"], "--grains"), (["--grains", "-5"], "--grains"),
        (["--grains", "100000000"], "--grains"), (["--amplitude", "-1"], "--amplitude"),
        (["--periods", "-3"], "--periods"), (["--dt-fraction", "0"], "--dt-fraction"), (["--width", "0.5"], "--width"),
        (["--integrator", "euler"], "--integrator"), (["--seed", "abc"], "--seed"), (["--config", "/nonexistent.toml"], "config"),
        (["--bogus", "1"], "unrecognized"),
        # a vibration period shorter than 20 steps of t_c/dt_fraction
        (["--alpha", "1e300"], "--alpha, --amplitude, gravity, --tc, --dt-fraction: the vibration period 2π sqrt(A0/(α g)) = 6.59e-150 cs"),
        (["--amplitude", "1e-300"], "amplitude = 1e-300 mm, gravity = 1 mm/cs^2) spans 2.22e-146 time steps"),
        (["--tc", "1e300"], "t_c/dt_fraction = 1e+300 cs / 50 = 2e+298 cs; it must span at least 20"),
        (["--dt-fraction", "1e-300"], "--alpha, --amplitude, gravity, --tc, --dt-fraction: the vibration period"),
        # runs of more than max_steps steps
        (["--tc", "1e-9"], "--max-steps (max_steps): the run needs up to 1.01e+14 steps of dt = t_c/dt_fraction = 2e-11 cs"),
        (["--tc", "1e-9"], "about 7.51 years (rough estimate at N = 100), more than max_steps = 1e+10; to allow it, raise max_steps"),
        (["--tc", "1e-9", "--max-steps", "1e13"], "more than max_steps = 1e+13"),
        (["--periods", "1e12"], "shaking 2.33e+16 = 1e+12 periods of 2.33e+04 steps"),
        (["--alpha", "1e-300"], "--max-steps"), (["--amplitude", "1e300"], "--max-steps"), (["--dt-fraction", "1e300"], "--max-steps"),
        (["--max-steps", "0"], "--max-steps"), (["--max-steps", "1e19"], "--max-steps"),
        # boxes and grain counts that cannot be allocated
        (["--width", "1e300"], "--width"), (["--grains", "1e12", "--width", "1e5"], "--grains"),
    ],
)
def test_bad_input_exits_2_with_one_line_and_no_files(args, names, tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["run", *args, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and names in err and "Traceback" not in err
    assert not out.exists()


def test_unknown_toml_key_and_wrong_type(tmp_path, capsys):
    f = tmp_path / "c.toml"
    f.write_text("colour = 'red'\n")
    assert main(["run", "--config", str(f)]) == 2
    assert "colour" in capsys.readouterr().err
    f.write_text("alpha = 'fast'\n")
    assert main(["run", "--config", str(f)]) == 2
    assert "alpha" in capsys.readouterr().err


def test_entry_point_subprocess(tmp_path):
    # the installed console script, as a user runs it
    r = subprocess.run([sys.executable, "-m", "vibrobed.cli", "run", *FAST, "--json"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout.strip().splitlines()[-1])["n_grains"] == 30
    r = subprocess.run([sys.executable, "-m", "vibrobed.cli", "run", "--eps", "2"], capture_output=True, text=True)
    assert r.returncode == 2 and "Traceback" not in r.stderr and "--eps" in r.stderr


class _Started(Exception):
    """Raised instead of running: the command got as far as starting the run."""


def test_a_large_run_warns_with_its_steps_and_wall_time_even_when_quiet(tmp_path, capsys, monkeypatch):
    from vibrobed.runner import protocol

    def started(config, **kw):
        raise _Started(config)

    monkeypatch.setattr(protocol, "run", started)
    with pytest.raises(_Started) as info:
        main(["run", "--tc", "1e-4", "--quiet", "--out", str(tmp_path / "o")])
    assert info.value.args[0].contact_time == 1e-4
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert line.startswith("vibrobed: warning: the run needs up to 1.01e+09 steps of dt = t_c/dt_fraction = 2e-06 cs")
    assert "about 39.5 min of wall time" in line
    # with the cap raised, a run above it starts (and warns)
    with pytest.raises(_Started) as info:
        main(["run", "--tc", "1e-6", "--max-steps", "2e11", "--quiet"])
    assert info.value.args[0].max_steps == 2 * 10**11
    assert "1.01e+11 steps" in capsys.readouterr().err
    # an ordinary run does not warn
    with pytest.raises(_Started):
        main(["run", "--quiet", "--periods", "20"])
    assert capsys.readouterr().err == ""


def test_params_needs_no_step_budget_but_refuses_an_unrepresentable_spring(capsys):
    assert main(["params", "--tc", "1e-9", "--json"]) == 0  # a run at this t_c is refused; its parameters are not
    assert json.loads(capsys.readouterr().out)["dt"] == pytest.approx(2e-11)
    for tc in ("1e-300", "1e300"):
        assert main(["params", "--tc", tc]) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and err.startswith(f"vibrobed: error: --tc (contact_time): t_c = {float(tc):g} cs")
