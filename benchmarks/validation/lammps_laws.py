"""LAMMPS cross-check of vibrobed's contact laws beyond the paper (``docs/contact-laws.md``).

    python -m benchmarks.validation.lammps_laws                    # two-body checks, skins, then the beds
    python -m benchmarks.validation.lammps_laws --only twobody
    python -m benchmarks.validation.lammps_laws --periods 40 --transient 10 --seeds 1,2,3 --tc 0.1,0.0316

Needs the PyPI packages ``lammps`` and ``mpich`` (see ``benchmarks/validation/lammps_reference.py``).

Models compared (ε = 0.9; the side walls multiply every dashpot by 20):

* ``hertz``            Hertz normal force with Tsuji damping, viscous tangential dashpot
* ``linear+fric+rot``  the paper's linear law, Coulomb friction μ = 0.5, rotation
* ``hertz+fric+rot``   Hertz + Tsuji, Coulomb friction μ = 0.5 with K_t ∝ K_H δ^{1/2}, rotation

``walton_braun`` is not compared: LAMMPS ``pair_style granular`` offers the normal
models hooke, hertz, hertz/material, dmt, jkr (and mdr, an elastic–plastic model with
adhesion); none is a linear loading / stiffer linear unloading law.

Sections: ``twobody`` (head-on and oblique impacts on a grain, the bottom and a side wall,
and a disk rolling off, against ``ContactModel.summary()`` and LAMMPS), ``skin`` (vibrobed
alone: two Verlet-list skins must give the same trajectory to round-off), ``beds`` (the
paper's bed shaken by both codes: J, h_cm, v0 with z over seeds). How vibrobed's constants
map onto LAMMPS, and what differs: ``benchmarks/validation/lammps_granular.py``.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import sys
import time

import numpy as np

import vibrobed
from benchmarks.paper_bed import A0, ALPHA, D0, EPS, N_GRAINS, WIDTH, G, settled_bed, shaking_dt
from benchmarks.validation.lammps_granular import MODELS, MU, LammpsBed, contact_model
from benchmarks.validation.lammps_reference import lammps_available
from vibrobed import Container, FluxField, Simulation
from vibrobed.contact.model import ContactModel

# --- two-body checks ---------------------------------------------------------------------------------

class VibrobedBody:
    """vibrobed with the LammpsBed interface (no gravity unless asked, still container, Gear-5 unless asked)."""

    def __init__(self, cm, positions, velocities, omegas, *, width, dt, gravity=0.0, integrator="gear5"):
        self.sim = Simulation(positions, velocities, contact=cm, container=Container(width), dt=dt, gravity=gravity,
                              angular_velocities=omegas if cm.rotation else None, skin=0.3 * D0,
                              integrator=integrator)

    def advance(self, n):
        self.sim.advance(n)

    positions = property(lambda s: s.sim.positions)
    velocities = property(lambda s: s.sim.velocities)
    angular_velocities = property(lambda s: s.sim.angular_velocities)

    def close(self):
        pass


def collide(code: str, cm: ContactModel, kind: str, speed: float, tangential: float = 0.0, dt_fraction: float = 2000.0,
            gap_d0: float = 0.02, integrator: str = "gear5") -> dict:
    """Head-on (or oblique) impact without gravity: measured (t_c, ε, Δv_t/v_n, ω after).

    code: "vibrobed" (with ``integrator``) or "lammps". kind: "pair" (two grains approaching at
    relative normal speed ``speed`` [mm/cs], relative tangential speed ``tangential``), "bottom"
    (one grain onto the floor) or "side" (onto the left wall), from a gap of ``gap_d0`` d0.
    The contact time is counted in steps of dt = t_c/dt_fraction (t_c of the model's pair).
    Returns t_c [cs], ε = −v_n'/v_n, Δv_t/v_n and the spin ω after [rad/cs] of the first grain."""
    t_c0 = cm.contact_time
    dt = t_c0 / dt_fraction
    gap = gap_d0 * D0
    width = 40 * D0
    if kind == "pair":
        pos = [[10 * D0, 5 * D0], [10 * D0 + D0 + gap, 5 * D0]]
        vel = [[0.5 * speed, 0.5 * tangential], [-0.5 * speed, -0.5 * tangential]]
    elif kind == "bottom":
        pos = [[10 * D0, 0.5 * D0 + gap]]
        vel = [[tangential, -speed]]
    else:
        pos = [[0.5 * D0 + gap, 5 * D0]]
        vel = [[-speed, tangential]]
    om = [0.0] * len(pos)
    if code == "lammps" and kind == "pair":
        body = LammpsBed(cm, pos, vel, om, width=width, dt=dt, gravity=0.0, walls=False, floor=False)
    elif code == "lammps":
        body = LammpsBed(cm, pos, vel, om, width=width, dt=dt, gravity=0.0, walls=(kind == "side"),
                         floor=(kind == "bottom"))
    else:
        body = VibrobedBody(cm, pos, vel, om, width=width, dt=dt, integrator=integrator)

    def overlap():
        p = body.positions
        if kind == "pair":
            return D0 - float(np.hypot(*(p[1] - p[0])))
        return 0.5 * D0 - (p[0, 1] if kind == "bottom" else p[0, 0])

    def rel():  # (normal approach speed, tangential relative speed of the centres)
        v = body.velocities
        if kind == "pair":  # in the frame of the pair's current normal n (x before the impact)
            p = body.positions
            n = (p[1] - p[0]) / np.hypot(*(p[1] - p[0]))
            d = v[0] - v[1]
            return d[0] * n[0] + d[1] * n[1], -d[0] * n[1] + d[1] * n[0]
        if kind == "bottom":
            return -v[0, 1], v[0, 0]
        return -v[0, 0], v[0, 1]

    vn0, vt0 = rel()
    steps_in = 0
    started = False
    for _ in range(int(50 * dt_fraction)):
        body.advance(1)
        if overlap() > 0:
            started = True
            steps_in += 1
        elif started:
            break
    vn1, vt1 = rel()
    w = body.angular_velocities
    body.close()
    return {"t_c": steps_in * dt, "eps": -vn1 / vn0, "dvt_over_vn": (vt0 - vt1) / vn0, "omega": float(w[0])}


def _rolling(code, cm, v0=1.0):
    """A disk sliding on the bottom without spin, under gravity: its final speed over v0
    (2/3 once it rolls: μ g decelerates it while the torque spins it up, for any μ)."""
    dt = cm.contact_time / 50
    pos = [[10 * D0, 0.5 * D0]]
    body = (VibrobedBody(cm, pos, [[v0, 0.0]], [0.0], width=60 * D0, dt=dt, gravity=G) if code == "vibrobed" else
            LammpsBed(cm, pos, [[v0, 0.0]], [0.0], width=60 * D0, dt=dt, gravity=G, walls=False, floor=True))
    body.advance(int(round(4.0 * v0 / (cm.friction * G) / dt)))  # rolling sets in after v0/(3 μ g)
    v = body.velocities[0, 0]
    body.close()
    return {"v_over_v0": v / v0}


def section_twobody(t_c: float = 0.1) -> None:
    print(f"\n## Two-body checks (no gravity, dt = t_c/2000, t_c = {t_c} cs, ε = {EPS}): vibrobed vs LAMMPS")
    print("   t_c counted in whole steps (resolution t_c/2000); 'expected' = vibrobed's ContactModel.summary()")
    print(f"{'model':>16} {'contact':>8} {'v_n':>6} {'quantity':>12} {'expected':>10} {'vibrobed':>10} {'LAMMPS':>10} "
          f"{'rel.diff':>9}")

    def row(model, contact, vn, q, exp, a, b):
        e = f"{exp:10.5f}" if exp is not None else f"{'-':>10}"
        print(f"{model:>16} {contact:>8} {vn:6.3g} {q:>12} {e} {a:10.5f} {b:10.5f} {(b - a) / a if a else float('nan'):9.2e}")

    for name in ("hertz", "linear+fric+rot", "hertz+fric+rot"):
        cm = contact_model(name, t_c)
        s = cm.summary()
        speeds = (0.25, 1.0, 4.0) if cm.law == "hertz" else (1.0,)
        for kind, tag in (("pair", "pair"), ("bottom", "wall"), ("side", "side_wall")):
            for v in speeds:
                a = collide("vibrobed", cm, kind, v)
                b = collide("lammps", cm, kind, v)
                if cm.law == "hertz":
                    key = {0.25: "quarter", 1.0: "ref", 4.0: "four"}[v]
                    where = {"pair": "pair", "bottom": "bottom", "side": "side_wall"}[kind]
                    tc_exp, e_exp = s[f"t_c_{where}_at_{key}_v_ref"], s[f"eps_{where}_at_{key}_v_ref"]
                else:
                    tc_exp, e_exp = s["t_c" if tag == "pair" else f"t_c_{tag}"], s["eps" if tag == "pair" else f"eps_{tag}"]
                row(name, kind, v, "t_c", tc_exp, a["t_c"], b["t_c"])
                row(name, kind, v, "eps", e_exp, a["eps"], b["eps"])
        if cm.friction is not None:
            # oblique impacts that slide throughout (v_t = 4 v_n > 3 μ(1+ε) v_n, the slip a disk
            # loses to its spin): Δv_t of the centres = μ(1+ε) v_n (Walton). At t_c = 0.01 cs and
            # from a gap of 1e-4 d0, so that the pair's normal turns by < 0.02 rad during the contact.
            cmo = contact_model(name, 0.01)
            for kind in ("pair", "bottom"):
                vn, vt = 1.0, 4.0
                a = collide("vibrobed", cmo, kind, vn, tangential=vt, gap_d0=1e-4)
                b = collide("lammps", cmo, kind, vn, tangential=vt, gap_d0=1e-4)
                eps = s["eps"] if kind == "pair" else s["eps_wall"]
                row(name, kind, vn, "dvt/vn", cm.friction * (1 + eps), a["dvt_over_vn"], b["dvt_over_vn"])
                row(name, kind, vn, "eps", eps, a["eps"], b["eps"])
                row(name, kind, vn, "omega", None, a["omega"], b["omega"])
            a = _rolling("vibrobed", cm)
            b = _rolling("lammps", cm)
            row(name, "roll", 1.0, "v_end/v0", 2.0 / 3.0, a["v_over_v0"], b["v_over_v0"])


# --- neighbour-list invariance (vibrobed alone) ------------------------------------------------------

def section_skin(t_c: float = 0.1, steps: int = 400) -> None:
    """The same bed with two Verlet-list skins (0.1 and 0.2 mm) must follow the same trajectory
    up to round-off: the skin only changes when the list is rebuilt (and the order in which
    the pair forces are summed). A contact's history must survive the rebuilds."""
    print(f"\n## Neighbour-list invariance (vibrobed, Gear-5): skins 0.1 and 0.2 mm, the seed-1 settled bed "
          f"shaken at α = {ALPHA}, t_c = {t_c} cs, {steps} steps")
    print(f"{'model':>16} {'first rebuild (step)':>21} {'max|Δx| before it':>18} {'max|Δx| just after':>19} "
          f"{'max|Δω| just after':>19} {'max|Δx| at the end':>19}")
    dt, _ = shaking_dt(t_c)
    for name in ("linear", "hertz") + tuple(MODELS)[1:] + ("linear+fric", "linear+rot"):
        if name in MODELS:
            cm = contact_model(name, t_c)
        else:
            law = name.split("+")[0]
            cm = ContactModel(law=law, restitution=EPS, contact_time=t_c, friction=MU if "fric" in name else None,
                              rotation="rot" in name)
        bed = settled_bed(contact_model("linear+fric+rot", t_c), t_c, 1)
        sims = [Simulation(bed, contact=cm, container=Container.from_alpha(WIDTH, A0, ALPHA, G), dt=dt, skin=sk)
                for sk in (0.1, 0.2)]
        first, before, after, w_after = None, 0.0, 0.0, 0.0
        for step in range(1, steps + 1):
            dx = float(np.abs(sims[0].positions - sims[1].positions).max())
            st = [s.advance(1) for s in sims]
            if first is None and (st[0].rebuilds or st[1].rebuilds):
                first, before = step, dx
                after = float(np.abs(sims[0].positions - sims[1].positions).max())
                w_after = float(np.abs(sims[0].angular_velocities - sims[1].angular_velocities).max())
        end = float(np.abs(sims[0].positions - sims[1].positions).max())
        print(f"{name:>16} {first if first else '-':>21} {before:18.2e} {after:19.2e} {w_after:19.2e} {end:19.2e}")


# --- the beds ----------------------------------------------------------------------------------------

def shake(code: str, cm: ContactModel, positions, transient: int, periods: int, integrator: str = "gear5",
          dt_fraction: float = 50.0) -> dict:
    """Shake the bed from ``positions`` [mm] at rest (relative to the container) with α = 2 in
    ``code`` ("vibrobed" or "lammps") with contacts ``cm``, dt ≈ t_c/``dt_fraction``;
    sample 20 times a period (h_cm, ⟨v²⟩) and at phase 0 (the flux field J, cells of d0).
    Returns J, h_cm [mm], v0 = sqrt⟨v²⟩ [mm/cs], the wall time per step [µs] and dt [cs]."""
    dt, nper = shaking_dt(cm.contact_time, dt_fraction)
    chunk = nper // 20
    if code == "vibrobed":
        body = Simulation(positions, contact=cm, container=Container.from_alpha(WIDTH, A0, ALPHA, G), dt=dt,
                          integrator=integrator)
    else:
        body = LammpsBed(cm, positions, None, None, width=WIDTH, dt=dt, alpha=ALPHA)
    t0 = time.perf_counter()
    body.advance(transient * nper)
    flux = FluxField(WIDTH, D0)
    old = body.positions
    hs, v2s = [], []
    for _ in range(periods):
        for _k in range(20):
            body.advance(chunk)
            p, v = body.positions, body.velocities
            hs.append(float(p[:, 1].mean()))
            v2s.append(float((v * v).sum(axis=1).mean()))
        flux.update(old, p)
        old = p
    wall = time.perf_counter() - t0
    body.close() if code == "lammps" else None
    return {"J": flux.J, "h_cm": float(np.mean(hs)), "v0": math.sqrt(float(np.mean(v2s))),
            "us_per_step": wall / ((transient + periods) * nper) * 1e6, "dt": dt}


def _mse(xs):
    m = statistics.fmean(xs)
    se = statistics.stdev(xs) / math.sqrt(len(xs)) if len(xs) > 1 else float("nan")
    return m, se


def section_beds(names, tcs, seeds, transient, periods, integrator="gear5", dt_fraction=50.0,
                 codes=("vibrobed", "lammps")) -> None:
    print(f"\n## Beds: N = {N_GRAINS}, L = 13 d0, α = {ALPHA}, ε = {EPS}, A0 = {A0} mm; vibrobed's settled bed "
          f"(seeds {','.join(map(str, seeds))}) shaken from rest by both codes;")
    print(f"   {transient} periods discarded, then {periods} measured (J: phase-0 samples, cells of d0, container frame; "
          f"h_cm, v0: 20 samples a period); vibrobed {integrator}, LAMMPS velocity Verlet, same dt = t_c/{dt_fraction:g}"
          + ("" if "lammps" in codes else "; vibrobed only"))
    print("   mean ± s.e. over seeds; z = (LAMMPS − vibrobed)/sqrt(se_v² + se_L²)")
    print(f"{'model':>16} {'t_c':>7} {'dt':>9} {'obs':>5} {'vibrobed':>17} {'LAMMPS':>17} {'z':>6}   per-seed vibrobed | LAMMPS")
    for name in names:
        for t_c in tcs:
            res = {"vibrobed": [], "lammps": []}
            if "lammps" not in codes:  # vibrobed alone (a time-step study): the LAMMPS column repeats it
                res = {"vibrobed": []}
            cm = contact_model(name, t_c)
            for seed in seeds:
                bed = settled_bed(cm, t_c, seed)
                for code in res:
                    res[code].append(shake(code, cm, bed, transient, periods, integrator, dt_fraction))
            dt = res["vibrobed"][0]["dt"]
            for obs in ("J", "h_cm", "v0"):
                a = [r[obs] for r in res["vibrobed"]]
                b = [r[obs] for r in res.get("lammps", res["vibrobed"])]
                (ma, sa), (mb, sb) = _mse(a), _mse(b)
                z = (mb - ma) / math.hypot(sa, sb) if math.hypot(sa, sb) > 0 else float("nan")
                per = " ".join(f"{x:.3g}" for x in a) + " | " + " ".join(f"{x:.3g}" for x in b)
                print(f"{name:>16} {t_c:7.4g} {dt:9.3g} {obs:>5} {ma:8.4g} ± {sa:6.2g} {mb:8.4g} ± {sb:6.2g} {z:6.2f}   {per}")
            ua = statistics.median(r["us_per_step"] for r in res["vibrobed"])
            ub = statistics.median(r["us_per_step"] for r in res.get("lammps", res["vibrobed"]))
            print(f"{name:>16} {t_c:7.4g} {'':>9} {'us/st':>5} {ua:8.3g} {'':>8} {ub:8.3g}   (wall time incl. sampling)")
            sys.stdout.flush()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--only", choices=("twobody", "skin", "beds"))
    ap.add_argument("--models", default=",".join(MODELS))
    ap.add_argument("--tc", default="0.1,0.0316")
    ap.add_argument("--seeds", default="1,2,3")
    ap.add_argument("--transient", type=int, default=20)
    ap.add_argument("--periods", type=int, default=180)
    ap.add_argument("--integrator", default="gear5", help="vibrobed's integrator in the beds (gear5, verlet)")
    ap.add_argument("--dt-fraction", type=float, default=50.0, help="dt = t_c/this in the beds (both codes)")
    ap.add_argument("--codes", default="vibrobed,lammps", help="vibrobed alone: a time-step study, no LAMMPS")
    a = ap.parse_args(argv)
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    if not lammps_available():
        print("lammps is not available (pip install lammps mpich)")
        return 1
    import lammps  # noqa: PLC0415

    print(f"# vibrobed {vibrobed.__version__} vs LAMMPS {lammps.__version__}, 1 core each")
    if a.only in (None, "twobody"):
        section_twobody()
    if a.only in (None, "skin"):
        section_skin()
    if a.only in (None, "beds"):
        section_beds(a.models.split(","), [float(x) for x in a.tc.split(",")], [int(s) for s in a.seeds.split(",")],
                     a.transient, a.periods, a.integrator, a.dt_fraction, tuple(a.codes.split(",")))
    return 0


if __name__ == "__main__":
    sys.exit(main())
