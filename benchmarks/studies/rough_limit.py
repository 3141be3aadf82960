"""The hard-disk limit with Coulomb friction: soft rough disks against rough hard disks as t_c falls.

    python -m benchmarks.studies.rough_limit --out DIR [--soft-tcs 0.01,0.00316,0.001,0.0003
        --event-tcs 0.01,0.00316,0.001,0.0003,0.0001 --viscous-tcs 0.01,0.00316,0.001 --moreau-tcs 0.001,0.0001
        --alphas 2,3
        --seeds 0-2 --workers 2 --figure PNG]
    python -m benchmarks.studies.rough_limit --out DIR --report-only   (the table and figure of what has finished)

The paper's bed (N = 100, ε = 0.9, wall factor 20, 20 + 180 periods) with pair friction μ = 0.5 and rotation,
run four ways (docs/event-engine.md, "Rough disks: soft against hard as t_c falls"):

- ``soft``: the soft engine with Coulomb side walls and bottom μ_w = 0.5 (the walls follow the pairs),
  dt = t_c/200 as in the experiment ``models``;
- ``event``: rough hard disks with the same μ, ε and rotation, β0 derived from the soft tangential spring;
- ``event, TC alone``: the same hard disks without the resting rule (``event_resting = false``): the rule
  holds resting grains whatever Coulomb friction could hold (``benchmarks.studies.resting_statics``);
- ``soft, viscous walls``: the soft engine with the paper's unbounded viscous side walls (μ_w = ∞), α = 2 only;
- ``rigid (contact dynamics)``: the moreau engine, rigid disks with the same ε, μ, β0 and rotation, every contact
  solved at once (docs/moreau-engine.md); its t_c enters only σ and its soft preparation.

Each is a sweep over contact_time × alpha × seeds in ``DIR/<name>/`` (``sweep.nc``), the runs shared in
``DIR/runs`` (resumable: a finished run is never redone, an interrupted one resumes from its checkpoint). Runs at
t_c ≥ 0.001 cs go first, the costly ones after, so a stopped study still has its large-t_c rows. Printed per t_c,
α and observable: mean ± s.e. over seeds of each, and for each bed but the soft one z = (it − soft)/sqrt(se² +
se_soft²); J_u is the signed
square root of the seed mean of Ĵ² (z on Ĵ²). Then the cost of the shaking per period (preparation excluded) of
each engine, measured side by side in this study's runs.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

from benchmarks.studies.soft_vs_event_sweep import _seeds, _show, _stat

PAPER = dict(n_grains=100, width=13.0, restitution=0.9, amplitude=1.1, diameter=2.0, gravity=1.0,
             periods=180, transient=20, friction_coefficient=0.5, rotation=True)
ENGINES = {
    "soft": {"dt_fraction": 200.0},
    "event": {"engine": "event"},
    "event, TC alone": {"engine": "event", "event_resting": False},
    "soft, viscous walls": {"dt_fraction": 200.0, "wall_friction": float("inf")},
    "rigid (contact dynamics)": {"engine": "moreau"},
}
OBS = ("J2_u", "roll", "h_cm", "v0", "sigma")
FIRST_BELOW = 0.001  # runs at t_c >= this go first


def _floats(text: str) -> list[float]:
    return [float(x) for x in text.split(",") if x.strip()]


def specs(a) -> dict:
    from vibrobed.study.sweep import SweepSpec

    tcs = {"soft": _floats(a.soft_tcs), "event": _floats(a.event_tcs), "event, TC alone": _floats(a.tc_alone_tcs),
           "soft, viscous walls": _floats(a.viscous_tcs), "rigid (contact dynamics)": _floats(a.moreau_tcs)}
    alphas = {n: _floats(a.alphas) for n in tcs} | {"soft, viscous walls": [2.0]}
    base = {**PAPER, "periods": a.periods, "transient": a.transient}
    return {name: SweepSpec(name.replace(", ", "-").replace(" (contact dynamics)", "").replace(" ", "-"), {**base, **extra},
                            {"contact_time": tcs[name], "alpha": alphas[name]}, _seeds(a.seeds))
            for name, extra in ENGINES.items() if tcs[name]}


def run_all(a, sp: dict) -> None:
    from vibrobed.study.sweep import run_configs, write_spec

    out, runs = Path(a.out), Path(a.out) / "runs"
    configs = []
    for spec in sp.values():
        write_spec(spec, out / spec.name, runs)
        configs += [cfg for _, cfg in spec.points()]
    first = [c for c in configs if c.contact_time >= FIRST_BELOW * (1 - 1e-9)]
    later = [c for c in configs if c.contact_time < FIRST_BELOW * (1 - 1e-9)]
    for stage, todo in (("t_c >= 0.001 cs", first), ("t_c < 0.001 cs", later)):
        if todo:
            run_configs(todo, runs, workers=a.workers, desc=f"rough limit, {stage}")


def _shake_seconds(ds, periods: int) -> np.ndarray:
    """Wall time of the shaking per period [s], preparation excluded: steps over steps per second (soft), collisions
    over collisions per second (event)."""
    soft = np.isfinite(ds["steps_per_s"].values.astype(float)).any()
    work, rate = ("steps", "steps_per_s") if soft else ("events", "events_per_s")
    return (ds[work] / ds[rate]).values.astype(float) / periods


def report(a, sp: dict) -> None:
    from vibrobed.study.sweep import gather

    ds = {name: gather(Path(a.out) / spec.name, spec) for name, spec in sp.items()}
    print(f"rough disks, soft against hard: N = 100, eps = 0.9, mu = 0.5 with rotation, wall factor 20, "
          f"{a.transient} + {a.periods} periods, seeds {a.seeds}; mean ± s.e. over seeds; soft: Coulomb walls "
          f"mu_w = 0.5, dt = t_c/200; each other column: its value, then z = (it - soft)/sqrt(se^2 + se_soft^2); "
          f"J_u = sign·sqrt of the seed mean of Ĵ², z on Ĵ²")
    names = list(ds)
    print(f"{'t_c':>8} {'alpha':>5} {'obs':>6} {names[0]:>30} " + " ".join(f"{n:>38}" for n in names[1:]) + "  seeds")
    tcs = sorted({t for d in ds.values() for t in d["contact_time"].values.tolist()}, reverse=True)
    alphas = sorted({x for d in ds.values() for x in d["alpha"].values.tolist()})
    nan3 = (math.nan, math.nan, 0)
    for tc in tcs:
        for al in alphas:
            cell = {n: d.sel(contact_time=tc, alpha=al) for n, d in ds.items()
                    if tc in d["contact_time"].values and al in d["alpha"].values}
            if not cell:
                continue
            for k in OBS:
                st = {n: _stat(cell[n][k].values.astype(float)) if n in cell and k in cell[n] else nan3 for n in names}
                ms, ss, _ = st[names[0]]
                cols = [f"{_show(k, ms, ss):>30}"]
                for n in names[1:]:
                    m, se, _ = st[n]
                    z = (m - ms) / math.sqrt(se**2 + ss**2) if math.isfinite(se) and math.isfinite(ss) else math.nan
                    cols.append(f"{_show(k, m, se):>30} {z:>7.2f}" if n in cell else f"{'':>38}")
                name = "J_u" if k == "J2_u" else k
                print(f"{tc:>8g} {al:>5g} {name:>6} " + " ".join(cols) + "  " + "/".join(str(st[n][2]) for n in names))
    print("\ncost of the shaking per period, preparation excluded (median over the finished runs, side by side in "
          "this study) [s]")
    for tc in tcs:
        per = {n: _shake_seconds(d.sel(contact_time=tc), a.periods + a.transient) for n, d in ds.items()
               if tc in d["contact_time"].values}
        row = {n: float(np.nanmedian(v)) for n, v in per.items() if np.isfinite(v).any()}
        if row:
            ratio = row["soft"] / row["event"] if "soft" in row and "event" in row else math.nan
            print(f"{tc:>8g}  " + "  ".join(f"{n} {v:.3g}" for n, v in row.items()) + f"   soft/event {ratio:.3g}")
    if a.figure:
        figure(a.figure, ds, a.transient, a.periods)


def figure(path: str, ds: dict, transient: int, periods: int) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    labels = {"J2_u": "$J_u$ (signed $\\sqrt{\\hat J^2}$)", "roll": "roll $R$", "h_cm": "$h_{cm}$ [mm]",
              "v0": "$v_0$ [mm/cs]", "sigma": "$\\sigma$"}
    alphas = sorted({x for d in ds.values() for x in d["alpha"].values.tolist()})
    fig, axes = plt.subplots(len(alphas), len(OBS), figsize=(3.0 * len(OBS), 2.7 * len(alphas)), squeeze=False,
                             constrained_layout=True)
    style = {"soft": ("C0", "o", "soft, $\\mu_w$ = 0.5"), "event": ("C1", "s", "event (rough hard disks)"),
             "event, TC alone": ("C3", "D", "event, no resting rule"),
             "soft, viscous walls": ("C2", "^", "soft, viscous walls ($\\mu_w = \\infty$)"),
             "rigid (contact dynamics)": ("C4", "v", "rigid, contact dynamics (no $t_c$; band: mean ± s.e.)")}
    for i, al in enumerate(alphas):
        for j, k in enumerate(OBS):
            ax = axes[i, j]
            for n, d in ds.items():
                if al not in d["alpha"].values or k not in d:
                    continue
                sub = d.sel(alpha=al)
                tc = sub["contact_time"].values
                st = [_stat(sub[k].sel(contact_time=t).values.astype(float)) for t in tc]
                m, s = np.array([x[0] for x in st]), np.array([x[1] for x in st])
                if k == "J2_u":  # signed square root, error bars propagated
                    s = np.where(np.abs(m) > 0, s / (2 * np.sqrt(np.abs(m))), s)
                    m = np.sign(m) * np.sqrt(np.abs(m))
                col, mk, lab = style[n]
                if n == "rigid (contact dynamics)" and k != "sigma" and np.isfinite(m).any():
                    # no t_c in the rigid bed's dynamics (only in σ): its value is a band across the axis
                    mi, si = float(np.nanmean(m)), float(np.nanmean(s))
                    ax.axhspan(mi - si, mi + si, color=col, alpha=0.2, lw=0)
                    ax.axhline(mi, color=col, ls="--", lw=1, label=lab if (i, j) == (0, 0) else None)
                    continue
                ax.errorbar(tc, m, yerr=s, color=col, marker=mk, ms=4, capsize=2, lw=1,
                            label=lab if (i, j) == (0, 0) else None)
            ax.set_xscale("log")
            if k == "sigma":
                ax.set_yscale("log")
            ax.set_xlabel("$t_c$ [cs]")
            ax.set_ylabel(labels[k])
            ax.set_title(f"$\\alpha$ = {al:g}", fontsize=9)
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=len(labels), fontsize=8)
    fig.suptitle(f"Rough disks ($\\mu$ = 0.5, rotation), N = 100, {transient} + {periods} periods: soft against hard as $t_c$ falls "
                 "(mean ± s.e. over seeds)", fontsize=10)
    fig.savefig(path, dpi=130)
    print(f"\nfigure: {path}")


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", required=True, help="the study's directory")
    p.add_argument("--soft-tcs", default="0.01,0.00316,0.001,0.0003")
    p.add_argument("--event-tcs", default="0.01,0.00316,0.001,0.0003,0.0001")
    p.add_argument("--tc-alone-tcs", default="0.01,0.00316,0.001,0.0003,0.0001",
                   help="the event engine without its resting rule (event_resting = false)")
    p.add_argument("--viscous-tcs", default="0.01,0.00316,0.001", help="the soft bed with viscous walls (α = 2)")
    p.add_argument("--moreau-tcs", default="0.001,0.0001",
                   help="rigid disks by contact dynamics (engine moreau; t_c enters only σ and the soft preparation)")
    p.add_argument("--alphas", default="2,3")
    p.add_argument("--seeds", default="0-2")
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--periods", type=int, default=PAPER["periods"], help="measured periods (a smoke test: fewer)")
    p.add_argument("--transient", type=int, default=PAPER["transient"])
    p.add_argument("--figure", default=None, help="write the figure to this PNG")
    p.add_argument("--report-only", action="store_true", help="run nothing; print what has finished")
    a = p.parse_args(argv)
    sp = specs(a)
    if not a.report_only:
        run_all(a, sp)
    report(a, sp)


if __name__ == "__main__":
    main()
