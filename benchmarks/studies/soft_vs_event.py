"""Soft against event-driven: does the soft bed approach the hard-disk bed as t_c falls?

    python -m benchmarks.studies.soft_vs_event agree [--periods 20 --transient 5 --seeds 3 --jobs 2 --prep DIR]
        [--tcs 0.0316,0.01,0.00316,0.001 --alphas 2,3 --wall-factor 20 --tangential-ratio 1
         --wall-tangential-factor F --no-resting --tc-factor F]
    python -m benchmarks.studies.soft_vs_event phase [--periods 20 --transient 5 --seeds 3 --tcs 0.01,0.001 --alphas 2
        --prep DIR --figure PNG]
    python -m benchmarks.studies.soft_vs_event long [--periods 180 --transient 20 --seeds 2 --tcs 0.001,0.00001
        --alphas 1.2,2,3,6 --prep DIR]

The hard-disk limit of the soft model: ``docs/event-engine.md``. The cost of the two engines (per period, and
against N): ``benchmarks.speed.bench_event``.

``agree``: the paper's bed (N = 100, ε = 0.9, wall factor 20) at t_c = 0.0316, 0.01, 0.00316, 0.001 cs and
α = 2, 3, soft and event engines, seeds 0..k-1; prints mean ± s.e. over seeds per engine and
z = (event − soft)/sqrt(se_e² + se_s²). The soft engine prepares its bed at t_c, the event engine takes the soft
bed at max(t_c, 0.01 cs) (``event_prepare_contact_time``). Shorter than the paper's 180 periods.

``long``: whole runs of the paper's length (20 + 180 periods, N = 100) on a grid of α, t_c and seeds, each
reported as finished (its wall time, J, v0, collisions) or stopped (the error), with its deepest overlap between
two grains: what drifts over many periods shows there (the tolerance is 1e-9 d0).

``phase``: where in the period the two engines' beds part. Soft and event runs, with the side walls' tangential
dashpot as in the paper (D̃_t = wall_factor·D_t) and without it (``wall_tangential_factor = 0``), store 40 frames
per period; over the measured periods, per phase bin (mean over periods and seeds) it prints the centre-of-mass
height h_cm, the bed's mean vertical velocity V_z (container frame), the lowest grain's gap above the bottom, the
grains within 1e-3 d0 of a side wall, and the external vertical impulse per grain ΔV_z − ∫a(t)dt over the frame
interval ending there (pair forces cancel in V_z). While the bed rises (from lift-off to the inelastic ball's apex,
with the lowest grain off the bottom at both ends of an interval) only the side walls can give it: its sum per
period is printed per run (bottom contacts between two frames, T/40 apart, are not seen: the D̃_t = 0 runs' value
is the error floor of this measure), with the root mean square over all frames of the bed's mean velocity V_z and
of the grains' velocities about the bed's mean (v0² is about the sum of their squares). ``--figure`` draws h_cm,
V_z and the gap against the phase for the smallest t_c, with the completely inelastic ball (the rigid-block limit)
for reference.
"""

from __future__ import annotations

import argparse
import math
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from benchmarks.protocol_runs import OBS, prepared_dir, run_mode, run_summary
from vibrobed.config import RunConfig
from vibrobed.runner.protocol import Runner, run


