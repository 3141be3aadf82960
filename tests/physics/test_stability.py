"""The stability check against closed forms and against the engine itself, at the bound.

The amplification matrices of :mod:`vibrobed.engines.soft.stability` are checked two ways:
velocity Verlet's against its textbook bounds (ω dt < 2 undamped, c dt < 1 for a pure
dashpot, both exact), and Gear-5's (no closed form) against the real kernels: a lasting
contact of each partner kind, run just below and just above the bound. Lasting contacts are
overdamped (ζ = 3: the overlap creeps back over hundreds of steps), so an unstable mode has
time to show. The mode that crosses the unit circle is an alternating one (eigenvalue
−|λ|); the fourth difference of the overlap isolates it (it multiplies that mode by 16 and
the smooth creep by (s dt)⁴ ≈ 10⁻⁹), and its growth per step must be
the matrix's |λ| (the contact is linear, so the engine is exactly that map up to rounding:
agreement to 1e-5 relative, against a growth of 1–3 % per step)."""

import math

import numpy as np
import pytest

from vibrobed import ContactParameters, Container, Simulation
from vibrobed.config import ConfigError, RunConfig, from_mapping, warnings_for
from vibrobed.contact.laws import linear
from vibrobed.engines.soft import stability as st
from vibrobed.engines.soft.kernels import integrators
from vibrobed.study.experiments import FIG1_CONTACT_TIMES, FIG4_CONTACT_TIMES


def test_gear_corrector_is_the_kernels():
    assert st.GEAR5_CORRECTOR == (integrators.GEAR_C0, integrators.GEAR_C1, 1.0, integrators.GEAR_C3,
                                  integrators.GEAR_C4, integrators.GEAR_C5)


def test_verlet_bounds_are_the_closed_forms():
    # undamped: the leapfrog bound ω dt = 2; pure dashpot with the estimate v + a dt: eigenvalue −1 at c dt = 1
    assert st.critical_dt("verlet", 1.0, 0.0) == pytest.approx(2.0, rel=1e-5)
    assert st.critical_dt("verlet", 0.0, 1.0) == pytest.approx(1.0, rel=1e-5)
    assert st.critical_dt("verlet", 4.0, 0.0) == pytest.approx(1.0, rel=1e-5)  # dt* ∝ 1/ω


def test_bound_scales_with_the_rates():
    # M depends on (k dt², c dt) only: doubling both rates halves the stable step
    for integ in ("gear5", "verlet"):
        a, b = st.critical_dt(integ, 1.0, 0.3), st.critical_dt(integ, 4.0, 0.6)
        assert b == pytest.approx(a / 2, rel=1e-5)


def _overdamped(partner: str, t_c=0.01):
    """Linear constants whose ``partner`` contact has damping ratio 3, and that contact's oscillator."""
    k = ContactParameters.from_restitution(0.9, t_c).spring_per_mass
    # per reduced mass: pair k = 2K, c = 2 D_n; bottom k = K, c = D_n; side k = K, c = factor · D_n
    dn = {"grain": 3.0 * math.sqrt(2 * k), "bottom": 6.0 * math.sqrt(k), "side": 0.9 * math.sqrt(k)}[partner]
    p = ContactParameters(k, dn, 0.0, wall_dissipation_factor=20.0 / 3.0)  # side: c = (20/3) · 0.9 √k = 6 √k
    osc = linear.oscillators(p.kernel_constants(), p.wall_dissipation_factor, p.side_tangential_factor, 1.0)
    return p, osc[{"grain": "pair", "bottom": "bottom", "side": "side_wall"}[partner]]


def _growth(partner: str, f: float, integrator: str, steps=400):
    """(measured, predicted) growth per step of the alternating mode at dt = f × the bound."""
    p, o = _overdamped(partner)
    assert o.c == pytest.approx(2 * 3.0 * math.sqrt(o.k))
    dt = f * st.critical_dt(integrator, o.k, o.c)
    d0, gap = 2.0, 0.02
    if partner == "grain":
        pos = [[10.0, 10.0], [10.0 + d0 - gap, 10.0]]
    elif partner == "bottom":
        pos = [[10.0, 1.0 - gap]]
    else:
        pos = [[1.0 - gap, 10.0]]
    sim = Simulation(pos, None, contact=p, container=Container(40.0), dt=dt, gravity=0.0, integrator=integrator)
    xs = []
    for _ in range(steps):
        sim.advance(1)
        q = sim.positions
        xs.append(d0 - float(np.hypot(*(q[1] - q[0]))) if partner == "grain" else 1.0 - (q[0, 1] if partner == "bottom" else q[0, 0]))
    xs = np.array(xs)
    assert np.all(xs > 0), "the contact must last the whole test"
    a = np.abs(xs[4:] - 4 * xs[3:-1] + 6 * xs[2:-2] - 4 * xs[1:-3] + xs[:-4])  # smooth creep: ~(s dt)⁴ x
    w = steps // 4
    measured = (a[-1] / a[-1 - w]) ** (1 / w)
    lam = np.linalg.eigvals(st.amplification(integrator, o.k * dt * dt, o.c * dt))
    alternating = max(abs(v) for v in lam if v.real < 0)
    return measured, alternating


