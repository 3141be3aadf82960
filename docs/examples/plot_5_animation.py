"""
The shaken bed, animated
========================

A run with ``trajectory_every=1`` stores 20 frames per period. :func:`vibrobed.viz.trajectory.animate`
writes them as a GIF (or an MP4 with ffmpeg); :func:`vibrobed.viz.trajectory.draw_frame` draws one
frame on given axes. In the laboratory frame the box moves with z0(t) = A0 sin ωt; the disks
are coloured by their layer in the first frame, so the mixing shows.
"""

import matplotlib.pyplot as plt

import vibrobed
from vibrobed.viz import trajectory

cfg = vibrobed.RunConfig(n_grains=40, width=8, contact_time=0.2, alpha=2.0, periods=4, transient=2,
                         trajectory_every=1)
res = vibrobed.run(cfg)

fig, axes = plt.subplots(1, 3, figsize=(11, 4.2), sharey=True, layout="constrained")
for ax, i in zip(axes, (0, 5, 10)):
    trajectory.draw_frame(res.dataset, i, ax=ax)

# %%
# The animation (four periods, every second stored frame: 10 frames per period, shown at 8 per second):

gif = trajectory.animate(res.dataset, "shaken_bed.gif", fps=8, every=2, dpi=60)
print(f"{gif.name}: {gif.stat().st_size // 1024} KiB")
