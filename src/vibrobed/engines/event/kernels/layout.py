"""Named records and constants shared by the event engine's Python side and its kernels.

The kernels read their parameters by name, never by slot (numba reads the fields of a numpy
structured record as attributes):

* ``PARAMS`` — every constant of a run: geometry, vibration, collision rules, cells, tolerances
  (one record, float and int fields; :func:`new_params`).
* ``REPORT`` — what :func:`~vibrobed.engines.event.kernels.loop.run_events` says about a chunk: its
  status (an :class:`Error`), the events popped, the collisions by kind, and where it stopped.
* :class:`Report` — the same, read back as Python numbers (:func:`read_report`).
* :class:`Error` — why the engine stopped; its values do not clash with the soft engine's
  (:class:`vibrobed.engines.soft.kernels.layout.Error`, 0–5): 0 is "no error" in both, the event
  engine's failures are 101–105.

The hot loop takes both as one-element arrays (``params[0]``, ``report[0]``) and hands the record ``p`` to the
kernels it calls, which read ``p.omega``, ``p.nx``, …

The per-grain state stays a float array ``st`` of shape (N, ``N_ST``), one row per grain, at the
columns ``ST_*`` below: the grain's reference record (x, z, vx, vz, t0, sin ω t0, cos ω t0), its
resting flag and its spin. Units: mm, cs, mm/cs; container frame.
"""

from __future__ import annotations

from collections import namedtuple
from enum import IntEnum

import numpy as np

__all__ = [
    "CELL_MARGIN", "EPS", "ERROR_TEXT", "ERR_BELOW", "ERR_NONE", "ERR_OVERLAP", "ERR_ROOT", "ERR_STORM", "ERR_TIME",
    "EV_BOTTOM", "EV_CELL_X", "EV_CELL_Z", "EV_LEFT", "EV_NONE", "EV_PAIR", "EV_RECHECK", "EV_RIGHT", "Error",
    "MAX_ROOT_ITER", "N_ST", "OVERLAP_TOLERANCE", "PARAMS", "REPORT", "ROOT_DIP", "ROOT_MIN_STEP", "ROOT_TOLERANCE", "ROUNDOFF",
    "ROUNDOFF_ULPS", "SEPARATE", "ST_COS", "ST_REST", "ST_SIN", "ST_T0", "ST_VX", "ST_VZ", "ST_W", "ST_X", "ST_Z", "TOUCH",
    "Report", "new_params", "new_report", "read_report",
    # the names of vibrobed 0.2
    "E_BELOW", "E_NONE", "E_OVERLAP", "E_ROOT", "E_STORM", "E_TIME", "IP_NX", "IP_NZ", "P_A",
    "P_CELL_MARGIN", "P_CH", "P_CW", "P_D", "P_EPS", "P_EPS_B", "P_EPS_W", "P_FTOL", "P_G", "P_HMIN", "P_HORIZON",
    "P_L", "P_M", "P_OMEGA", "P_OVERLAP_TOL", "P_R", "P_REST", "P_SAMPLE_DT", "P_TAN", "P_TAN_B", "P_TAN_W", "P_TC",
    "R_ELASTIC", "R_EVENTS", "R_FIXED", "R_GRAIN", "R_OTHER", "R_PAIR", "R_REST", "R_STATUS", "R_WAKE", "R_WALL",
    "REST",
]


class Error(IntEnum):
    """Why an event kernel stopped (``REPORT["status"]``)."""

    NONE = 0
    OVERLAP = 101
    TIME = 102
    STORM = 103
    ROOT = 104
    BELOW = 105


# plain ints for the kernels (numba compares and returns them as int64)
ERR_NONE, ERR_OVERLAP, ERR_TIME, ERR_STORM, ERR_ROOT, ERR_BELOW = (int(e) for e in Error)

ERROR_TEXT = {
    Error.OVERLAP: "overlap found (two grains closer than d0 and approaching)",
    Error.TIME: "an event time was negative or not finite",
    Error.STORM: "event storm: more events than the cap allows (inelastic collapse?)",
    Error.ROOT: "the bottom root finder did not converge",
    Error.BELOW: "a grain's centre fell below d0/2 above the bottom",
}

