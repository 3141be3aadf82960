"""
Displacement map
================

The paper's Fig. 2 for one run: every grain at phase 0 at the start of the measurement, and
its displacement over the following 10 periods, at true size and true length. At long
contact time (left) the grains move in rolls, down the walls and up the middle; at a ten
times shorter one (right) the bed hardly moves.
"""

import matplotlib.pyplot as plt

import vibrobed
from vibrobed import plots

base = vibrobed.RunConfig(n_grains=60, width=10, alpha=2.0, periods=10, transient=5, seed=0)
fig, axes = plt.subplots(1, 2, figsize=(9, 5), sharey=True, layout="constrained")
for ax, t_c in zip(axes, (0.2, 0.02)):
    res = vibrobed.run(base.replace(contact_time=t_c))
    plots.displacement_map(res, ax=ax)
