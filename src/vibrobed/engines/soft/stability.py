"""Will the time step hold every contact? Stability and validity of a soft run, before its first step.

An explicit scheme integrates a contact stably only while dt is small against the contact's
fastest rate. Each contact of the run is, near its largest overlap, a damped oscillator of
the overlap (or of the tangential slip) ``x``::

    ẍ + c ẋ + k x = 0          (k [cs⁻²], c [cs⁻¹], per unit reduced mass)

and one step of Gear-5 or velocity Verlet maps the scheme's state linearly: ``y ← M(k dt², c dt) y``.
The scheme is stable while the spectral radius ρ(M) ≤ 1. :func:`amplification` builds M from
the same operations as the kernels (:mod:`.kernels.integrators`): Gear's Pascal predictor,
the force at the predicted position and velocity, the corrector (3/16, 251/360, 1, 11/18,
1/6, 1/60); Verlet's half kick, drift, the dashpot at the estimate v + a dt, and the closing
kick. :func:`critical_dt` finds the largest dt with ρ ≤ 1 for one oscillator.

The oscillators of a run (:func:`modes`), for every partner kind (a pair, the bottom, a side
wall with its factors):

* **normal**: the law's linearisation at the fastest expected impact (the law's
  ``oscillators``: exact for the linear law; Hertz: its stiffness at the largest overlap);
* **tangential**: the tangential dashpot (``k`` = 0), and with Coulomb friction the
  tangential spring K_t = ``tangential_stiffness_ratio`` · K, on the slip's reduced mass:
  with rotation a disk's slip moves 3× as easily (1/m_t = 1/m + R²/I = 3/m);
* **polydispersity**: the smallest grain, of mass (1 − w)² m0, feels the same stiffness
  (the linear law), so its k is 1/(1 − w)² larger.

The fastest expected impact speed is ``2 A0 ω`` (at the compaction taps' α where that is larger) (a grain leaving the plate at its fastest
upward speed meets it at its fastest downward one) and at least the Hertz reference speed.

Validity, beside stability:

* **overlap**: the largest overlap of that impact (the law's, undamped: an upper bound)
  against half the contact distance, where the engine stops ("overlaps another grain by
  more than half their contact distance" or "below the bottom");
* **attraction**: a linear dashpot pulls at the end of a contact (F = k x + c ẋ < 0 while x
  still > 0). :func:`attractive_share` is the pulling impulse over the pushing one of a
  head-on contact of an oscillator (closed form of the damped oscillator, evaluated on a fine
  grid). An overdamped partner (c ≥ 2 √k: ε = 0 for that partner) never lets go: the overlap
  only creeps back to zero, held by the pull, so grains stick there. ``limit_damping``
  (``clip_normal``) removes the pull, as LAMMPS's keyword of that name does.

See docs/reliability.md, "Stability and validity checks".
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

# Gear's corrector for second-order equations with velocity-dependent forces (Allen & Tildesley,
# App. E); the kernels' GEAR_C0 … GEAR_C5 (a test checks they are the same)
GEAR5_CORRECTOR = (3.0 / 16.0, 251.0 / 360.0, 1.0, 11.0 / 18.0, 1.0 / 6.0, 1.0 / 60.0)
# ρ ≤ 1 + RHO_TOL counts as stable: a mode that grows by less than 1e-6 per step grows by less than e in
# 10⁶ steps, longer than any contact but a resting one. (Gear-5 on an undamped oscillator grows by 1e-7 to
# 1e-5 per step at ω dt = 0.32–0.4; the smallest damping, ζ = 0.005, removes it.)
RHO_TOL = 1e-6
# dt beyond this fraction of the bound: a warning. The rates come from estimates (the fastest impact 2 A0 ω;
# Hertz linearised at its undamped largest overlap) good to about 20 %.
NEAR = 0.8
OVERLAP_REFUSE = 0.5  # largest overlap / d0 where the engine stops with an error
OVERLAP_WARN = 0.25
PARTNERS = ("grain", "bottom", "side wall")


def amplification(integrator: str, kappa: float, gamma: float) -> np.ndarray:
    """One step's matrix M for ẍ = −k x − c ẋ with κ = k dt², γ = c dt, in the scheme's own state
    (Gear: the six scaled derivatives dt^j/j! x⁽ʲ⁾; Verlet: x, v dt, a dt²)."""
    if integrator == "gear5":
        pascal = np.array([[math.comb(j, i) for j in range(6)] for i in range(6)], dtype=float)
        # Δ = dt²/2 a(predicted) − r2(predicted), a = −k r0 − c r1/dt
        delta = np.array([-0.5 * kappa, -0.5 * gamma, -1.0, 0.0, 0.0, 0.0])
        return (np.eye(6) + np.outer(GEAR5_CORRECTOR, delta)) @ pascal
    if integrator == "verlet":
        # x' = x + V + A/2; V_est = V + A; A' = −κ x' − γ V_est; V' = V + A/2 + A'/2
        xp = np.array([1.0, 1.0, 0.5])
        ap = -kappa * xp - gamma * np.array([0.0, 1.0, 1.0])
        vp = np.array([0.0, 1.0, 0.5]) + 0.5 * ap
        return np.array([xp, vp, ap])
    raise ValueError(f"integrator: unknown {integrator!r} (gear5 or verlet)")


def spectral_radius(integrator: str, kappa: float, gamma: float) -> float:
    return float(np.max(np.abs(np.linalg.eigvals(amplification(integrator, kappa, gamma)))))


@lru_cache(maxsize=4096)
def critical_dt(integrator: str, k: float, c: float) -> float:
    """The largest dt [cs] with ρ(M(k dt², c dt)) ≤ 1 (inf for k = c = 0).

    Scans dt upward by factors of 2^(1/8) from below both schemes' bounds (Gear-5: dt·max(ω0, c)
    ≥ 0.16 for every damping) to the first unstable step (so a stable island beyond the first
    instability is never taken), then bisects to a relative 1e-6."""
    scale = max(math.sqrt(k) if k > 0 else 0.0, c)
    if not scale > 0.0:
        return math.inf
    if not (math.isfinite(scale) and 0.05 / scale > 0.0):
        return 0.0  # rates beyond the float range: no step is stable

    def stable(dt):
        return spectral_radius(integrator, k * dt * dt, c * dt) <= 1.0 + RHO_TOL

    lo = 0.05 / scale
    if not stable(lo):
        return 0.0
    hi = lo
    while stable(hi):
        lo, hi = hi, hi * 2.0 ** 0.125
        if hi * scale > 1e3:
            return math.inf  # stable for every step (does not happen for these schemes)
    while hi - lo > 1e-6 * lo:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if stable(mid) else (lo, mid)
    return lo


@dataclass(frozen=True)
class Mode:
    """One contact's oscillator: partner kind, motion, k [cs⁻²], c [cs⁻¹] per unit reduced mass.

    ``capped``: Coulomb friction bounds the force (‖F_t‖ ≤ μ ‖F_n‖), so beyond the bound the slip
    chatters inside the friction cone instead of growing: inaccurate, not a blow-up (a warning)."""

    partner: str
    motion: str
    k: float
    c: float
    capped: bool = False

    @property
    def rate(self) -> float:
        """The fastest of its rates [cs⁻¹]: max(ω0, c)."""
        return max(math.sqrt(self.k), self.c)

    def describe(self) -> str:
        what = {"normal": "normal spring and dashpot", "tangential": "tangential dashpot",
                "tangential spring": "tangential spring (Coulomb) and dashpot"}[self.motion]
        return f"{self.partner}: {what} (ω0 = {math.sqrt(self.k):.3g}, c = {self.c:.3g} cs^-1)"


def impact_speed(config) -> float:
    """The fastest expected normal impact speed [mm/cs]: 2 A0 ω at the larger of α and the compaction taps'
    α (when there are taps), and at least the Hertz v_ref."""
    alpha = max(config.alpha, config.compaction_alpha if config.compaction_taps > 0 else 0.0)
    omega = math.sqrt(alpha * config.gravity / config.amplitude)
    return max(2.0 * config.amplitude * omega, config.reference_velocity if config.contact_law == "hertz" else 0.0)


def _oscillators(config):
    """The run's contact model and its law's oscillators (None where the numbers leave the float range;
    the config's period and budget checks, which run first, refuse nearly all such scales)."""
    from vibrobed.engines.common import contact_model

    model = contact_model(config)
    try:
        return model, model.law_spec.oscillators(model.constants(), model.wall_factor, model.side_tangential_factor,
                                                 impact_speed(config))
    except (ZeroDivisionError, OverflowError, ValueError):
        return model, None


def modes(config) -> list[Mode]:
    """Every oscillator of the run's contacts (see the module docstring)."""
    model, osc = _oscillators(config)
    if osc is None:
        return []
    w = config.diameter_spread
    small = 1.0 / (1.0 - w) ** 2  # stiffness per mass of the smallest grain against a d0 one
    slip = 3.0 if config.rotation else 1.0
    out = []
    for partner, where in zip(PARTNERS, ("pair", "bottom", "side_wall")):
        o = osc[where]
        out.append(Mode(partner, "normal", o.k * small, o.c))
        if o.c_t > 0.0:
            out.append(Mode(partner, "tangential", 0.0, slip * o.c_t, capped=model.coulomb))
        if model.coulomb:
            out.append(Mode(partner, "tangential spring", slip * config.tangential_stiffness_ratio * o.k_t * small,
                            slip * o.c_t, capped=True))
    return out


def stability(config, capped: bool | None = None) -> list[tuple[Mode, float]]:
    """(mode, dt / its critical dt) of every mode (only those with ``capped`` so, unless None), the worst first;
    a sentinel row of ratio 0 when there is none."""
    dt = config.contact_time / config.dt_fraction
    rows = []
    for m in modes(config):
        if capped is None or m.capped == capped:
            bound = critical_dt(config.integrator, m.k, m.c)
            rows.append((m, dt / bound if bound > 0.0 else math.inf))
    return sorted(rows, key=lambda r: -r[1]) or [(Mode("none", "normal", 0.0, 0.0), 0.0)]


def stable_dt_fraction(config, mode: Mode) -> float:
    """The smallest whole dt_fraction that integrates ``mode`` stably (inf beyond the float range)."""
    bound = critical_dt(config.integrator, mode.k, mode.c)
    n = config.contact_time / bound * (1.0 + 1e-9) if bound > 0.0 else math.inf
    return math.ceil(n) if math.isfinite(n) else math.inf


def _margin(config, mode: Mode) -> float:
    """The dt_fraction that keeps ``mode`` below NEAR of its bound."""
    n = stable_dt_fraction(config, mode) / NEAR
    return math.ceil(n) if math.isfinite(n) else math.inf


def attractive_share(k: float, c: float, samples: int = 20001) -> float:
    """Pulling impulse over pushing impulse of a head-on contact of ẍ + c ẋ + k x = 0 (x(0) = 0,
    ẋ(0) = 1) up to x's return to 0; overdamped (c ≥ 2 √k): over the whole creep back (x never
    returns), where the force pulls for ever after its sign change. The force F = k x + c ẋ per
    unit mass, in closed form, integrated by the trapezoid rule on a grid both uniform and
    geometric (fine where the fast rate acts, long enough for the slow one): relative error below 1e-4."""
    mu, w2 = 0.5 * c, k - 0.25 * c * c
    scale = max(math.sqrt(k), c)
    if w2 > 0.0:
        wd = math.sqrt(w2)
        end = math.pi / wd if mu == 0.0 else min(math.pi / wd, 60.0 / mu)
    else:
        r = math.sqrt(-w2)
        end = 60.0 / (mu - r) if mu > r else 60.0 / mu
    t = np.unique(np.concatenate([np.linspace(0.0, end, samples), np.geomspace(1e-6 / scale, end, samples)]))
    if w2 > 0.0:
        e = np.exp(-mu * t)
        x = e * np.sin(wd * t) / wd
        v = e * (np.cos(wd * t) - mu * np.sin(wd * t) / wd)
    elif w2 == 0.0:  # critical: x = t e^{−μt}
        x = t * np.exp(-mu * t)
        v = (1.0 - mu * t) * np.exp(-mu * t)
    else:  # x = (e^{−s1 t} − e^{−s2 t})/(s2 − s1)
        s1, s2 = mu - r, mu + r
        x = (np.exp(-s1 * t) - np.exp(-s2 * t)) / (s2 - s1)
        v = (-s1 * np.exp(-s1 * t) + s2 * np.exp(-s2 * t)) / (s2 - s1)
    f = k * x + c * v
    push = float(np.trapezoid(np.clip(f, 0.0, None), t))
    pull = float(np.trapezoid(np.clip(-f, 0.0, None), t))
    return pull / push if push > 0 else math.inf


def overlap(config) -> dict[str, float]:
    """Largest overlap / d0 of the fastest expected impact, per partner kind."""
    _, osc = _oscillators(config)
    if osc is None:
        return {}
    return {p: osc[w].overlap / config.diameter for p, w in zip(PARTNERS, ("pair", "bottom", "side_wall"))}


def refusal(config) -> str | None:
    """Why the run cannot work (one line), or None: a step beyond a contact's stability bound,
    or an impact deeper than the engine allows."""
    worst, ratio = stability(config, capped=False)[0]
    if ratio > 1.0:
        need = stable_dt_fraction(config, worst)  # inf: no step is stable (rates beyond the float range)
        return (f"dt_fraction: {config.integrator} at dt = t_c/{config.dt_fraction:g} is unstable for the "
                f"{worst.describe()}: dt × rate = {config.contact_time / config.dt_fraction * worst.rate:.3g}, "
                f"{ratio:.3g}× the scheme's stable step; dt_fraction >= {need} is stable "
                f"(docs/reliability.md, \"Stability and validity checks\")")
    deep = {p: o for p, o in overlap(config).items() if not o <= OVERLAP_REFUSE}
    if deep:
        p, o = max(deep.items(), key=lambda kv: kv[1])
        return (f"amplitude, contact_time: with A0 = {config.amplitude:g} mm an impact at 2 A0 ω = {impact_speed(config):.3g} mm/cs on the "
                f"{p} overlaps by about {o:.2g} d0, beyond the {OVERLAP_REFUSE:g} d0 where the engine stops; "
                f"lower the amplitude or the contact time")
    return None


def attraction(config) -> list[tuple[str, float, bool]]:
    """(partner, pulling/pushing impulse, overdamped) of each partner's normal contact; none
    with ``clip_normal`` (limit_damping), which removes the pull."""
    if config.clip_normal:
        return []
    out = []
    for m in modes(config):
        if m.motion == "normal" and m.c > 0.0:
            out.append((m.partner, attractive_share(m.k, m.c), m.c * m.c >= 4.0 * m.k))
    return out


def warnings(config) -> list[str]:
    """One-line warnings: a step close to a stability bound, deep impacts, strong attraction."""
    out = []
    worst, ratio = stability(config, capped=False)[0]
    if NEAR < ratio <= 1.0:
        out.append(f"dt_fraction = {config.dt_fraction:g}: the {worst.describe()} is integrated at {ratio:.2g}× "
                   f"{config.integrator}'s stable step (a nonlinear contact can be less stable); "
                   f"dt_fraction >= {_margin(config, worst)} keeps it below {NEAR:g}× the bound")
    worst, ratio = stability(config, capped=True)[0]
    if ratio > NEAR:
        out.append(f"dt_fraction = {config.dt_fraction:g}: the {worst.describe()} is integrated at {ratio:.2g}× "
                   f"{config.integrator}'s stable step; Coulomb friction bounds it, so the slip chatters inside the "
                   f"friction cone rather than blowing up, inaccurately; dt_fraction >= "
                   f"{_margin(config, worst)} keeps it below {NEAR:g}× the bound")
    p, o = max(overlap(config).items(), key=lambda kv: kv[1], default=("bottom", 0.0))
    if OVERLAP_WARN < o <= OVERLAP_REFUSE:
        out.append(f"an impact at 2 A0 ω = {impact_speed(config):.3g} mm/cs on the {p} overlaps by about {o:.2g} d0 "
                   f"(an upper bound; the engine stops at {OVERLAP_REFUSE:g} d0)")
    for p, share, over in attraction(config):
        if over:
            out.append(f"the {p} contact is overdamped (its ε is 0): a grain that hits it never rebounds, the dashpot "
                       f"holds it there and pulls ({share:.1%} of the push), so grains stick to the {p}; "
                       f"limit_damping = true (--limit-damping) removes the pull")
    return out


def likely_cause(config, error) -> str | None:
    """What the checks can tell about a blow-up of ``config`` (``error``: the engine's error), or None."""
    from vibrobed.engines.soft.kernels.layout import Error

    worst, ratio = stability(config, capped=False)[0]
    if ratio > NEAR:
        return (f"stiffness: dt is {ratio:.2g}× {config.integrator}'s stable step for the {worst.describe()}; "
                f"raise dt_fraction to {_margin(config, worst)} or more")
    stuck = [p for p, _, over in attraction(config) if over]
    if stuck:
        return (f"attraction: the {stuck[0]} contact is overdamped, so grains stick there; try limit_damping = true "
                f"(--limit-damping)")
    deep = max(overlap(config).items(), key=lambda kv: kv[1], default=("bottom", 0.0))
    if getattr(error, "code", None) in (Error.SIDE_WALL, Error.BOTTOM, Error.OVERLAP) and deep[1] > OVERLAP_WARN:
        return (f"an escaped grain: impacts at 2 A0 ω = {impact_speed(config):.3g} mm/cs overlap the {deep[0]} by about "
                f"{deep[1]:.2g} d0; lower the amplitude or the contact time")
    return None
