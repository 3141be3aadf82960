"""The LAMMPS side of the contact-law checks: vibrobed's contact models in LAMMPS ``pair_style granular``.

:class:`LammpsBed` holds disks of d0 = 2 mm and mass 1 with the contacts of a
:class:`~vibrobed.contact.model.ContactModel` and offers the interface of a vibrobed
``Simulation`` that the checks use (``advance``, ``positions``, ``velocities``,
``angular_velocities``, ``close``). Used by ``benchmarks.validation.lammps_laws``,
``benchmarks.studies.friction_dt_study`` and ``benchmarks.speed.bench_laws``; needs the PyPI
packages ``lammps`` and ``mpich`` (see ``benchmarks/validation/lammps_reference.py``).
The laws themselves: ``docs/contact-laws.md``.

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
  checks of ``lammps_laws`` measure that the result is vibrobed's.  Tangential: ``linear_nohistory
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

import math

import numpy as np

from benchmarks.paper_bed import A0, D0, EPS, G
from benchmarks.validation.lammps_reference import new_lammps
from vibrobed.contact.model import ContactModel

MU = 0.5  # Coulomb coefficient of the friction models
XMU_VISCOUS = 1.0e4  # Coulomb cap of the "viscous" tangential law in LAMMPS: never binds
COEFF_RES_MAX = math.sqrt(1.5) * 2.0 * math.sqrt(5.0 / 6.0)  # LAMMPS coeff_restitution damp as e -> 0

MODELS = {
    "hertz": dict(law="hertz", friction=None, rotation=False),
    "linear+fric+rot": dict(law="linear", friction=MU, rotation=True),
    "hertz+fric+rot": dict(law="hertz", friction=MU, rotation=True),
}


def contact_model(name: str, t_c: float, **overrides) -> ContactModel:
    """The model ``name`` of :data:`MODELS` (any other name: the paper's linear law) with ε = 0.9 and
    contact time ``t_c`` [cs]; ``overrides`` are further ``ContactModel`` fields (e.g. ``wall_factor``)."""
    return ContactModel(restitution=EPS, contact_time=t_c, **MODELS.get(name, {}), **overrides)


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
        lmp = new_lammps()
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
