"""Contact parameters of the linear spring–dashpot model (paper Eqs. 4–6).

For a central collision the overlap ``x = d0 - r`` obeys ``ẍ + 2 μ ẋ + ω0² x = 0``
(Eq. 4). For two grains the reduced mass is ``m = m0/2``, so ``ω0² = K/m`` and
``μ = D_n``; for a grain against an immovable wall the reduced mass is ``m0``, so
``ω0² = K/m0`` and ``μ = D̃_n/2``. The contact lasts

    t_c = π / sqrt(ω0² − μ²)                     (Eq. 5)

and ends with the restitution

    ε = exp(−μ t_c)                               (Eq. 6)

Both are independent of the impact velocity. Inverting for a pair gives
``μ = −ln ε / t_c`` and ``ω0² = (π/t_c)² + μ²``. Units: mm, cs, m0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


def oscillator_contact(omega0_sq: float, mu: float) -> tuple[float, float]:
    """Contact time [cs] and restitution of the damped linear oscillator (Eqs. 5–6).

    An overdamped contact (``μ² ≥ ω0²``) never rebounds through x = 0: it returns
    ``(inf, 0.0)``.
    """
    disc = omega0_sq - mu * mu
    if disc <= 0.0:
        return math.inf, 0.0
    t_c = math.pi / math.sqrt(disc)
    return t_c, math.exp(-mu * t_c)


@dataclass(frozen=True)
class ContactParameters:
    """Spring and dashpot constants of pairs and walls, per unit grain mass.

    Attributes
    ----------
    spring_per_mass : K/m0 [cs⁻²]
    normal_dissipation : D_n [cs⁻¹] (pairs and bottom)
    tangential_dissipation : D_t [cs⁻¹] (pairs and bottom)
    wall_dissipation_factor : D̃/D on the lateral walls (paper: 20)
    wall_tangential_factor : D̃_t/D_t on the lateral walls (None: ``wall_dissipation_factor``, the paper)
    """

    spring_per_mass: float
    normal_dissipation: float
    tangential_dissipation: float
    wall_dissipation_factor: float = 20.0
    wall_tangential_factor: float | None = None

    @classmethod
    def from_restitution(
        cls,
        restitution: float,
        contact_time: float,
        wall_dissipation_factor: float = 20.0,
        tangential_ratio: float = 1.0,
        wall_tangential_factor: float | None = None,
    ) -> ContactParameters:
        """Invert Eqs. 5–6 exactly for a pair (reduced mass m0/2).

        ``tangential_ratio`` is D_t/D_n (the paper: 1); ``wall_tangential_factor`` is D̃_t/D_t on the
        lateral walls (None: the wall factor, as in the paper).
        """
        if not 0.0 < restitution < 1.0:
            raise ValueError("restitution must lie in (0, 1)")
        if not contact_time > 0.0:
            raise ValueError("contact_time must be > 0")
        mu = -math.log(restitution) / contact_time
        omega0_sq = (math.pi / contact_time) ** 2 + mu * mu
        return cls(
            spring_per_mass=0.5 * omega0_sq,  # K/m0 = (m/m0) ω0², m = m0/2
            normal_dissipation=mu,
            tangential_dissipation=tangential_ratio * mu,
            wall_dissipation_factor=wall_dissipation_factor,
            wall_tangential_factor=wall_tangential_factor,
        )

    @property
    def side_tangential_factor(self) -> float:
        """D̃_t/D_t on the lateral walls."""
        f = self.wall_tangential_factor
        return self.wall_dissipation_factor if f is None else f

    def kernel_constants(self) -> dict[str, float]:
        """The linear law's kernel constants (as ``vibrobed.contact.laws.linear.constants`` names them, per m0):
        K/m0 for pairs and walls, D_n and D_t of pairs and bottom."""
        k, dn, dt = self.spring_per_mass, self.normal_dissipation, self.tangential_dissipation
        return {"kn": k, "kn_wall": k, "k2_ratio": 1.0, "cn": dn, "cn_wall": dn, "ct": dt, "ct_wall": dt}

    # -- derived contact properties ------------------------------------------------
    def pair_contact(self) -> tuple[float, float]:
        """(t_c [cs], ε) of a central grain–grain collision."""
        return oscillator_contact(2.0 * self.spring_per_mass, self.normal_dissipation)

    def bottom_contact(self) -> tuple[float, float]:
        """(t_c [cs], ε) of a grain hitting the bottom head-on (μ = D_n/2)."""
        return oscillator_contact(self.spring_per_mass, 0.5 * self.normal_dissipation)

    def side_wall_contact(self) -> tuple[float, float]:
        """(t_c [cs], ε) of a grain hitting a lateral wall head-on (μ = D̃_n/2)."""
        mu = 0.5 * self.wall_dissipation_factor * self.normal_dissipation
        return oscillator_contact(self.spring_per_mass, mu)

    def summary(self, dt_fraction: float = 50.0) -> dict[str, float]:
        """The figures ``vibrobed params`` prints, with the JSON key names of ``run``."""
        t_c, eps = self.pair_contact()
        t_w, e_w = self.bottom_contact()
        t_s, e_s = self.side_wall_contact()
        return {
            "t_c": t_c,
            "eps": eps,
            "K_over_m0": self.spring_per_mass,
            "D_n": self.normal_dissipation,
            "D_t": self.tangential_dissipation,
            "wall_factor": self.wall_dissipation_factor,
            "D_n_side_wall": self.wall_dissipation_factor * self.normal_dissipation,
            "D_t_side_wall": self.side_tangential_factor * self.tangential_dissipation,
            "t_c_wall": t_w,
            "eps_wall": e_w,
            "t_c_side_wall": t_s,
            "eps_side_wall": e_s,
            "dt_suggested": t_c / dt_fraction,
        } | ({} if self.wall_tangential_factor is None else {"wall_tangential_factor": self.wall_tangential_factor})
