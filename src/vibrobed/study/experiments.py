"""The paper's experiments (docs/model.md, "The paper's experiments") as named sweeps, in a full and a quick version.

All share the paper's system: N = 100, ε = 0.9, d0 = 2 mm, L = 13 d0, A0 = 1.1 mm,
g = 1 mm/cs², and ≥ 3 seeds (docs/report.md, "Statistics"). The full versions measure 180 periods after
a 20-period transient; the quick versions are smoke tests (fewer points and periods).
"""

from __future__ import annotations

import math

from vibrobed.config import ConfigError
from vibrobed.study.sweep import SweepSpec

FIG1_CONTACT_TIMES = [0.141, 0.1, 0.0316, 0.00316]
FIG1_ALPHAS = [0.5, 0.75, 1.0, 1.25, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0]
FIG2_CONTACT_TIMES = [0.222, 0.1, 0.01]
FIG3_CONTACT_TIMES = [0.222, 0.1]
FIG4_CONTACT_TIMES = [0.00316, 0.00562, 0.01, 0.0178, 0.0316, 0.0562, 0.1, 0.178, 0.316]
WALL_FACTORS = [20.0, 1.0]
SEEDS = (0, 1, 2)

PAPER = dict(n_grains=100, width=13.0, restitution=0.9, amplitude=1.1, diameter=2.0, gravity=1.0)
FULL = dict(periods=180, transient=20)
QUICK = dict(periods=20, transient=5)

NAMES = ("fig1", "fig2", "fig3", "fig4", "walls")
BEYOND = ("models", "preparation", "preparation-onsets", "wall-friction", "wall-friction-controls",
          "wall-friction-event")  # beyond the paper
# t_c ≈ 10⁻⁵ s for steel, which the paper calls realistic and never reaches (docs/report.md, "Settling the claims"). The full
# Fig. 1 and Fig. 4 sweeps add it to the paper's grid; the claims are judged on the paper's grid
# alone (their rules name its t_c), and the report gives the realistic point a section of its own.
REALISTIC_TC = 0.001
MODELS_CONTACT_TIMES = sorted([REALISTIC_TC, *FIG4_CONTACT_TIMES])
# The five contact models of the paper's open question (docs/contact-laws.md). Friction with rotation uses
# dt = t_c/200: at t_c/50 the tangential slip at the 20× side walls is not resolved (Hertz with
# friction and rotation gave J 25 % low against LAMMPS there; see docs/contact-laws.md).
# How the rest state is made (docs/model.md, "The protocol of a run"; docs/report.md, "Settling the claims"): the default taps the poured bed (20 periods at
# α = 2.5) and lets it settle again; a tapped bed of equal disks in a box 13 d0 wide
# crystallises into hexagonal rows, a poured one keeps defects, and 5 % polydispersity
# frustrates the crystal.
PREPARATIONS = {
    "tapped": {},
    "poured": {"compaction_taps": 0},
    "polydisperse w = 0.05": {"diameter_spread": 0.05},
}
MODELS = {
    "linear": {"contact_law": "linear"},
    "linear+friction+rotation": {"contact_law": "linear", "friction_coefficient": 0.5, "rotation": True,
                                 "dt_fraction": 200.0},
    "hertz": {"contact_law": "hertz"},
    "hertz+friction+rotation": {"contact_law": "hertz", "friction_coefficient": 0.5, "rotation": True,
                                "dt_fraction": 200.0},
    "walton_braun": {"contact_law": "walton_braun"},
}


