"""Does Coulomb friction hold the event engine's resting bed? The resting rule against contact statics.

    python -m benchmarks.studies.resting_statics [--tc 0.001 --alpha 2 --seeds 0-2 --transient 5 --periods 20
        --per-period 20 --tols 0,1e-5,1e-4,1e-3 --prep DIR]

The event engine holds a resting grain fixed on its support while the bed is pressed onto the bottom
(docs/event-engine.md, "Resting contacts"). For the paper's viscous tangential dashpot, whose t_c → 0 limit stops
all sliding, that is the soft bed's limit. With Coulomb friction it is the limit only where admissible contact
forces exist: pushes inside the friction cones that balance every resting grain's load (and torque, with rotation).
At ``--per-period`` evenly spaced phases of each measured period, those where the bed is pressed (a(t) = −g + A0ω²
sin ωt < 0) and some grain rests, the resting grains' packing is handed to :func:`vibrobed.analysis.statics.unbalanced_loads`: the least load that no
admissible forces balance, 0 where friction can hold a grain. Printed per model and contact tolerance: the resting
grains per snapshot, the share of them with no contact at all, the share that a minimising force set leaves
unbalanced (> 1e-6 of a load), and the unbalanced load per resting grain.

Models (event engine, N = 100, ε = 0.9, the paper's box): the paper's viscous friction (μ = ∞ for the statics,
no rotation); rough disks μ = μ_w = 0.5 without rotation; and with rotation (a disk that only rolls needs torques
balanced too: on a single tilted support it rolls off for any μ).
"""

from __future__ import annotations

import argparse
import math

from benchmarks.protocol_runs import prepared_dir
from benchmarks.studies.soft_vs_event_sweep import _seeds
from vibrobed.analysis.statics import unbalanced_loads
from vibrobed.config import RunConfig
from vibrobed.engines.common import contact_model
from vibrobed.engines.event.kernels.layout import ST_REST
from vibrobed.runner.protocol import Runner

MODELS = {
    "paper (viscous, mu = inf)": {},
    "rough mu = 0.5, no rotation": {"friction_coefficient": 0.5},
    "rough mu = 0.5, rotation": {"friction_coefficient": 0.5, "rotation": True},
}


def snapshots(config: RunConfig, prep: str, transient: int, periods: int, per_period: int):
    """The resting grains' positions (container frame) at ``per_period`` phases of each measured period where the
    bed is pressed (a(t) < 0) and some grain rests."""
    r = Runner(config)
    r.prepare(prep)
    sim = r.sim
    T = r.shaken.period
    w = 2 * math.pi / T
    out = []
    for p in range(transient, transient + periods):
        for k in range(per_period):
            t = (p + k / per_period) * T
            if t <= sim.time:
                continue
            sim.advance_to(t)
            a = -config.gravity + config.amplitude * w * w * math.sin(w * sim.time)
            rest = sim.st[:, ST_REST] > 0.5
            if a < 0 and rest.any():
                out.append(sim.positions[rest])
    return out, sim.diameter


def friction_of(config: RunConfig) -> dict:
    """The statics' friction coefficients and rotation of ``config``: each partner's Coulomb μ as the contact model
    resolves it (the walls follow the pairs when unset), inf where its law is the viscous one (its t_c → 0 limit)."""
    m = contact_model(config)
    coulomb = {"mu_pair": (m.coulomb, m.friction), "mu_bottom": m.bottom_coulomb, "mu_side": m.side_coulomb}
    return {k: float(mu) if on else math.inf for k, (on, mu) in coulomb.items()} | {"rotation": bool(config.rotation)}


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--tc", type=float, default=0.001)
    p.add_argument("--alpha", type=float, default=2.0)
    p.add_argument("--seeds", default="0-2")
    p.add_argument("--transient", type=int, default=5)
    p.add_argument("--periods", type=int, default=20)
    p.add_argument("--per-period", type=int, default=20, help="snapshots per period (those while pressed are kept)")
    p.add_argument("--tols", default="0,1e-5,1e-4,1e-3",
                   help="contacts: closer than d + the resting rule's guard (1e-6 d0 + M t_c²) + this × d0")
    p.add_argument("--prep", default=None)
    a = p.parse_args(argv)
    tols = [float(x) for x in a.tols.split(",")]
    print(f"event engine, N = 100, eps = 0.9, alpha = {a.alpha:g}, t_c = {a.tc:g} cs, {a.transient} + {a.periods} "
          f"periods, seeds {a.seeds}, {a.per_period} snapshots a period (those while the bed is pressed and some grain "
          f"rests); a contact: a gap below the resting rule's guard 1e-6 d0 + M t_c² plus the tolerance")
    print(f"{'model':>28} {'tol/d0':>7} {'resting':>8} {'no contact':>11} {'unbalanced':>11} {'load/resting':>13}"
          f"  snapshots")
    with prepared_dir(a.prep) as prep:
        for name, extra in MODELS.items():
            shots = []
            for seed in _seeds(a.seeds):
                c = RunConfig(engine="event", contact_time=a.tc, alpha=a.alpha, seed=seed, periods=a.periods,
                              transient=a.transient, **extra)
                got, d = snapshots(c, prep, a.transient, a.periods, a.per_period)
                shots += got
            w = math.sqrt(a.alpha * c.gravity / c.amplitude)
            guard = 1e-6 * c.diameter + (c.gravity + c.amplitude * w * w) * a.tc**2
            for tol in tols:
                n_rest = n_none = n_bad = 0
                load = 0.0
                for pos in shots:
                    s = unbalanced_loads(pos, 0.5 * d, c.box_width, tol=guard + tol * c.diameter, **friction_of(c))
                    n_rest += len(pos)
                    n_none += int((s.contacts == 0).sum())
                    n_bad += int((s.unbalanced > 1e-6).sum())
                    load += float(s.unbalanced.sum())
                print(f"{name:>28} {tol:>7g} {n_rest / max(len(shots), 1):>8.1f} {n_none / max(n_rest, 1):>11.4f} "
                      f"{n_bad / max(n_rest, 1):>11.4f} {load / max(n_rest, 1):>13.4f}  {len(shots)}", flush=True)


if __name__ == "__main__":
    main()