def agree(a) -> None:
    tcs = tuple(float(x) for x in a.tcs.split(","))
    alphas = tuple(float(x) for x in a.alphas.split(","))
    extra = {"wall_factor": a.wall_factor, "tangential_ratio": a.tangential_ratio,
             "wall_tangential_factor": a.wall_tangential_factor}
    if a.no_resting:
        extra["event_resting"] = False
    if a.tc_factor is not None:
        extra["event_tc_factor"] = a.tc_factor
    with prepared_dir(a.prep) as prep:
        jobs = [(e, tc, al, sd, a.periods, a.transient, prep, extra) for tc in tcs for al in alphas
                for sd in range(a.seeds) for e in ("soft", "event")]
        jobs.sort(key=lambda j: (j[1], j[0]))  # the costly soft runs at small t_c last, preparations shared
        with ProcessPoolExecutor(a.jobs) as pool:
            res = list(pool.map(run_summary, *zip(*jobs)))
    wtf = "" if a.wall_tangential_factor is None else f", side walls' D~_t/D_t {a.wall_tangential_factor:g}"
    wtf += ", event: TC model alone" if a.no_resting else ""
    wtf += "" if a.tc_factor is None else f", event: TC duration {a.tc_factor:g} t_c"
    print(f"soft vs event, N = 100, eps = 0.9, wall factor {a.wall_factor:g}, D_t/D_n {a.tangential_ratio:g}{wtf}, "
          f"{a.transient} + {a.periods} periods, "
          f"{a.seeds} seeds; mean ± s.e. over seeds; z = (event - soft)/sqrt(se_e^2 + se_s^2)")
    print(f"{'t_c':>8} {'alpha':>5} {'obs':>6} {'soft':>17} {'event':>17} {'z':>6}   TC elastic share, rest share, collisions/period")
    for tc in tcs:
        for al in alphas:
            rows = {e: [r for r in res if r.engine == e and r.contact_time == tc and r.alpha == al]
                    for e in ("soft", "event")}
            for k in OBS:
                m, se = {}, {}
                for e in ("soft", "event"):
                    v = np.array([r.obs[k] for r in rows[e]])
                    m[e], se[e] = v.mean(), v.std(ddof=1) / math.sqrt(v.size) if v.size > 1 else math.nan
                z = (m["event"] - m["soft"]) / math.sqrt(se["event"] ** 2 + se["soft"] ** 2)
                extra = ""
                if k == "J":
                    fr = np.mean([r.tc_elastic_fraction for r in rows["event"]])
                    evp = np.mean([r.events for r in rows["event"]]) / (a.periods + a.transient)
                    rs = np.mean([r.rest_fraction for r in rows["event"]])
                    extra = f"   {fr:.3f}, {rs:.3f}, {evp:.3g}"
                print(f"{tc:>8g} {al:>5g} {k:>6} {m['soft']:>9.4g} ± {se['soft']:<6.2g} {m['event']:>9.4g} ± "
                      f"{se['event']:<6.2g} {z:>6.2f}{extra}")


NB = 40  # phase bins (and frames) per period
WALL_NEAR = 1e-3  # a grain within this many d0 of a side wall counts as touching it


def profile(args):
    """One run's phase profile: (NB, 5) bins of h_cm, V_z, lowest gap, grains at a side wall, external impulse per
    grain; and the external impulse per grain and period while the bed rises off the bottom."""

    engine, tc, alpha, seed, periods, transient, prep, wtf = args
    c = RunConfig(engine=engine, contact_time=tc, alpha=alpha, seed=seed, periods=periods, transient=transient,
                  series_per_period=NB, trajectory_every=1, wall_tangential_factor=wtf)
    ds = run(c, prepared_dir=prep).dataset
    w = math.sqrt(alpha * c.gravity / c.amplitude)
    period = 2.0 * math.pi / w
    keep = ds["frame_time"].values >= transient * period * (1.0 - 1e-12)  # the measured periods only
    t, pos, vel = (ds[k].values[keep] for k in ("frame_time", "traj_position", "traj_velocity"))
    d, width = c.diameter, c.box_width
    x, z = pos[:, :, 0], pos[:, :, 1]
    vz = vel[:, :, 1].mean(axis=1)
    gap = z.min(axis=1) - 0.5 * d
    near = ((x < 0.5 * d + WALL_NEAR * d) | (x > width - 0.5 * d - WALL_NEAR * d)).sum(axis=1)
    b = np.rint((t % period) / period * NB).astype(int) % NB  # the frames sit at the phases k/NB
    # V_z changes by ∫a dt in free flight; what is left is the bottom's and the side walls' impulse
    acc = -c.gravity * np.diff(t) - c.amplitude * w * (np.cos(w * t[1:]) - np.cos(w * t[:-1]))
    ext = np.concatenate([[np.nan], np.diff(vz) - acc])  # over the interval that ends at each frame
    prof = np.array([[np.nanmean(m) for m in (z.mean(axis=1)[b == k], vz[b == k], gap[b == k], near[b == k],
                                              ext[b == k])] for k in range(NB)])
    _, _, t_off, _, t_top = inelastic_ball(alpha, c.gravity, c.amplitude)
    ph0, ph1 = (t[:-1] % period) / period, (t[1:] % period) / period
    rising = (ph0 >= t_off - 1e-9) & (ph1 <= t_top) & (ph1 > ph0) & (gap[:-1] > 0.0) & (gap[1:] > 0.0)
    impulse = float(ext[1:][rising].sum()) / ((t[-1] - t[0]) / period)
    vm = vel.mean(axis=1, keepdims=True)
    block = float(np.sqrt(np.mean(vm[:, 0, 1] ** 2)))
    about = float(np.sqrt(np.mean(np.sum((vel - vm) ** 2, axis=2))))
    return engine, tc, alpha, seed, wtf, prof, impulse, block, about


