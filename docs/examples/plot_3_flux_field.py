"""
Flux field
==========

The field J̃(r) of Eq. 7 (the paper's Fig. 3): the net displacement of grains through each
cell of side d0, per sample (one sample per period, at phase 0, in cells that move with the
box), drawn four times longer. Its norm is the convection strength J of Eq. 8. Here the mean
field of three seeds at a long contact time: grains go down along both side walls, where the
dissipation is 20 times stronger, and up in the middle — the two rolls of the paper's Fig. 3.
"""

import matplotlib.pyplot as plt

import vibrobed
from vibrobed.viz import figures as plots

cfg = vibrobed.RunConfig(n_grains=60, width=10, contact_time=0.2, alpha=2.0, periods=30, transient=5)
runs = [vibrobed.run(cfg.replace(seed=s)) for s in range(3)]
field = sum(r.dataset["flux"] for r in runs) / len(runs)

fig, ax = plt.subplots(figsize=(5, 5), layout="constrained")
plots.flux_field(field, ax=ax, cell_size=cfg.cell_size * cfg.diameter, width=cfg.box_width,
                 label="mean of 3 seeds, α = 2, t_c = 0.2 cs")
print("J of each seed:", [round(r["J"], 3) for r in runs])
