"""LAMMPS cross-check of vibrobed's contact laws beyond the paper (SPEC §11).

    python benchmarks/lammps_laws.py                    # two-body checks, then the beds
    python benchmarks/lammps_laws.py --only twobody
    python benchmarks/lammps_laws.py --periods 40 --transient 10 --seeds 1,2,3 --tc 0.1,0.0316

Needs the PyPI packages ``lammps`` and ``mpich`` (see ``lammps_reference.py``).

Models compared (ε = 0.9; the side walls multiply every dashpot by 20):

* ``hertz``            Hertz normal force with Tsuji damping, viscous tangential dashpot
* ``linear+fric+rot``  the paper's linear law, Coulomb friction μ = 0.5, rotation
* ``hertz+fric+rot``   Hertz + Tsuji, Coulomb friction μ = 0.5 with K_t ∝ K_H δ^{1/2}, rotation

``walton_braun`` is not compared: LAMMPS ``pair_style granular`` offers the normal
models hooke, hertz, hertz/material, dmt, jkr (and mdr, an elastic–plastic model with
adhesion); none is a linear loading / stiffer linear unloading law.

Mapping of vibrobed's constants (per unit grain mass m0 = 1, ``ContactModel.constants()``)
onto ``pair_style granular`` and ``fix wall/gran granular`` (units lj as mm, cs, m0):

* linear: ``hooke K D_n`` with ``damping velocity`` (η_n = D_n m0 for pairs *and* walls,
  as in vibrobed, whose dashpot is D_n times the paper's mass m0 for a pair of equal
  grains and for a grain on a wall); tangential ``linear_history (2/7)K D_t/D_n μ``.
* hertz: LAMMPS's ``hertz k_n`` gives k_n R_eff^{1/2} δ^{3/2}; vibrobed's K_H of a d0 pair
  (R_eff = d0/4) is ``kn``, of a wall (R_eff = d0/2) ``sqrt(2) kn``, so k_n = kn/sqrt(d0/4)
  for both.  Tsuji-type damping c sqrt(m_eff K_H) δ^{1/4} v_n is LAMMPS's
  ``damp · sqrt(m_eff F_ne/δ)`` (the prefactor shared by ``damping tsuji`` and
  ``damping coeff_restitution``): damp = c.  Neither takes damp directly: tsuji maps
  the given coefficient e through Marshall's polynomial (≤ 1.2728 at e = 0, too small
  for the side walls' 20 c), ``coeff_restitution`` through
  damp = -sqrt(3/2)·2 sqrt(5/6) ln e / sqrt(π² + ln² e) (< sqrt(5)), which inverts in
  closed form, so we use it and pass the e that gives damp = c exactly.  The two-body
  checks below measure that the result is vibrobed's.  Tangential: ``linear_nohistory
  ct 1e4`` (viscous: η_t = ct η_n) or, with friction, ``mindlin (2/7) k_n ct μ``
  (LAMMPS's Mindlin spring is k_t a, a = sqrt(R_eff δ), i.e. (2/7) K_H δ^{1/2}).
* rotation: ``fix nve/sphere disc`` (I = m r²/2 = m d²/8, vibrobed's disk); grain mass
  set directly (``set type 1 mass 1``).
* the side walls: a separate ``fix wall/gran granular`` with every dashpot × 20
  (for hertz: damp = 20 c).

Known differences that remain (not expressible in LAMMPS, or integrator-level):
LAMMPS integrates by velocity Verlet, vibrobed (here) by Gear-5; LAMMPS rescales the
tangential spring to keep its length when projecting it into the new tangent plane
(in 2D the projection is a scalar, so nothing to rescale here); the tangential
viscous law of LAMMPS is still capped at 1e4 |F_n| (never binding in practice);
LAMMPS's pair torque uses the lever arm R − δ/2 (walls: R), vibrobed's R (the
two-body spin after an oblique pair impact differs by ~1e-3 relative, walls agree).
The shaking is a time-dependent gravity g(1 − α sin ωt) in the container frame in LAMMPS
(vibrobed does the same: both integrate in the container frame).
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))

from lammps_reference import _new_lammps, lammps_available  # noqa: E402

import vibrobed  # noqa: E402
from vibrobed import Container, Simulation  # noqa: E402
from vibrobed.contact.model import ContactModel  # noqa: E402
from vibrobed.engines.soft.preparation import place_grains, settle  # noqa: E402
from vibrobed.runner.observables import FluxField  # noqa: E402

D0, A0, ALPHA, EPS, G = 2.0, 1.1, 2.0, 0.9, 1.0
WIDTH = 13 * D0
N_GRAINS = 100
MU = 0.5
XMU_VISCOUS = 1.0e4  # Coulomb cap of the "viscous" tangential law in LAMMPS: never binds
COEFF_RES_MAX = math.sqrt(1.5) * 2.0 * math.sqrt(5.0 / 6.0)  # LAMMPS coeff_restitution damp as e -> 0

MODELS = {
    "hertz": dict(law="hertz", friction=None, rotation=False),
    "linear+fric+rot": dict(law="linear", friction=MU, rotation=True),
    "hertz+fric+rot": dict(law="hertz", friction=MU, rotation=True),
}


def contact_model(name: str, t_c: float) -> ContactModel:
    return ContactModel(restitution=EPS, contact_time=t_c, **MODELS[name]) if name in MODELS else ContactModel(
        restitution=EPS, contact_time=t_c)


def shaking_dt(t_c: float, fraction: float = 50.0) -> tuple[float, int]:
    """dt ≈ t_c/fraction, rounded so a period is a whole number of steps (a multiple of 20)."""
    omega = math.sqrt(ALPHA * G / A0)
    period = 2 * math.pi / omega
    n = 20 * math.ceil(period / (t_c / fraction) / 20)
    return period / n, n


# --- the mapping -------------------------------------------------------------------------------------

def coeff_restitution_input(damp: float) -> float:
    """The coefficient e that LAMMPS's ``damping coeff_restitution`` turns into ``damp`` (Hertz)."""
    x = damp / COEFF_RES_MAX
    if not 0.0 < x < 1.0:
        raise ValueError(f"damping {damp} is outside LAMMPS coeff_restitution's range (0, {COEFF_RES_MAX:.4f})")
    return math.exp(-math.pi * x / math.sqrt(1.0 - x * x))


