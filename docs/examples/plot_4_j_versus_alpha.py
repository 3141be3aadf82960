"""
J versus α on a small grid
==========================

A sweep: every point of a grid (here α × t_c) and two seeds, each run into its own directory,
gathered into one xarray Dataset. :func:`vibrobed.viz.figures.fig1` draws the paper's Fig. 1 from it
(mean ± standard error over seeds, single seeds faint) and
:func:`vibrobed.analysis.sweeps.summary_table` gives the numbers. Small and short as it is (40 grains,
10 periods), the sweep shows the paper's trends: hardly any flux up to α = 1, then J rising
with α, and weaker convection at the shorter contact time.
"""

import tempfile

import matplotlib.pyplot as plt

from vibrobed.analysis.sweeps import summary_table
from vibrobed.study.sweep import SweepSpec, run_sweep
from vibrobed.viz import figures as plots

spec = SweepSpec(
    "small-fig1",
    base={"n_grains": 40, "width": 8.0, "periods": 10, "transient": 3},
    grid={"contact_time": [0.2, 0.05], "alpha": [0.5, 1.0, 1.5, 2.0, 3.0]},
    seeds=(0, 1),
)
out = tempfile.mkdtemp(prefix="vibrobed-gallery-")
ds = run_sweep(spec, out, workers=1, progress=False)

fig, ax = plt.subplots(figsize=(7, 5), layout="constrained")
plots.fig1(out, ax=ax)

# %%
# Mean and standard error over the seeds at each grid point:

summary_table(ds, ("J", "sigma"))
