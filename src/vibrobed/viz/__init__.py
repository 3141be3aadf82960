"""Drawing: the paper's figures (:mod:`~vibrobed.viz.figures`), the onset figures
(:mod:`~vibrobed.viz.onsets`), their shared helpers (:mod:`~vibrobed.viz.common`), and the trajectory
of a run, animated or exported (:mod:`~vibrobed.viz.trajectory`). What the figures compute is in
:mod:`vibrobed.analysis`.

vibrobed 0.2's ``vibrobed.plots`` is this package (``vibrobed._compat``): its names are here, those
that 0.3 keeps in :mod:`vibrobed.analysis` too, until 0.4 (not ``Stat``: :mod:`vibrobed.analysis.stats`).
"""

from vibrobed.analysis.curves import log_crossing  # 0.2 name
from vibrobed.analysis.mobility import MOVE_THRESHOLD_D0, mobile_fractions, run_mobile_fractions  # 0.2 names
from vibrobed.analysis.stats import seed_stats, stat_of  # 0.2 names
from vibrobed.analysis.sweeps import SweepData, load, mean_field  # 0.2 names
from vibrobed.viz.common import DPI, OTHER_MARKERS, TC_MARKERS, new_figure, params_text, save
from vibrobed.viz.figures import (
    FIGURES,
    displacement_map,
    fig1,
    fig2,
    fig3,
    fig4,
    fig4_J,
    fig4_sigma,
    figure_name,
    flux_field,
    models,
    overview,
    plot_sweep,
    walls,
    walls_panel,
)
from vibrobed.viz.onsets import onsets_by_variant, plot_onsets, save_onset_curve

__all__ = [
    "DPI", "FIGURES", "OTHER_MARKERS", "TC_MARKERS", "displacement_map", "fig1", "fig2", "fig3", "fig4", "fig4_J",
    "fig4_sigma", "figure_name", "flux_field", "models", "new_figure", "onsets_by_variant", "overview",
    "params_text", "plot_onsets", "plot_sweep", "save", "save_onset_curve", "walls", "walls_panel",
    # 0.2 names (vibrobed.plots), until 0.4
    "MOVE_THRESHOLD_D0", "SweepData", "load", "log_crossing", "mean_field", "mobile_fractions",
    "run_mobile_fractions", "seed_stats", "stat_of",
]