# -- the per-grain state: columns of st -------------------------------------------------------
ST_X = 0  # x0 [mm] at the reference time
ST_Z = 1  # z0 [mm]
ST_VX = 2  # vx [mm/cs] (constant in flight)
ST_VZ = 3  # vz0 [mm/cs] at the reference time
ST_T0 = 4  # the reference time t0 [cs]
ST_SIN = 5  # sin ω t0 (the reduced phase of the clock)
ST_COS = 6  # cos ω t0
ST_REST = 7  # 1.0: at rest on its support, fixed in the container frame; 0.0: flying
ST_W = 8  # angular velocity ω [1/cs] (rough disks; constant in flight, 0 at rest)
N_ST = 9

# -- event kinds (a grain's pending event) ----------------------------------------------------
EV_PAIR, EV_BOTTOM, EV_LEFT, EV_RIGHT, EV_CELL_X, EV_CELL_Z, EV_RECHECK, EV_NONE = range(8)

# -- the parameter record ---------------------------------------------------------------------
PARAMS = np.dtype([
    ("radius", np.float64),  # d/2 [mm]
    ("diam", np.float64),  # hard-core diameter d [mm]
    ("width", np.float64),  # box width L [mm]
    ("grav", np.float64),  # g [mm/cs²]
    ("amp", np.float64),  # A0 [mm] (0: a still box)
    ("omega", np.float64),  # ω [cs⁻¹]
    ("t_ref", np.float64),  # the clock's reference time [cs]: the start of the chunk (vibrobed.engines.event.clock)
    ("phase_ref", np.float64),  # ω t_ref mod 2π, reduced exactly; the phase at t is ω (t − t_ref) + phase_ref
    ("tc", np.float64),  # the TC model's duration t_c [cs] (also the resting rule's)
    ("eps_pair", np.float64),  # normal restitution of a pair
    ("tan_pair", np.float64),  # tangential factor of a pair
    ("eps_bottom", np.float64),  # the bottom's (and an immovable partner's) normal restitution
    ("tan_bottom", np.float64),  # and tangential factor
    ("eps_side", np.float64),  # the side walls' normal restitution
    ("tan_side", np.float64),  # and tangential factor
    ("cell_w", np.float64),  # cell width [mm]
    ("cell_h", np.float64),  # cell height [mm]
    ("acc_bound", np.float64),  # M = g + A0 ω² [mm/cs²], the bound of |a(t)|
    ("overlap_tol", np.float64),  # an approaching pair closer than d − this [mm] is an error
    ("sample_dt", np.float64),  # the time between two samples of the averages [cs]
    ("horizon", np.float64),  # the longest prediction [cs] (one period; 10 cs in a still box)
    ("root_tol", np.float64),  # a root is accepted within this gap [mm]
    ("root_min_step", np.float64),  # the root finders' smallest step [cs]
    ("cell_margin", np.float64),  # a grain changes cell this far beyond an edge [mm]
    # rough disks (kernels/rough.py): Coulomb μ (< 0: the partner keeps the viscous tangential factor above) and
    # the sticking restitution β0 of a pair, the bottom (and an immovable partner) and the side walls, and I/m [mm²]
    # (inf: no rotation)
    ("mu_pair", np.float64),
    ("mu_bottom", np.float64),
    ("mu_side", np.float64),
    ("beta_pair", np.float64),
    ("beta_bottom", np.float64),
    ("beta_side", np.float64),
    ("inertia", np.float64),
    ("resting", np.int64),  # 1: resting contacts on; 0: the TC model alone
    ("nx", np.int64),  # cells across
    ("nz", np.int64),  # cell rows
], align=True)

