"""Sweeps: a killed sweep resumes losing only runs in flight; failures are recorded;
results do not depend on the number of workers or on the executor (pool vs Dask)."""

import json
import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

from vibrobed.study.sweep import SweepSpec, load_sweep, run_sweep

BASE = dict(n_grains=20, width=5.0, contact_time=0.1, periods=3, transient=1, series_per_period=4)
SPEC = SweepSpec("safety", BASE, {"alpha": [1.0, 1.5, 2.0, 2.5]}, (0, 1))
VALUES = ("J", "J_mm", "sigma", "h_cm", "h_cm0", "v0")


def _same(a, b):
    for k in VALUES:
        assert np.array_equal(a[k].values, b[k].values, equal_nan=True), k


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    return run_sweep(SPEC, tmp_path_factory.mktemp("ref"), workers=2, progress=False)


def test_one_or_two_workers_give_identical_results(reference, tmp_path):
    one = run_sweep(SPEC, tmp_path, workers=1, progress=False)
    _same(reference, one)
    assert set(np.unique(one["status"].values)) == {"ok"}


def test_dask_local_cluster_gives_identical_results(reference, tmp_path):
    pytest.importorskip("distributed")
    ds = run_sweep(SPEC, tmp_path, scheduler="local", workers=2, progress=False)
    _same(reference, ds)


def test_killed_sweep_resumes_and_matches(reference, tmp_path):
    script = textwrap.dedent(f"""
        from vibrobed.study.sweep import SweepSpec, run_sweep
        spec = SweepSpec("safety", {BASE!r}, {{"alpha": [1.0, 1.5, 2.0, 2.5]}}, (0, 1))
        run_sweep(spec, {str(tmp_path)!r}, workers=1, progress=False)
    """)
    p = subprocess.Popen([sys.executable, "-c", script], start_new_session=True)
    t_end = time.time() + 120
    done = 0
    while time.time() < t_end and p.poll() is None:
        done = len(list((tmp_path / "runs").glob("*/summary.json"))) if (tmp_path / "runs").exists() else 0
        if done >= 3:
            break
        time.sleep(0.01)
    os.killpg(p.pid, signal.SIGKILL)  # the sweep and its worker processes
    p.wait()
    finished_before = {d.name: (d / "result.nc").stat().st_mtime_ns for d in (tmp_path / "runs").iterdir()
                       if (d / "summary.json").exists()}
    assert 3 <= len(finished_before) < 8
    recomputed = []
    ds = run_sweep(SPEC, tmp_path, workers=2, progress=False, on_point=lambda c, s: recomputed.append(c))
    assert len(recomputed) == 8 - len(finished_before)  # only the unfinished points ran
    for name, mtime in finished_before.items():
        assert (tmp_path / "runs" / name / "result.nc").stat().st_mtime_ns == mtime
    _same(reference, ds)
    _same(reference, load_sweep(tmp_path))


def test_failing_point_is_recorded_and_does_not_stop_the_sweep(tmp_path):
    # an event engine allowed one event per period stops at its second event (an error no check foresees)
    spec = SweepSpec("fail", {**BASE, "alpha": 2.0, "engine": "event"}, {"event_cap_per_period": [10**8, 1]}, (0,))
    ds = run_sweep(spec, tmp_path, workers=1, progress=False)
    assert list(ds["status"].values.ravel()) == ["ok", "failed"]
    failed = json.loads(ds.attrs["failed"])
    assert len(failed) == 1 and "event storm" in failed[0]
    assert np.isfinite(ds["J"].values[0, 0]) and np.isnan(ds["J"].values[1, 0])
    # the failed point is retried on the next run and fails the same way, the good one is kept
    again = run_sweep(spec, tmp_path, workers=1, progress=False)
    assert list(again["status"].values.ravel()) == ["ok", "failed"]


def test_a_run_finished_by_another_sweep_is_read_not_run_again(tmp_path, monkeypatch):
    """Two sweeps sharing one runs directory: a point queued by one and finished by the other meanwhile is
    read from its directory (same summary, files untouched), not computed a second time."""
    import vibrobed.runner.protocol as protocol
    from vibrobed.study.sweep import run_dir_for, run_point

    cfg = next(iter(SPEC.points()))[1]
    runs = tmp_path / "runs"
    d = run_dir_for(runs, cfg)
    first = run_point(cfg.to_json(), str(d))  # the other sweep's run
    stamps = {f.name: f.stat().st_mtime_ns for f in d.iterdir()}

    def no_run(*args, **kwargs):
        raise AssertionError("a finished run was computed again")

    monkeypatch.setattr(protocol, "run", no_run)
    again = run_point(cfg.to_json(), str(d))
    assert again == json.loads(json.dumps(first))
    assert {f.name: f.stat().st_mtime_ns for f in d.iterdir()} == stamps


def test_a_point_another_process_is_running_is_waited_for_not_started_twice(tmp_path):
    """Two sweeps coming to the same unfinished point at once: the second waits on the point's lock while the
    first holds it, then reads the run the first finished. (Without the lock it starts the run a second time
    and returns its own summary, not the marked one written here.)"""
    import threading

    from vibrobed.runner.results import RESULT_FILE, SUMMARY_FILE, atomic_write_text
    from vibrobed.study.sweep import LOCK_FILE, run_dir_for, run_lock, run_point

    cfg = next(iter(SPEC.points()))[1]
    d = run_dir_for(tmp_path / "runs", cfg)
    held = threading.Event()
    marked = {"marked": "finished by the other sweep"}

    def other_sweep():
        with run_lock(d):
            held.set()
            time.sleep(0.5)  # the point "runs" while this process holds its lock
            atomic_write_text(d / RESULT_FILE, "")
            atomic_write_text(d / SUMMARY_FILE, json.dumps(marked) + "\n")

    other = threading.Thread(target=other_sweep)
    other.start()
    assert held.wait(10)
    summary = run_point(cfg.to_json(), str(d))  # returns only once the holder has let go
    other.join()
    assert summary == marked
    assert sorted(f.name for f in d.iterdir()) == sorted([LOCK_FILE, RESULT_FILE, SUMMARY_FILE])  # nothing computed
