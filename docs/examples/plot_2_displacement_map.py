"""
Displacement map
================

The paper's Fig. 2 for one run: every grain at phase 0 at the start of the measurement, and
its displacement over the following 10 periods, at true size and true length. At the long
contact time (left) the bed is fluid: most grains, in both halves, move by more than a
diameter (the panel titles give the fractions). At a ten times shorter one (right) the bed
below the surface stays a still hexagonal packing and only the top layer moves, as the
paper's Fig. 2 shows for t_c = 0.01 cs.
"""

import matplotlib.pyplot as plt

import vibrobed
from vibrobed.viz import figures as plots

base = vibrobed.RunConfig(n_grains=60, width=10, alpha=2.0, periods=10, transient=5, seed=0)
runs = [vibrobed.run(base.replace(contact_time=t_c)) for t_c in (0.2, 0.02)]
# one height for both panels: the highest grain at the start or the end of the window, plus d0
z = [r.dataset["map_start"] + r.dataset["map_displacement"].clip(min=0) for r in runs]
top = max(float(zi.sel(component="z").max()) for zi in z) + base.diameter

fig, axes = plt.subplots(1, 2, figsize=(9, 5.5), sharey=True, layout="constrained")
for ax, res in zip(axes, runs):
    plots.displacement_map(res, ax=ax, top=top)