def inelastic_ball(alpha, gravity=1.0, amplitude=1.1, n=NB):
    """Height and velocity (container frame) of a completely inelastic ball on the shaken bottom, at the phases
    k/n: at rest until a(t) = −g + A0ω² sin ωt turns positive, then free flight until it lands (period 1,
    which holds for α below about 3.7)."""
    w = math.sqrt(alpha * gravity / amplitude)
    period = 2.0 * math.pi / w
    t0 = math.asin(1.0 / alpha) / w

    def flight(t):
        s = t - t0
        return (-0.5 * gravity * s * s - amplitude * (np.sin(w * t) - math.sin(w * t0)) + amplitude * w * math.cos(w * t0) * s,
                -gravity * s - amplitude * w * (np.cos(w * t) - math.cos(w * t0)))

    ts = t0 + np.linspace(0.01 * period, 2.0 * period, 200001)
    land = ts[np.argmax(flight(ts)[0] < 0.0)]
    tb = np.arange(n) / n * period
    tb = np.where(tb < t0, tb + period, tb)  # phase measured from lift-off
    zb, vb = flight(tb)
    fly = tb <= land
    top = ts[np.argmax(flight(ts)[1] < 0.0)]
    return np.where(fly, zb, 0.0), np.where(fly, vb, 0.0), t0 / period, (land / period) % 1.0, top / period


def phase(a) -> None:
    tcs = tuple(float(x) for x in a.tcs.split(","))
    alphas = tuple(float(x) for x in a.alphas.split(","))
    cases = [(e, f) for f in (None, 0.0) for e in ("soft", "event")]
    with prepared_dir(a.prep) as prep:
        jobs = [(e, tc, al, sd, a.periods, a.transient, prep, f) for tc in tcs for al in alphas
                for e, f in cases for sd in range(a.seeds)]
        with ProcessPoolExecutor(a.jobs) as pool:
            res = list(pool.map(profile, jobs))
    names = {None: "walls' D~_t as paper", 0.0: "walls' D~_t = 0"}
    print(f"phase-resolved bed, N = 100, eps = 0.9, wall factor 20, {a.transient} + {a.periods} periods, seeds "
          f"0..{a.seeds - 1}; {NB} frames per period; phase 0 = container at z0 = 0 moving up")
    curves = {}
    for tc in tcs:
        for al in alphas:
            zb, vb, t_off, t_land, t_top = inelastic_ball(al)
            print(f"\nt_c = {tc:g} cs, alpha = {al:g}; completely inelastic ball: lift-off at phase {t_off:.3f}, "
                  f"apex at {t_top:.3f}, lands at {t_land:.3f}, height above its rest {zb.mean():.3f} mm (mean), "
                  f"peak {zb.max():.3f}")
            print("phase        " + " ".join(f"{k / NB:5.2f}" for k in range(0, NB, 2)))
            for e, f in cases:
                rows = [r for r in res if r[:3] == (e, tc, al) and r[4] == f]
                prof = np.mean([r[5] for r in rows], axis=0)
                curves[(tc, al, e, f)] = prof
                imp = [r[6] for r in rows]
                print(f"-- {e}, {names[f]}: side walls' impulse on the rising bed per period and grain "
                      f"{np.mean(imp):+.3f} mm/cs (seeds: {', '.join(f'{v:+.3f}' for v in imp)}); rms of V_z "
                      f"{np.mean([r[7] for r in rows]):.3f}, of the velocities about it {np.mean([r[8] for r in rows]):.3f}"
                      " mm/cs")
                for i, lab in enumerate(("h_cm", "V_z", "gap", "at wall", "impulse")):
                    print(f"  {lab:9s}  " + " ".join(f"{prof[k, i]:5.2f}" for k in range(0, NB, 2)))
    if a.figure:
        _phase_figure(a.figure, curves, min(tcs), alphas[0])


def _phase_figure(path, curves, tc, alpha) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    zb, vb, *_ = inelastic_ball(alpha)
    ph = np.arange(NB) / NB
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.6), constrained_layout=True)
    style = {("soft", None): ("C0", "-", "soft, walls' $\\tilde D_t$ as paper"),
             ("event", None): ("C1", "-", "event, walls' $\\tilde D_t$ as paper"),
             ("soft", 0.0): ("C0", "--", "soft, walls' $\\tilde D_t = 0$"),
             ("event", 0.0): ("C1", "--", "event, walls' $\\tilde D_t = 0$")}
    for (e, f), (col, ls, lab) in style.items():
        prof = curves[(tc, alpha, e, f)]
        axes[0].plot(ph, prof[:, 0] - prof[:, 0].min(), color=col, ls=ls, label=lab)
        axes[1].plot(ph, prof[:, 1], color=col, ls=ls)
        axes[2].plot(ph, prof[:, 2], color=col, ls=ls)
    for ax, ref in ((axes[0], zb), (axes[1], vb), (axes[2], zb)):
        ax.plot(ph, ref, color="0.5", lw=0.8, ls=":", label="inelastic ball" if ax is axes[0] else None)
        ax.set_xlabel("phase $\\omega t / 2\\pi$")
        ax.set_xlim(0, 1)
    axes[0].set_ylabel("$h_{cm}$ above its lowest [mm]")
    axes[1].set_ylabel("bed velocity $V_z$, container frame [mm/cs]")
    axes[2].set_ylabel("lowest grain's gap to the bottom [mm]")
    axes[0].legend(fontsize=7, loc="upper left")
    fig.suptitle(f"Where the soft and hard beds part: N = 100, $\\alpha$ = {alpha:g}, $t_c$ = {tc:g} cs "
                 f"(mean over periods and seeds)", fontsize=10)
    fig.savefig(path, dpi=130)
    print(f"\nfigure: {path}")