REPORT = np.dtype([
    ("status", np.int64),  # an Error value
    ("events", np.int64),  # events popped in the chunk (bookkeeping included; the cap applies to it)
    ("grain", np.int64),  # where it stopped: the grain
    ("other", np.int64),  # and its partner (−1: none)
    ("pair", np.int64),  # pair collisions
    ("wall", np.int64),  # wall collisions (bottom and sides)
    ("elastic", np.int64),  # collisions the TC rule made elastic
    ("rest", np.int64),  # comings to rest
    ("wake", np.int64),  # lift-offs of the resting bed
    ("fixed", np.int64),  # bounces off the resting bed as off an immovable partner
    ("time", np.float64),  # where it stopped: the time [cs]
], align=True)


Report = namedtuple("Report", REPORT.names)


def new_params() -> np.ndarray:
    """A zeroed one-element array of ``PARAMS`` (its element ``[0]`` is the record; writing a field of it writes
    the array)."""
    return np.zeros(1, PARAMS)


def new_report() -> np.ndarray:
    """A zeroed one-element array of ``REPORT``, which the hot loop fills."""
    return np.zeros(1, REPORT)


def read_report(report: np.ndarray) -> Report:
    """The report's fields as Python ints (``time``: a float), in one read."""
    return Report._make(report[0].item())


# -- kernel constants (numerical guards, not physics) -----------------------------------------
# a grain rests on another when their centres are closer than d (1 + this) and it is the upper one
TOUCH = 1e-6
# relative round-off of a pair's approach rate d·|v| (velocities of size |v| subtracted)
ROUNDOFF = 1e-14
EPS = 2.220446049250313e-16  # float64 machine epsilon
# a flying grain found touching a resting one without approaching it leaves at this × |a| t_c (round-off guard)
SEPARATE = 1e-9
MAX_ROOT_ITER = 100_000
# a root search in contact within root_tol but not approaching lets the gap fall at most this × root_tol below
# min(gap, 0) in a step (the deepest overlap it can add; docs/event-engine.md, "Free flight and collision times")
ROOT_DIP = 1e-3

# -- the Python side's tolerances (they set PARAMS fields) -------------------------------------
OVERLAP_TOLERANCE = 1e-9  # [d0]: an approaching pair closer than d0 (1 − this) is an error
ROOT_TOLERANCE = 1e-13  # [mm]: a root is accepted within this gap (or ROUNDOFF_ULPS ulp of the box, if larger)
ROUNDOFF_ULPS = 8  # a gap computed from coordinates of size s is exact to a few ulp of s (3 in |r_i − r_j| − d)
ROOT_MIN_STEP = 1e-10  # [cs]: the root finder's smallest step (at tangencies)
CELL_MARGIN = 1e-6  # [d0]: a grain changes cell this far beyond an edge

# -- the names of vibrobed 0.2 (``vibrobed.engine.event``), kept for the 0.2 import path --------
# 0.2 indexed float and int parameter arrays and a report array by these slots; they are now the field
# names of PARAMS and REPORT, so that ``sim.P[P_TC]`` and ``report[0][R_PAIR]`` still read the same value.
P_R, P_D, P_L, P_G, P_A, P_OMEGA, P_TC = "radius", "diam", "width", "grav", "amp", "omega", "tc"
P_EPS, P_TAN, P_EPS_B, P_TAN_B, P_EPS_W, P_TAN_W = "eps_pair", "tan_pair", "eps_bottom", "tan_bottom", "eps_side", "tan_side"
P_CW, P_CH, P_M, P_OVERLAP_TOL, P_SAMPLE_DT, P_HORIZON = "cell_w", "cell_h", "acc_bound", "overlap_tol", "sample_dt", "horizon"
P_FTOL, P_HMIN, P_CELL_MARGIN, P_REST = "root_tol", "root_min_step", "cell_margin", "resting"
IP_NX, IP_NZ = "nx", "nz"
R_STATUS, R_EVENTS, R_GRAIN, R_OTHER, R_PAIR, R_WALL = "status", "events", "grain", "other", "pair", "wall"
R_ELASTIC, R_REST, R_WAKE, R_FIXED = "elastic", "rest", "wake", "fixed"
E_NONE, E_OVERLAP, E_TIME, E_STORM, E_ROOT, E_BELOW = Error
REST = ST_REST
