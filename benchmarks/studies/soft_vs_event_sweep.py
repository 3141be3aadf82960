"""Soft against event-driven over the paper's whole run length, on the unbiased J_u.

    python -m benchmarks.studies.soft_vs_event_sweep --soft docs/paper/fig4 --out DIR [--tcs 0.0316,0.01,0.00316,0.001
        --seeds 0-2 --workers 2]
    python -m benchmarks.studies.soft_vs_event_sweep --soft docs/paper/fig1 --alpha 3 --tcs 0.0316,0.00316 --out DIR

The soft side is a finished sweep of the reproduction (by default Fig. 4: α = 2, 20 + 180 periods, the paper's
walls; a sweep over α too, such as Fig. 1, at the ``--alpha`` given); the event side runs the same settings
with ``engine = "event"`` (hard disks, the TC model and resting
contacts) at the t_c asked for and the same seeds, as the sweep ``DIR`` (``sweep.nc``; its runs in ``DIR/runs``).
Printed per t_c and observable: the mean ± s.e. over seeds of each engine and z = (event − soft)/sqrt(se_e² + se_s²);
J_u is the signed square root of the seed mean of Ĵ² (``J2_u``), its z taken on Ĵ² itself. The shorter comparison
(5 + 20 periods, α = 2 and 3) is ``benchmarks.studies.soft_vs_event agree``; docs/event-engine.md has both.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

OBS = ("J", "J2_u", "h_cm", "v0", "sigma")


def _seeds(text: str) -> tuple[int, ...]:
    a, _, b = text.partition("-")
    return tuple(range(int(a), int(b) + 1)) if b else tuple(int(x) for x in text.split(","))


def _stat(v: np.ndarray) -> tuple[float, float, int]:
    v = v[np.isfinite(v)]
    return (float(v.mean()) if v.size else math.nan, float(v.std(ddof=1) / math.sqrt(v.size)) if v.size > 1 else math.nan,
            int(v.size))


def _show(k: str, m: float, se: float) -> str:
    if k != "J2_u":
        return f"{m:>9.4g} ± {se:<7.2g}"
    ss = math.copysign(math.sqrt(abs(m)), m)
    return f"{ss:>9.4g} (Ĵ² {m:.3g} ± {se:.2g})"


def main(argv=None) -> None:
    from vibrobed.study.sweep import SweepSpec, load_spec, load_sweep, run_sweep

    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--soft", default="docs/paper/fig4", help="the soft sweep directory (dims contact_time, seed)")
    p.add_argument("--out", required=True, help="the event sweep's directory")
    p.add_argument("--tcs", default="0.0316,0.01,0.00316,0.001")
    p.add_argument("--seeds", default="0-2")
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--alpha", type=float, default=None, help="the α of a soft sweep over α (Fig. 1)")
    a = p.parse_args(argv)
    tcs = [float(x) for x in a.tcs.split(",")]
    seeds = _seeds(a.seeds)
    soft_spec, soft = load_spec(a.soft), load_sweep(a.soft)
    fixed = {**soft_spec.base, "engine": "event"}
    if "alpha" in soft.dims:
        if a.alpha is None:
            raise SystemExit("--alpha: the soft sweep runs over α; say which")
        soft = soft.sel(alpha=a.alpha)
        fixed["alpha"] = a.alpha
    spec = SweepSpec("event", fixed, {"contact_time": tcs}, seeds)
    event = run_sweep(spec, Path(a.out), workers=a.workers, progress=True)
    base = fixed
    print(f"soft ({a.soft}) against event ({a.out}): N = {base.get('n_grains')}, alpha = {base.get('alpha')}, "
          f"{base.get('transient')} + {base.get('periods')} periods, seeds {seeds[0]}–{seeds[-1]}; mean ± s.e. over seeds; "
          f"z = (event − soft)/sqrt(se_e² + se_s²); J_u = sign·sqrt of the seed mean of Ĵ², z on Ĵ²")
    print(f"{'t_c':>8} {'obs':>6} {'soft':>30} {'event':>30} {'z':>7}  seeds")
    for tc in tcs:
        s_one = soft.sel(contact_time=tc, seed=[s for s in seeds if s in soft["seed"].values])
        e_one = event.sel(contact_time=tc)
        for k in OBS:
            ms, ss, ns = _stat(s_one[k].values.astype(float))
            me, se, ne = _stat(e_one[k].values.astype(float))
            z = (me - ms) / math.sqrt(se**2 + ss**2) if math.isfinite(se) and math.isfinite(ss) else math.nan
            name = "J_u" if k == "J2_u" else k
            print(f"{tc:>8g} {name:>6} {_show(k, ms, ss):>30} {_show(k, me, se):>30} {z:>7.2f}  {ns}/{ne}")


if __name__ == "__main__":
    main()
