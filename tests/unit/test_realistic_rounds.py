"""The realistic onset's own seeds (vibrobed.reproduction.realistic): its grid, its runs shared with Fig. 1, and
rounds that stop once extrapolation (iii) is decided. The sweeps here are synthetic step functions of Ĵ², whose
onsets are known exactly, so the rounds' logic is tested without running a bed."""

import json
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from vibrobed.reproduction import realistic, rules
from vibrobed.study.experiments import REALISTIC_TC, experiment

ALPHA = [0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0]


def _sweep(tcs, alphas, seeds, onset):
    """A sweep whose Ĵ² is 0 below ``onset[t_c]`` (per seed: a list) and 1 from it up; J beside it."""
    j2 = np.zeros((len(tcs), len(alphas), len(seeds)))
    for i, tc in enumerate(tcs):
        for k, s in enumerate(seeds):
            j2[i, :, k] = [1.0 if a >= onset[tc][s] else 0.0 for a in alphas]
    dims = ("contact_time", "alpha", "seed")
    return xr.Dataset({"J2_u": (dims, j2), "J": (dims, np.sqrt(j2) + 0.05),
                       "status": (dims, np.full(j2.shape, "ok", dtype=object))},
                      coords={"contact_time": list(tcs), "alpha": list(alphas), "seed": list(seeds)})


def _write(ds, d):
    d.mkdir(parents=True, exist_ok=True)
    ds.to_netcdf(d / "sweep.nc", engine="netcdf4")


@pytest.fixture
def paper_dir(tmp_path):
    # Fig. 1: the paper's smallest t_c sets in at α = 4 in every seed; the realistic row's first round at 2 or 4
    onset = {0.1: [1.5] * 3, 0.00316: [4.0] * 3, REALISTIC_TC: [2.0, 2.0, 4.0]}
    _write(_sweep([0.1, 0.00316, REALISTIC_TC], ALPHA, [0, 1, 2], onset), tmp_path / "fig1")
    return tmp_path


def _fake_runs(monkeypatch, per_seed):
    """run_configs and gather replaced: gather writes the realistic sweep with the onsets ``per_seed(s)``."""
    import vibrobed.study.sweep as sweep

    asked = []
    monkeypatch.setattr(sweep, "run_configs", lambda cfgs, runs, **kw: asked.append(len(cfgs)) or len(cfgs))
    monkeypatch.setattr(sweep, "write_spec", lambda spec, d, runs: None)

    def gather(d, spec):
        seeds = list(spec.seeds)
        ds = _sweep([REALISTIC_TC], spec.grid["alpha"], seeds, {REALISTIC_TC: {s: per_seed(s) for s in seeds}})
        _write(ds, d)
        return ds

    monkeypatch.setattr(sweep, "gather", gather)
    return asked


def test_the_realistic_grid_starts_at_1_5_and_keeps_the_bisection():
    f1 = experiment("fig1")
    alphas = realistic.realistic_alphas(Path("/nonexistent"), f1)
    assert alphas == sorted(a for a in f1.grid["alpha"] if a >= realistic.REALISTIC_ALPHA_MIN)


def test_the_first_three_seeds_are_fig1s_own_runs():
    """Seeds 0-2 of the realistic sweep are the same configs (run keys) as Fig. 1's, so nothing is run twice."""
    f1 = experiment("fig1")
    spec = realistic.realistic_spec(f1, [2.0, 3.0], 6)
    fig1_keys = {(c.alpha, c.seed): c.key() for p, c in f1.points() if p["contact_time"] == REALISTIC_TC}
    mine = {(c.alpha, c.seed): c.key() for _, c in spec.points()}
    assert len(mine) == 12
    for (a, s), k in mine.items():
        if s < 3:
            assert k == fig1_keys[(a, s)]
        else:  # a new run, unlike any of Fig. 1's
            assert (a, s) not in fig1_keys and k not in fig1_keys.values()


def test_rounds_stop_once_decided(paper_dir, monkeypatch):
    # first round: one seed sets in at α = 2, two at 5, so the interval straddles the reference's (α = 4 in
    # every seed); seeds 3-5 set in at 2, and at 6 seeds the realistic onset lies wholly below the reference's
    asked = _fake_runs(monkeypatch, lambda s: 5.0 if s in (1, 2) else 2.0)
    rec = realistic.add_realistic_rounds(paper_dir, experiment("fig1"), progress=False)
    assert [r["seeds"] for r in rec["rounds"]] == [3, 6]
    assert [r["verdict"] for r in rec["rounds"]] == [rules.AMBIGUOUS, rules.NOT_REPRODUCED]
    assert rec["verdict"] == rules.NOT_REPRODUCED and rec["reference"]["contact_time"] == 0.00316
    n_alpha = len(rec["alpha"])
    assert asked == [3 * n_alpha, 6 * n_alpha]
    assert json.loads((paper_dir / realistic.REALISTIC_FILE).read_text())["rounds"] == rec["rounds"]
    onset = realistic.realistic_onset(paper_dir)
    assert onset.n_seeds == 6 and onset.hi < 4.0


def test_rounds_end_at_the_cap_when_still_ambiguous(paper_dir, monkeypatch):
    # no onset in the grid at either t_c (the rule's own ambiguous case), round after round
    onset = {0.1: [1.5] * 3, 0.00316: [99.0] * 3, REALISTIC_TC: [99.0] * 3}
    _write(_sweep([0.1, 0.00316, REALISTIC_TC], ALPHA, [0, 1, 2], onset), paper_dir / "fig1")
    _fake_runs(monkeypatch, lambda s: 99.0)
    rec = realistic.add_realistic_rounds(paper_dir, experiment("fig1"), progress=False)
    assert [r["seeds"] for r in rec["rounds"]] == [3, 6, 9] and rec["verdict"] == rules.AMBIGUOUS


def test_rounds_need_fig1(tmp_path):
    with pytest.raises(ValueError, match="Fig. 1"):
        realistic.add_realistic_rounds(tmp_path, experiment("fig1"), progress=False)
