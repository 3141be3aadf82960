"""The event engine's clock: the vibration's phase ω t reduced exactly, so that it carries no round-off of t.

``math.sin(ω * t)`` rounds its argument ω t by up to ε ω t: 1.2e-12 rad at t = 5000 cs in the paper's box, and
the plate's position A0 sin ω t then carries 1e-12 mm of noise, more than the root finders' tolerance (1e-13 mm).
The kernels therefore take the phase as ω (t − t_ref) + φ_ref (:func:`~vibrobed.engines.event.kernels.flight.phase`),
with t_ref the start of the chunk they run and φ_ref = ω t_ref mod 2π reduced here in exact rational arithmetic
(ω and t_ref are binary fractions, their product is exact as a :class:`~fractions.Fraction`, and 2π is taken to 60
digits). t − t_ref is exact near t_ref and ω (t − t_ref) spans about a period, so the phase carries a few ε · 2π
of round-off at any time (docs/event-engine.md, "The clock").
"""

from __future__ import annotations

import math
from fractions import Fraction

# 2π to 60 significant digits: its error (1e-60) times the periods of any run is far below one ulp of the phase
TWO_PI = 2 * Fraction("3.14159265358979323846264338327950288419716939937510582097494459")


def reduced_phase(omega: float, t: float) -> float:
    """ω t mod 2π, in [0, 2π), for the binary values of ω and t, correctly rounded."""
    if not (math.isfinite(omega) and math.isfinite(t)):
        raise ValueError(f"the clock needs finite ω and t, got {omega!r}, {t!r}")
    x = Fraction(omega) * Fraction(t)
    r = x - math.floor(x / TWO_PI) * TWO_PI
    return float(r)