def _long_one(args):
    """One whole event run, period by period: finished (wall time, J, v0, collisions) or stopped (the error), and
    its deepest overlap d − |r_i − r_j| [mm] over all pairs, looked at every 50 periods and at the end."""
    from scipy.spatial.distance import pdist

    al, tc, sd, periods, transient, prep = args
    t0 = time.perf_counter()
    runner = Runner(RunConfig(engine="event", contact_time=tc, alpha=al, seed=sd, periods=periods, transient=transient))
    runner.prepare(None if prep is None else Path(prep))
    sim = runner.sim
    worst = 0.0
    head = f"{al:>5g} {tc:>7g} {sd:>4d} {periods:>7d}  "
    try:
        while not runner.done():
            runner.advance_period()
            if runner.period % 50 == 0 or runner.done():
                worst = min(worst, float((pdist(sim.positions) - sim.diameter).min()))
        s = runner.result().summary
        return (f"{head}finished {time.perf_counter() - t0:>6.1f} s  J {s['J']:.3f}  v0 {s['v0']:.3f}  "
                f"collisions {s['events']}  deepest overlap {abs(min(worst, 0.0)):.1e} mm")
    except Exception as e:  # noqa: BLE001 -- reported, the grid goes on
        return f"{head}STOPPED: {e}  (deepest overlap before: {abs(min(worst, 0.0)):.1e} mm)"


def long(a) -> None:
    tcs = tuple(float(x) for x in a.tcs.split(","))
    alphas = tuple(float(x) for x in a.alphas.split(","))
    print(f"event engine, whole runs (N = 100, {a.transient} + {a.periods} periods)")
    print(f"{'alpha':>5} {'t_c':>7} {'seed':>4} {'periods':>7}")
    with prepared_dir(a.prep) as prep:
        jobs = [(al, tc, sd, a.periods, a.transient, prep) for al in alphas for tc in tcs for sd in range(a.seeds)]
        with ProcessPoolExecutor(a.jobs) as pool:
            for line in pool.map(_long_one, jobs):
                print(line, flush=True)


# per mode: the function, and its defaults of periods, transient periods, contact times and accelerations
MODES = {
    "agree": (agree, 20, 5, "0.0316,0.01,0.00316,0.001", "2,3"),
    "phase": (phase, 20, 5, "0.01,0.001", "2"),
    "long": (long, 180, 20, "0.001,0.00001", "1.2,2,3,6"),
}


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("what", choices=tuple(MODES))
    p.add_argument("--periods", type=int, default=None)
    p.add_argument("--transient", type=int, default=None)
    p.add_argument("--seeds", type=int, default=3)
    p.add_argument("--jobs", type=int, default=2, help="runs at once (processes)")
    p.add_argument("--tcs", default=None, help="contact times [cs] (defaults: MODES)")
    p.add_argument("--alphas", default=None, help="accelerations (defaults: MODES)")
    p.add_argument("--wall-factor", type=float, default=20.0, help="agree: the side walls' dissipation factor")
    p.add_argument("--tangential-ratio", type=float, default=1.0, help="agree: D_t/D_n (0: no tangential friction)")
    p.add_argument("--wall-tangential-factor", type=float, default=None,
                   help="agree: the side walls' tangential dashpot D~_t/D_t (default: the wall factor, the paper's)")
    p.add_argument("--no-resting", action="store_true", help="agree: event runs with the TC model alone")
    p.add_argument("--tc-factor", type=float, default=None, help="agree: the event runs' TC duration in units of t_c")
    p.add_argument("--figure", default=None, help="phase: write the figure to this PNG")
    p.add_argument("--prep", default=None, help="directory for the prepared beds (kept; default: a temporary one)")
    run_mode(MODES, p.parse_args(argv))


if __name__ == "__main__":
    main()
