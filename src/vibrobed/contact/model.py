"""A contact model: a normal law, a tangential law, rotation and polydispersity.

Everything is set by (ε, t_c) of two grains of diameter d0, as in the paper
(docs/contact-laws.md), plus the law's own parameters (what it declares: :mod:`.law`).
:meth:`ContactModel.constants` gives what the kernels need (per unit grain mass m0);
:meth:`ContactModel.summary` what a user reads: every derived constant and the resulting
head-on (t_c, ε) of a pair, of the bottom and of a side wall, and the law's own figures
(Hertz: at v_ref/4, v_ref and 4 v_ref, since its contact time depends on the speed).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import ModuleType

from vibrobed.contact.law import Law
from vibrobed.contact.registry import LAW_NAMES, law, law_id

DEFAULT_TANGENTIAL_STIFFNESS_RATIO = 2.0 / 7.0


def law_module(name: str) -> ModuleType:
    """The module of law ``name`` (its declarations, checked: ``vibrobed.contact.registry.law(name)``)."""
    return law(name).module


@dataclass(frozen=True)
class ContactModel:
    """Contact law and options of a run.

    law : a name of :data:`~vibrobed.contact.registry.LAW_NAMES` (``linear``: the paper's).
    restitution, contact_time : ε and t_c [cs] of a head-on d0 pair (Hertz: at ``reference_velocity``).
    wall_factor : the lateral walls multiply every dashpot by this (paper: 20).
    wall_tangential_factor : the lateral walls' tangential dashpot factor instead (None: wall_factor).
    tangential_ratio : D_t / D_n of the viscous tangential dashpot.
    reference_velocity : v_ref [mm/cs] of the Hertz law's (ε, t_c); a law's parameters are fields
    of the same name as in the run configuration, and the law reads those it declares.
    friction : Coulomb coefficient μ; None is the paper's purely viscous tangential law.
    wall_friction, bottom_friction : the side walls' and the bottom's Coulomb coefficient (with the tangential
    spring, history per grain and wall). None: as the pairs (the paper's viscous, unbounded dashpot, or μ
    with pair friction); inf: the paper's viscous wall whatever the pairs do.
    tangential_stiffness_ratio : K_t over the normal stiffness (Coulomb friction).
    rotation : grains rotate (I = m d²/8).
    diameter_spread : w of the diameters d0 (1 ± w) (0: equal grains).
    clip_normal : clip attractive normal forces to zero.
    """

    law: str = "linear"
    restitution: float = 0.9
    contact_time: float = 0.01
    wall_factor: float = 20.0
    wall_tangential_factor: float | None = None
    tangential_ratio: float = 1.0
    reference_velocity: float = 1.0
    friction: float | None = None
    wall_friction: float | None = None
    bottom_friction: float | None = None
    tangential_stiffness_ratio: float = DEFAULT_TANGENTIAL_STIFFNESS_RATIO
    rotation: bool = False
    diameter_spread: float = 0.0
    clip_normal: bool = False

    def __post_init__(self):
        if self.law not in LAW_NAMES:
            raise ValueError(f"law: unknown contact law {self.law!r} (known: {', '.join(LAW_NAMES)})")
        if not 0.0 < self.restitution <= 1.0:  # 1: no dissipation (energy tests); runs take (0, 1)
            raise ValueError("restitution must lie in (0, 1]")
        if not self.contact_time > 0.0:
            raise ValueError("contact_time must be > 0")
        if self.friction is not None and not (math.isfinite(self.friction) and self.friction >= 0.0):
            raise ValueError("friction: the Coulomb coefficient must be finite and >= 0")
        for name in ("wall_friction", "bottom_friction"):
            mu = getattr(self, name)
            if mu is not None and not mu >= 0.0:  # inf allowed: the paper's viscous wall
                raise ValueError(f"{name}: the Coulomb coefficient must be >= 0 (inf: the viscous wall)")
        f = self.wall_tangential_factor
        if f is not None and not (math.isfinite(f) and f >= 0.0):
            raise ValueError("wall_tangential_factor: must be finite and >= 0")

    @property
    def side_tangential_factor(self) -> float:
        """The factor of the lateral walls' tangential dashpot."""
        return self.wall_factor if self.wall_tangential_factor is None else self.wall_tangential_factor

    @property
    def law_id(self) -> int:
        """The law's index in :data:`~vibrobed.contact.registry.LAW_NAMES`."""
        return law_id(self.law)

    @property
    def law_spec(self) -> Law:
        """The law's declarations (:class:`~vibrobed.contact.law.Law`)."""
        return law(self.law)

    @property
    def coulomb(self) -> bool:
        return self.friction is not None

    def _wall_law(self, mu: float | None) -> tuple[bool, float]:
        if mu is None:
            return self.coulomb, float(self.friction or 0.0)
        return (False, 0.0) if math.isinf(mu) else (True, float(mu))

    @property
    def side_coulomb(self) -> tuple[bool, float]:
        """(Coulomb, μ_w) of the side walls' tangential law (False: the viscous dashpot, unbounded)."""
        return self._wall_law(self.wall_friction)

    @property
    def bottom_coulomb(self) -> tuple[bool, float]:
        """(Coulomb, μ) of the bottom's tangential law."""
        return self._wall_law(self.bottom_friction)

    @property
    def wall_modes(self) -> int:
        """The walls' tangential laws for the kernels: bit 0 the side walls Coulomb, bit 1 the bottom."""
        return int(self.side_coulomb[0]) | 2 * int(self.bottom_coulomb[0])

    @property
    def has_history(self) -> bool:
        """Per-pair history to keep: the Coulomb spring, or the slot the law declares (``HISTORY``)."""
        return self.coulomb or bool(self.law_spec.history)

    @property
    def wall_history(self) -> bool:
        """Per grain and wall history to keep: the pairs' reasons, or a Coulomb wall's spring."""
        return self.has_history or self.wall_modes != 0

    def constants(self) -> dict[str, float]:
        """The law's kernel constants (``kn``, ``kn_wall``, ``k2_ratio``, ``cn``, ``cn_wall``, ``ct``, ``ct_wall``)."""
        spec = self.law_spec
        return spec.constants(self.restitution, self.contact_time, tangential_ratio=self.tangential_ratio,
                              wall_factor=self.wall_factor, **spec.values(self))

    def summary(self, dt_fraction: float = 50.0) -> dict[str, float | str | None]:
        """Derived constants and head-on (t_c, ε) of pairs, the bottom and the side walls."""
        spec = self.law_spec
        c = self.constants()
        out: dict[str, float | str | None] = {"law": self.law}
        at = spec.contacts(c, self.wall_factor, self.reference_velocity)
        out["t_c"], out["eps"] = at["pair"]
        out["t_c_wall"], out["eps_wall"] = at["bottom"]
        out["t_c_side_wall"], out["eps_side_wall"] = at["side_wall"]
        out.update(spec.derived(c, self.wall_factor, self.side_tangential_factor))
        out["wall_factor"] = self.wall_factor
        if self.wall_tangential_factor is not None:
            out["wall_tangential_factor"] = self.wall_tangential_factor
        out.update(spec.extra_summary(c, self.wall_factor, spec.values(self)))
        out["friction"] = self.friction
        for name in ("wall_friction", "bottom_friction"):
            if getattr(self, name) is not None:
                out[name] = getattr(self, name)
        if self.coulomb or self.wall_modes:
            out["tangential_stiffness_ratio"] = self.tangential_stiffness_ratio
        out["rotation"] = self.rotation
        out["diameter_spread"] = self.diameter_spread
        out["dt_suggested"] = float(out["t_c"]) / dt_fraction
        return out
