"""
One run
=======

A bed of 60 disks in a box 10 diameters wide, shaken at α = 2 with the long contact time
t_c = 0.1 cs, where it convects. The :class:`~vibrobed.runner.results.Result` shows its summary
as a table (this is also what Jupyter shows), and its time series show the bed bouncing
once per period.
"""

import matplotlib.pyplot as plt

import vibrobed

cfg = vibrobed.RunConfig(n_grains=60, width=10, contact_time=0.1, alpha=2.0, periods=20, transient=5, seed=1)
res = vibrobed.run(cfg)
res

# %%
# The summary values are plain numbers:

print(f"J = {res['J']:.3g} cells/sample, sigma = {res['sigma']:.3g}, h_cm - h_cm0 = {res['h_cm'] - res['h_cm0']:.3g} mm")

# %%
# The time series (20 samples per period) are in the dataset: the centre-of-mass height
# above the bottom and the kinetic energy, against the container's position.

ds = res.dataset
t = ds["sample_time"].values / res["period"]
fig, (a, b) = plt.subplots(2, 1, sharex=True, figsize=(7, 5), layout="constrained")
a.plot(t, ds["series_h_cm"], lw=1, label="h_cm (box frame)")
a.axhline(res["h_cm0"], color="k", ls="--", lw=0.8, label="h_cm0 (at rest)")
a.set_ylabel("height [mm]")
a.legend(fontsize=8, loc="upper right")
b.plot(t, ds["series_kinetic_energy"], lw=1, color="C1")
b.set_ylabel("kinetic energy [m0 mm²/cs²]")
b.set_xlabel("time [periods]")
a.set_xlim(t.min(), t.max())
