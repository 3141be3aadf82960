"""Container geometry and its vibration (shape and motion, not force).

The box has lateral walls at x = 0 and x = L and a flat bottom; it has no lid.
The whole container translates vertically as z0(t) = A0 sin(ω t) (paper, p. R1762);
α = A0 ω²/g. The engine integrates in the container frame, where the walls are at
rest and the vibration appears as the uniform acceleration
−g + A0 ω² sin(ω t); lab-frame heights are container heights plus z0(t).
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class Container:
    """A box of width ``width`` [mm] shaken as z0(t) = amplitude · sin(omega t).

    ``amplitude`` [mm] = 0 or ``omega`` [cs⁻¹] = 0 is a still container.
    """

    width: float
    amplitude: float = 0.0
    omega: float = 0.0

    @classmethod
    def from_alpha(cls, width: float, amplitude: float, alpha: float, gravity: float) -> Container:
        """Shaken at dimensionless acceleration α = A0 ω²/g."""
        omega = math.sqrt(alpha * gravity / amplitude) if amplitude > 0 and alpha > 0 else 0.0
        return cls(width=width, amplitude=amplitude if omega > 0 else 0.0, omega=omega)

    @property
    def still(self) -> bool:
        return self.amplitude == 0.0 or self.omega == 0.0

    @property
    def period(self) -> float:
        """Vibration period 2π/ω [cs] (inf for a still container)."""
        return math.inf if self.still else 2.0 * math.pi / self.omega

    @property
    def acceleration_amplitude(self) -> float:
        """A0 ω² [mm/cs²]."""
        return self.amplitude * self.omega**2

    def alpha(self, gravity: float) -> float:
        return self.acceleration_amplitude / gravity if gravity > 0 else math.inf

    def z0(self, t):
        """Bottom height in the lab frame [mm]."""
        return self.amplitude * math.sin(self.omega * t)

    def velocity(self, t):
        """Container velocity in the lab frame [mm/cs]."""
        return self.amplitude * self.omega * math.cos(self.omega * t)


def max_grains_in_box(width: float, diameter: float) -> int:
    """Most grains that fit side by side in one layer: floor(L / d0) (a wider bed has no lid limit)."""
    return int(math.floor(width / diameter + 1e-12))
