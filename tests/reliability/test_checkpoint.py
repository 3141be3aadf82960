"""A run killed with SIGKILL at any moment and resumed ends bit-identical to an uninterrupted one."""

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from vibrobed import Result

# long enough (about a second) that polling every 5 ms can kill it between any two periods
ARGS = ["--tc", "0.05", "--grains", "30", "--width", "6", "--periods", "40", "--transient", "2",
        "--checkpoint-every", "1", "--quiet", "--json"]
CLI = [sys.executable, "-m", "vibrobed.cli", "run"]


def _checkpoint_period(d):
    try:
        with np.load(d / "checkpoint.npz") as z:
            return int(z["period"])
    except (OSError, KeyError, ValueError):
        return -1


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    out = tmp_path_factory.mktemp("ref") / "run"
    r = subprocess.run([*CLI, *ARGS, "--out", str(out)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return Result.load(out)


@pytest.mark.parametrize("kill_after_period", [-1, 3, 21, 39])
def test_sigkill_then_resume_is_bit_identical(reference, tmp_path, kill_after_period):
    # -1: killed before the first checkpoint (while settling or in the first period)
    out = tmp_path / "run"
    p = subprocess.Popen([*CLI, *ARGS, "--out", str(out)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    t_end = time.time() + 120
    while time.time() < t_end and p.poll() is None:
        if kill_after_period < 0 and (out / "config.toml").exists():
            break
        if kill_after_period >= 0 and _checkpoint_period(out) >= kill_after_period:
            break
        time.sleep(0.005)
    os.kill(p.pid, signal.SIGKILL) if p.poll() is None else None
    p.wait()
    assert p.returncode == -signal.SIGKILL, "the run finished before it could be killed"
    assert not (out / "summary.json").exists()  # a killed run never looks finished
    r = subprocess.run([*CLI[:-1], "run", "--resume", str(out), "--quiet", "--json"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    resumed = Result.load(out)
    a, b = reference.summary, resumed.summary
    for k in ("J", "J_mm", "sigma", "sigma_cm", "h_cm", "h_cm0", "v0", "v0_cm", "steps"):
        assert a[k] == b[k], k
    for var in ("flux", "flux_mm", "map_start", "map_displacement", "series_h_cm"):
        assert np.array_equal(reference.dataset[var].values, resumed.dataset[var].values), var
    assert not (out / "checkpoint.npz").exists()
    assert json.loads(r.stdout.strip().splitlines()[-1])["J"] == a["J"]


def test_resume_of_a_finished_run_changes_nothing(reference, tmp_path):
    out = tmp_path / "run"
    assert subprocess.run([*CLI, *ARGS, "--out", str(out)], capture_output=True).returncode == 0
    before = (out / "result.nc").stat().st_mtime_ns
    r = subprocess.run([*CLI[:-1], "run", "--resume", str(out), "--json"], capture_output=True, text=True)
    assert r.returncode == 0 and "nothing to do" in r.stdout
    assert json.loads(r.stdout.strip().splitlines()[-1])["J"] == reference["J"]
    assert (out / "result.nc").stat().st_mtime_ns == before


MODEL_ARGS = ["--law", "hertz", "--friction", "0.5", "--rotation", "--polydispersity", "0.05"]


@pytest.mark.slow
def test_sigkill_then_resume_is_bit_identical_with_friction_rotation_polydispersity(tmp_path):
    # the friction springs live with the contacts: they must be in the checkpoint. Slow (its own kernel variant,
    # compiled in a subprocess: 50 s of a cold suite); the default suite holds the same guarantee in process
    # (tests/unit/test_history.py: the springs survive get_state/set_state bit-identically) and kills the paper's
    # model (test_sigkill_then_resume_is_bit_identical)
    ref = tmp_path / "ref"
    r = subprocess.run([*CLI, *ARGS, *MODEL_ARGS, "--out", str(ref)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    out = tmp_path / "run"
    p = subprocess.Popen([*CLI, *ARGS, *MODEL_ARGS, "--out", str(out)], stdout=subprocess.DEVNULL,
                         stderr=subprocess.DEVNULL)
    t_end = time.time() + 120
    while time.time() < t_end and p.poll() is None and _checkpoint_period(out) < 17:
        time.sleep(0.005)
    os.kill(p.pid, signal.SIGKILL) if p.poll() is None else None
    p.wait()
    assert p.returncode == -signal.SIGKILL, "the run finished before it could be killed"
    with np.load(out / "checkpoint.npz") as z:
        assert np.count_nonzero(z["pair_hist"][0]) > 0  # springs were saved
    r = subprocess.run([*CLI[:-1], "run", "--resume", str(out), "--quiet", "--json"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    a, b = Result.load(ref), Result.load(out)
    for k in ("J", "sigma", "h_cm", "h_cm0", "v0", "steps"):
        assert a[k] == b[k], k
    assert np.array_equal(a.dataset["flux"].values, b.dataset["flux"].values)
    assert a["contact_law"] == "hertz" and a["friction"] == 0.5 and a["rotation"] is True
    d = a.dataset["grain_diameter"].values
    assert d.min() >= 2.0 * 0.95 and d.max() <= 2.0 * 1.05 and d.std() > 0.01
