"""The moreau engine's step: the observables against h = T / moreau_steps_per_period, and what the solver did.

    python -m benchmarks.studies.moreau_step --out DIR [--steps 500,1000,2000 --tolerances 1e-4 --alphas 2
        --seeds 0-2 --periods 180 --transient 20 --workers 2]

Rough rigid disks of the paper's bed (N = 100, ε = 0.9, μ = μ_w = 0.5, rotation, t_c = 0.0001 cs for σ), 20 + 180
periods. Per (steps a period, solver tolerance, α): mean ± s.e. over seeds of J_u (signed √ of the seed mean of Ĵ²), roll, h_cm, v0,
σ; then the solver's figures per run, averaged over seeds: Gauss–Seidel sweeps a step, the share of steps whose
solve stopped at moreau_sweeps, the share of steps (and of impacts) solved plastic because Newton's law made
energy there (docs/moreau-engine.md, "The step"), and the wall time of a period. Each run's figures are kept in
DIR/<key>.json: a finished run is not redone.
"""

from __future__ import annotations

import argparse
import json
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from benchmarks.studies.soft_vs_event_sweep import _seeds, _show, _stat

BED = dict(engine="moreau", friction_coefficient=0.5, rotation=True, wall_friction=0.5, contact_time=0.0001)
OBS = ("J2_u", "roll", "h_cm", "v0", "sigma")


def one(args) -> dict:
    from vibrobed import RunConfig
    from vibrobed.runner.protocol import Runner

    settings, path = args
    c = RunConfig(**settings)
    r = Runner(c)
    r.prepare()
    t0 = time.perf_counter()
    while not r.done():
        r.advance_period()
    wall = time.perf_counter() - t0
    s, sim = r.result().summary, r.sim
    steps = int(sim.totals[0])
    out = {k: s[k] for k in OBS} | {
        "sweeps_per_step": sim.sweeps_per_step, "unconverged": sim.unconverged_steps / steps,
        "plastic_steps": sim.plastic_steps / steps,
        "plastic_impacts": sim.plastic_impacts / max(1, sim.plastic_impacts + sim.impacts),
        "seconds_per_period": wall / (c.periods + c.transient), "settings": settings}
    Path(path).write_text(json.dumps(out))
    return out


def main(argv=None) -> None:
    from vibrobed import RunConfig

    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", required=True)
    p.add_argument("--steps", default="500,1000,2000")
    p.add_argument("--tolerances", default="1e-4", help="moreau_tolerance values (each with every --steps)")
    p.add_argument("--alphas", default="2")
    p.add_argument("--seeds", default="0-2")
    p.add_argument("--periods", type=int, default=180)
    p.add_argument("--transient", type=int, default=20)
    p.add_argument("--workers", type=int, default=2)
    a = p.parse_args(argv)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    todo, cells = [], {}
    for spp in (int(x) for x in a.steps.split(",")):
        for tol in (float(x) for x in a.tolerances.split(",")):
            for al in (float(x) for x in a.alphas.split(",")):
                for seed in _seeds(a.seeds):
                    st = BED | dict(moreau_steps_per_period=spp, moreau_tolerance=tol, alpha=al, seed=seed,
                                    periods=a.periods, transient=a.transient)
                    path = out / f"{RunConfig(**st).key()}.json"
                    cells.setdefault((spp, tol, al), []).append(path)
                    if not path.exists():
                        todo.append((st, str(path)))
    with ProcessPoolExecutor(a.workers) as pool:
        for i, _ in enumerate(pool.map(one, todo)):
            print(f"  {i + 1}/{len(todo)} runs done", flush=True)
    print(f"rough rigid disks (moreau): N = 100, eps = 0.9, mu = mu_w = 0.5, rotation, {a.transient} + {a.periods} "
          f"periods, seeds {a.seeds}; mean ± s.e. over seeds (J_u: signed sqrt of the seed mean of Ĵ²)")
    print(f"{'steps/T':>7} {'tol':>6} {'alpha':>5} " + " ".join(f"{('J_u' if k == 'J2_u' else k):>28}" for k in OBS)
          + "   sweeps/step unconverged plastic(steps, impacts) s/period  runs")
    for (spp, tol, al), paths in cells.items():
        runs = [json.loads(q.read_text()) for q in paths if q.exists()]
        if not runs:
            continue
        cols = [_show(k, *_stat(np.array([r[k] for r in runs], float))[:2]) for k in OBS]
        mean = {k: float(np.mean([r[k] for r in runs])) for k in
                ("sweeps_per_step", "unconverged", "plastic_steps", "plastic_impacts", "seconds_per_period")}
        print(f"{spp:>7} {tol:>6g} {al:>5g} " + " ".join(f"{c:>28}" for c in cols)
              + f"   {mean['sweeps_per_step']:>11.1f} {mean['unconverged']:>11.2%} {mean['plastic_steps']:>7.2%}"
              f" {mean['plastic_impacts']:>6.1%} {mean['seconds_per_period']:>8.3g}  {len(runs)}")


if __name__ == "__main__":
    main()