def lammps_model(cm: ContactModel, where: str) -> str:
    """The ``pair_coeff``/``fix wall/gran granular`` model string of ``cm`` for ``where`` in
    {"pair", "bottom", "side"} (the side walls: every dashpot × wall_factor)."""
    c = cm.constants()
    f = cm.wall_factor if where == "side" else 1.0
    mu = cm.friction
    if cm.law == "linear":
        k = c["kn"] if where == "pair" else c["kn_wall"]
        dn = f * (c["cn"] if where == "pair" else c["cn_wall"])
        xg = (c["ct"] / c["cn"]) if where == "pair" else (c["ct_wall"] / c["cn_wall"])
        if mu is None:
            tang = f"tangential linear_nohistory {xg!r} {XMU_VISCOUS!r}"
        else:
            tang = f"tangential linear_history {cm.tangential_stiffness_ratio * k!r} {xg!r} {mu!r}"
        return f"hooke {k!r} {dn!r} {tang} damping velocity"
    if cm.law == "hertz":
        r_eff = D0 / 4.0 if where == "pair" else D0 / 2.0
        k_h = c["kn"] if where == "pair" else c["kn_wall"]
        k_l = k_h / math.sqrt(r_eff)
        damp = f * (c["cn"] if where == "pair" else c["cn_wall"])
        xg = c["ct"] if where == "pair" else c["ct_wall"]
        if mu is None:
            tang = f"tangential linear_nohistory {xg!r} {XMU_VISCOUS!r}"
        else:
            tang = f"tangential mindlin {cm.tangential_stiffness_ratio * k_l!r} {xg!r} {mu!r}"
        return f"hertz {k_l!r} {coeff_restitution_input(damp)!r} {tang} damping coeff_restitution"
    raise ValueError(f"no LAMMPS pair granular equivalent of the {cm.law} law")