@pytest.mark.parametrize("partner", ["grain", "bottom", "side"])
def test_gear5_at_the_bound_in_the_engine(partner):
    below, lam_below = _growth(partner, 0.97, "gear5")
    above, lam_above = _growth(partner, 1.03, "gear5")
    assert lam_below < 1.0 < lam_above
    assert above == pytest.approx(lam_above, rel=1e-5)  # the engine is the matrix's map
    assert above > 1.005  # and it grows: unstable just beyond the bound
    assert below < 1.0  # just inside it the alternating mode decays


def test_verlet_at_the_bound_in_the_engine():
    above, lam_above = _growth("side", 1.03, "verlet", steps=60)
    below, _ = _growth("side", 0.97, "verlet", steps=60)
    assert above == pytest.approx(lam_above, rel=1e-5) and above > 1.01
    assert below < 1.0


# the table: inputs that passed validation and blew up later
TABLE = [
    ({"restitution": 1e-6}, "side wall", 1692),
    ({"restitution": 1e-6, "dt_fraction": 1000}, "side wall", 1692),
    ({"wall_factor": 1e6}, "side wall", None),
    ({"dt_fraction": 3}, "side wall", 14),
]


@pytest.mark.parametrize("settings,partner,need", TABLE, ids=lambda v: str(v))
def test_unstable_settings_are_refused_naming_partner_rate_and_a_stable_dt_fraction(settings, partner, need):
    with pytest.raises(ConfigError) as e:
        from_mapping(settings)
    msg = str(e.value)
    assert msg.startswith("dt_fraction: gear5 at dt = t_c/") and "\n" not in msg
    assert partner in msg and "cs^-1" in msg and "dt_fraction >=" in msg
    n = int(msg.split("dt_fraction >= ")[1].split()[0])
    if need is not None:
        assert n == need
    # the proposed dt_fraction passes the stability check, one less does not
    cfg = {**RunConfig().to_dict(), **settings, "dt_fraction": n}
    ns = type("C", (), cfg)
    worst, ratio = st.stability(ns)[0]
    assert ratio <= 1.0
    ns.dt_fraction = n - 1
    assert st.stability(ns)[0][1] > 1.0


def test_a_huge_amplitude_is_refused_by_its_impact_overlap():
    with pytest.raises(ConfigError, match=r"^amplitude, contact_time: with A0 = 100000 mm an impact at 2 A0 ω = .* overlaps by about"):
        RunConfig(amplitude=1e5)


def test_paper_defaults_pass_without_a_warning_and_the_paper_scans_too():
    assert warnings_for(RunConfig()) == []
    points = [(t_c, 2.0) for t_c in FIG4_CONTACT_TIMES] + [(t_c, a) for t_c in FIG1_CONTACT_TIMES for a in (1.0, 2.0, 3.0)]
    for t_c, alpha in points:
        assert not [w for w in warnings_for(RunConfig(contact_time=t_c, alpha=alpha)) if "stable step" in w
                    or "overdamped" in w or "impact" in w], (t_c, alpha)


def test_overdamped_side_walls_warn_and_limit_damping_silences_it():
    # ε = 0.7 with the paper's factor 20: ζ of a side-wall contact = 1.6
    w = warnings_for(RunConfig(restitution=0.7))
    assert any("side wall contact is overdamped" in x and "--limit-damping" in x for x in w)
    w = warnings_for(from_mapping({"restitution": 0.7, "limit_damping": True}))
    assert not any("overdamped" in x for x in w)


def test_limit_damping_is_clip_normal():
    assert from_mapping({"limit_damping": True}).clip_normal is True
    with pytest.raises(ConfigError, match="given twice"):
        from_mapping({"limit_damping": True, "clip_normal": False})


def test_attractive_share_of_the_damped_oscillator():
    # no dashpot: no pull; the share grows with damping up to critical; closed form at ζ = 1: x = t e^{−t},
    # F = (2 − t) e^{−t}: push ∫_0^2 = 1 + e^{−2}, pull ∫_2^∞ = e^{−2}
    assert st.attractive_share(1.0, 0.0) == pytest.approx(0.0, abs=1e-12)
    shares = [st.attractive_share(1.0, 2 * z) for z in (0.05, 0.2, 0.5, 0.9)]
    assert shares == sorted(shares)
    assert st.attractive_share(1.0, 2.0 * (1 - 1e-9)) == pytest.approx(math.exp(-2) / (1 + math.exp(-2)), rel=1e-3)
