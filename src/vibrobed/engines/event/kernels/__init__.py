"""Compiled kernels of the event-driven hard-disk engine (numba); docs/event-engine.md.

One job a module:

* :mod:`.layout` — the records ``PARAMS`` and ``REPORT``, the error codes :class:`Error`, the columns of the
  per-grain state ``st`` and the event kinds;
* :mod:`.flight` — the exact free flight in the container frame, a(t) and its lift-off times, the samples of the
  time averages;
* :mod:`.roots` — the root finders of the bottom, the cell edges and a resting partner;
* :mod:`.queue` — the indexed binary heap of pending events;
* :mod:`.cells` — the cell lists;
* :mod:`.predict` — a grain's next event, and the queue built from the state;
* :mod:`.resting` — coming to rest, waking, being held from below;
* :mod:`.loop` — :func:`run_events`, the hot loop;
* :mod:`.separate` — pushing a soft bed's overlaps apart (used by :mod:`vibrobed.engines.event.preparation`).

This package is also what the 0.2 path ``vibrobed.engine.event`` imports (with a DeprecationWarning): its kernels
and, as the field names of the records, its old slot names (``P_TC``, ``R_PAIR``, …; :mod:`.layout`).
"""

from vibrobed import _jit  # noqa: F401  (sets the kernel cache before any kernel is defined)
from vibrobed.engines.event.kernels.cells import cell_insert, cell_remove, place_in_cells
from vibrobed.engines.event.kernels.flight import accel, first_lift_off, flight, flight_z, lift_off, move_to, phase, pressed_from, sample
from vibrobed.engines.event.kernels.layout import *  # noqa: F403  (the records, codes, columns and 0.2 names)
from vibrobed.engines.event.kernels.layout import ERROR_TEXT, N_ST, PARAMS, REPORT, Error, Report, new_params, new_report, read_report
from vibrobed.engines.event.kernels.loop import run_events
from vibrobed.engines.event.kernels.predict import build_queue, pair_time, predict, predict_rest
from vibrobed.engines.event.kernels.queue import heap_fix
from vibrobed.engines.event.kernels.resting import set_rest, supported, wake_from
from vibrobed.engines.event.kernels.roots import first_root, pair_root, resting_gap

__all__ = ["ERROR_TEXT", "N_ST", "PARAMS", "REPORT", "Error", "Report", "accel", "build_queue", "cell_insert", "cell_remove",
           "first_lift_off", "first_root", "flight", "flight_z", "heap_fix", "lift_off", "move_to", "new_params",
           "new_report", "pair_root", "phase", "pressed_from", "read_report", "pair_time", "place_in_cells", "predict", "predict_rest", "resting_gap",
           "run_events", "sample", "set_rest", "supported", "wake_from"]