class LammpsBed:
    """Disks of diameter d0, mass 1, in LAMMPS with ``cm``'s contacts: floor at y = 0, side
    walls at x = 0 and ``width`` (if ``walls``), gravity g·(1 − α sin ω t) (container frame)."""

    def __init__(self, cm: ContactModel, positions, velocities, omegas, *, width: float, dt: float,
                 alpha: float = 0.0, gravity: float = G, walls: bool = True, floor: bool = True,
                 skin: float = 0.15 * D0, y_hi: float | None = None, sort: bool = True):
        pos = np.asarray(positions, float)
        vel = np.zeros_like(pos) if velocities is None else np.asarray(velocities, float)
        n = len(pos)
        self.n, self.dt = n, dt
        y_hi = float(pos[:, 1].max()) + 20 * D0 if y_hi is None else y_hi
        y_lo = 0.0 if floor else float(pos[:, 1].min()) - 20 * D0
        lmp = _new_lammps()
        self.lmp = lmp
        lmp.commands_list([
            "units lj", "dimension 2", "atom_style sphere",
            "atom_modify map array" + ("" if sort else " sort 0 0.0"),
            "boundary f fm p", "comm_modify vel yes",
            f"region box block 0 {width!r} {y_lo!r} {y_hi!r} -0.5 0.5", "create_box 1 box",
        ])
        lmp.create_atoms(n, list(range(1, n + 1)), [1] * n, [c for p in pos for c in (p[0], p[1], 0.0)],
                         [c for v in vel for c in (v[0], v[1], 0.0)])
        lmp.commands_list([
            f"set type 1 diameter {D0!r}", "set type 1 mass 1.0",
            "pair_style granular", f"pair_coeff * * {lammps_model(cm, 'pair')}",
            f"neighbor {skin!r} bin", "neigh_modify delay 0 every 1 check yes",
            f"timestep {dt!r}",
            "fix integ all nve/sphere disc" if cm.rotation else "fix integ all nve",
        ])
        if floor:
            lmp.command(f"fix floor all wall/gran granular {lammps_model(cm, 'bottom')} yplane 0.0 NULL")
        if walls:
            lmp.command(f"fix sides all wall/gran granular {lammps_model(cm, 'side')} xplane 0.0 {width!r}")
        omega = math.sqrt(alpha * G / A0) if alpha > 0 else 0.0
        lmp.commands_list([
            f"variable geff equal {gravity!r}*(1.0-{alpha!r}*sin({omega!r}*step*{dt!r}))",
            "fix grav all gravity v_geff vector 0.0 -1.0 0.0", "fix twod all enforce2d", "thermo 0",
        ])
        if omegas is not None:
            om = lmp.numpy.extract_atom("omega")
            for a, w in enumerate(omegas):
                om[a, 2] = w
        m = lmp.numpy.extract_atom("rmass")
        if abs(float(m.min()) - 1.0) > 1e-12 or abs(float(m.max()) - 1.0) > 1e-12:
            raise RuntimeError("unexpected disk mass")
        lmp.command("run 0 post no")

    def advance(self, n: int) -> None:
        self.lmp.command(f"run {n} pre no post no")

    def _by_tag(self, name: str, cols) -> np.ndarray:
        nl = self.lmp.extract_setting("nlocal")
        tag = np.asarray(self.lmp.numpy.extract_atom("id")[:nl])
        a = np.asarray(self.lmp.numpy.extract_atom(name))[:nl, cols]
        out = np.empty_like(a)
        out[tag - 1] = a
        return out

    @property
    def positions(self) -> np.ndarray:
        return self._by_tag("x", slice(0, 2))

    @property
    def velocities(self) -> np.ndarray:
        return self._by_tag("v", slice(0, 2))

    @property
    def angular_velocities(self) -> np.ndarray:
        return self._by_tag("omega", 2)

    def close(self) -> None:
        if self.lmp.get_natoms() != self.n:
            raise RuntimeError(f"LAMMPS lost atoms: {self.lmp.get_natoms()} of {self.n}")
        self.lmp.close()


