"""Where a curve sampled on a grid crosses a level: the t_c at which the detachment ratio σ (Eq. 10)
drops below 1 (claim 5 of docs/report.md, "The paper's claims"; Fig. 4)."""

from __future__ import annotations

import math

import numpy as np


def log_crossing(x, y, level: float = 1.0, direction: str = "down", ylog: bool = False) -> list[float]:
    """Where ``y`` crosses ``level`` as ``x`` grows, interpolated linearly in log x.

    ``direction`` "down": from above to below; "up": the reverse. ``ylog``: interpolate
    log y instead of y where both neighbours are positive (a straight segment on a
    log-log plot). NaN points and x ≤ 0 are skipped. Between neighbours (x_i, y_i), (x_j, y_j)
    with a = y_i − level, b = y_j − level (or log10(y/level) with ``ylog``), the crossing is
    x = 10^(log x_i + a/(a − b) · (log x_j − log x_i)).
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    keep = np.isfinite(x) & np.isfinite(y) & (x > 0)
    x, y = x[keep], y[keep]
    order = np.argsort(x)
    lx, y = np.log10(x[order]), y[order]
    out = []
    for i in range(len(lx) - 1):
        a, b = y[i] - level, y[i + 1] - level
        if (direction == "down" and a > 0 >= b) or (direction == "up" and a < 0 <= b):
            if ylog and y[i] > 0 and y[i + 1] > 0 and level > 0:
                a, b = math.log10(y[i] / level), math.log10(y[i + 1] / level)
            t = a / (a - b) if a != b else 0.0
            out.append(float(10 ** (lx[i] + t * (lx[i + 1] - lx[i]))))
    return out