# Wall friction against contact time (docs/report.md, "Wall friction"): the side walls' Coulomb μ_w (inf: the paper's
# viscous wall), for the paper's viscous pairs and for frictional, rotating pairs; the controls break the rows'
# commensurability with the box and the crystal
WALL_FRICTIONS = [0.0, 0.1, 0.3, 0.5, 1.0, float("inf")]
PAIR_MODELS = {
    "viscous pairs": {},
    "pairs mu = 0.5 + rotation": {"friction_coefficient": 0.5, "rotation": True, "dt_fraction": 200.0},
}
CONTROLS = {"L = 13 (1 + 1e-4) d0": {"width": 13.0 * (1 + 1e-4)}, "w = 0.05": {"diameter_spread": 0.05}}
# The hard-disk counterparts of the two pair models at each finite μ_w (docs/event-engine.md): the event engine at
# the t_c of the realistic point; rough disks without the resting rule, which holds grains that μ = 0.5 cannot
# (docs/event-engine.md, "Rough disks: soft against hard as t_c falls").
EVENT_PAIR_MODELS = {
    "viscous pairs": {"engine": "event"},
    "pairs mu = 0.5 + rotation": {"engine": "event", "friction_coefficient": 0.5, "rotation": True,
                                  "event_resting": False},
}


def experiment(name: str, quick: bool = False) -> SweepSpec:
    """The named experiment's sweep spec (``quick``: a coarse smoke-test version)."""
    base = {**PAPER, **(QUICK if quick else FULL)}
    seeds = SEEDS
    if name == "fig1":
        alphas = [0.5, 1.0, 2.0, 3.0] if quick else FIG1_ALPHAS
        tcs = [0.141, 0.0316, 0.00316] if quick else [*FIG1_CONTACT_TIMES, REALISTIC_TC]
        return SweepSpec("fig1", base, {"contact_time": tcs, "alpha": alphas}, seeds, figure="fig1")
    if name in ("fig2", "fig3"):
        tcs = FIG2_CONTACT_TIMES if name == "fig2" else FIG3_CONTACT_TIMES
        return SweepSpec(name, {**base, "alpha": 2.0}, {"contact_time": tcs}, seeds, figure=name)
    if name == "fig4":
        tcs = [0.00316, 0.01, 0.0316, 0.1, 0.316] if quick else MODELS_CONTACT_TIMES
        return SweepSpec("fig4", {**base, "alpha": 2.0}, {"contact_time": tcs}, seeds, figure="fig4")
    if name == "walls":
        return SweepSpec("walls", {**base, "alpha": 2.0}, {"wall_factor": WALL_FACTORS, "contact_time": FIG3_CONTACT_TIMES},
                         seeds, figure="walls")
    if name in ("preparation", "preparation-onsets"):
        grid = ({"contact_time": [0.00316, 0.0316, 0.1, 0.316] if quick else FIG4_CONTACT_TIMES}
                if name == "preparation" else
                {"contact_time": [0.141, 0.00316] if quick else FIG1_CONTACT_TIMES,
                 "alpha": [0.5, 1.0, 2.0, 3.0] if quick else FIG1_ALPHAS})
        fixed = {**base, "alpha": 2.0} if name == "preparation" else base
        return SweepSpec(name, fixed, grid, seeds, figure="" if name == "preparation-onsets" else "models",
                         variants=PREPARATIONS)
    if name == "models":
        tcs = [REALISTIC_TC, 0.01, 0.1] if quick else MODELS_CONTACT_TIMES
        return SweepSpec("models", {**base, "alpha": 2.0}, {"contact_time": tcs}, seeds, figure="models",
                         variants=MODELS)
    if name in ("wall-friction", "wall-friction-controls"):
        tcs = [REALISTIC_TC, 0.01, 0.1] if quick else MODELS_CONTACT_TIMES
        mus = ([0.5, float("inf")] if quick or name == "wall-friction-controls" else WALL_FRICTIONS)
        return SweepSpec(name, {**base, "alpha": 2.0}, {"contact_time": tcs, "wall_friction": mus}, seeds,
                         figure="wall_friction", variants=PAIR_MODELS if name == "wall-friction" else CONTROLS)
    if name == "wall-friction-event":
        mus = [0.5] if quick else [m for m in WALL_FRICTIONS if math.isfinite(m)]
        return SweepSpec(name, {**base, "alpha": 2.0, "contact_time": REALISTIC_TC}, {"wall_friction": mus}, seeds,
                         figure="", variants=EVENT_PAIR_MODELS)
    raise ConfigError(f"sweep: unknown experiment {name!r} (known: {', '.join(NAMES + BEYOND)}, or a TOML grid file)")