# --- two-body checks ---------------------------------------------------------------------------------

class _VB:
    """vibrobed with the LammpsBed interface (no gravity unless asked, still container)."""

    def __init__(self, cm, positions, velocities, omegas, *, width, dt, gravity=0.0, **_):
        self.sim = Simulation(positions, velocities, contact=cm, container=Container(width), dt=dt, gravity=gravity,
                              angular_velocities=omegas if cm.rotation else None, skin=0.3 * D0)

    def advance(self, n):
        self.sim.advance(n)

    positions = property(lambda s: s.sim.positions)
    velocities = property(lambda s: s.sim.velocities)
    angular_velocities = property(lambda s: s.sim.angular_velocities)

    def close(self):
        pass


def _make(code, cm, pos, vel, om, width, dt, gravity=0.0, walls=True, floor=True):
    if code == "vibrobed":
        return _VB(cm, pos, vel, om, width=width, dt=dt, gravity=gravity)
    return LammpsBed(cm, pos, vel, om, width=width, dt=dt, gravity=gravity, walls=walls, floor=floor,
                     y_hi=float(np.max(np.asarray(pos)[:, 1])) + 10 * D0)


def _collide(code, cm, kind, speed, tangential=0.0, dt_fraction=2000.0, gap_d0=0.02):
    """Head-on (or oblique) impact without gravity: measured (t_c, ε, Δv_t/v_n, ω after).

    kind: "pair" (two grains approaching at relative normal speed ``speed``, relative tangential
    speed ``tangential``), "bottom" (one grain onto the floor) or "side" (onto the left wall).
    The contact time is counted in steps of dt = t_c/dt_fraction (t_c of the model's pair)."""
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
        body = _VB(cm, pos, vel, om, width=width, dt=dt)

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
    body = (_VB(cm, pos, [[v0, 0.0]], [0.0], width=60 * D0, dt=dt, gravity=G) if code == "vibrobed" else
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
                a = _collide("vibrobed", cm, kind, v)
                b = _collide("lammps", cm, kind, v)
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
                a = _collide("vibrobed", cmo, kind, vn, tangential=vt, gap_d0=1e-4)
                b = _collide("lammps", cmo, kind, vn, tangential=vt, gap_d0=1e-4)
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
        bed = settled_bed("linear+fric+rot", t_c, 1)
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

def settled_bed(name: str, t_c: float, seed: int) -> np.ndarray:
    """vibrobed's settled bed for the model (placed with ``seed``, settled in the still container)."""
    cm = contact_model(name, t_c)
    sim = Simulation(place_grains(N_GRAINS, WIDTH, D0, seed), contact=cm, container=Container(WIDTH), dt=t_c / 50)
    settle(sim, max_time=500)
    return sim.positions


def shake(code: str, name: str, t_c: float, positions, transient: int, periods: int, integrator: str = "gear5",
          dt_fraction: float = 50.0) -> dict:
    """Shake the bed from ``positions`` at rest (relative to the container) with α = 2;
    sample 20 times a period (h_cm, ⟨v²⟩) and at phase 0 (the flux field J, cells of d0)."""
    cm = contact_model(name, t_c)
    dt, nper = shaking_dt(t_c, dt_fraction)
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
            for seed in seeds:
                bed = settled_bed(name, t_c, seed)
                for code in res:
                    res[code].append(shake(code, name, t_c, bed, transient, periods, integrator, dt_fraction))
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
