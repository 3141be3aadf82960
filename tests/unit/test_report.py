"""The report: each verdict rule on synthetic data both ways, and the whole report from tiny sweeps."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import xarray as xr

from vibrobed.analysis.stats import Stat, spearman
from vibrobed.reproduction import beyond, claims, pipeline, render, rules
from vibrobed.reproduction.rules import AMBIGUOUS, INTERMEDIATE, NOT_REPRODUCED, REPRODUCED, VERDICTS

# every test that shares the tiny reproduction in the session's tiny_paper directory runs on one xdist
# worker (--dist loadgroup), so the reproduction is made once, not once per worker
pytestmark = pytest.mark.xdist_group("tiny_paper")

SEEDS = [0, 1, 2]
FIG1_TC = [0.141, 0.1, 0.0316, 0.00316]
FIG1_ALPHA = [0.5, 0.75, 1.0, 1.25, 1.5, 2.0, 2.5, 3.0, 4.0]
FIG4_TC = [0.00316, 0.00562, 0.01, 0.0178, 0.0316, 0.0562, 0.1, 0.178, 0.316]
FLOOR = 0.05  # the paper's J of a bed without mean flow, in the synthetic sweeps


def _seeds(mean: np.ndarray, spread: float, rng, seeds=SEEDS) -> np.ndarray:
    """Seeds around ``mean`` (last axis = seed) with standard deviation ``spread``."""
    return mean[..., None] + spread * rng.standard_normal(mean.shape + (len(seeds),))


def _both(mean: np.ndarray, spread: float, rng) -> tuple[np.ndarray, np.ndarray]:
    """Per seed (Ĵ², J) of beds with mean flow ``mean``: Ĵ² scatters around mean² (unbiased); the paper's J
    around sqrt(mean² + FLOOR²), its floor added."""
    j2 = _seeds(mean**2, spread, rng)
    return j2, np.sqrt(np.maximum(j2, 0.0) + FLOOR**2)


def fig1_ds(J_of, spread=0.001, seed=0):
    """A synthetic Fig. 1 sweep: J_of(t_c, α) -> the mean flow's J (J2_u scatters by ``spread`` around its square)."""
    rng = np.random.default_rng(seed)
    mean = np.array([[J_of(tc, a) for a in FIG1_ALPHA] for tc in FIG1_TC])
    j2, J = _both(mean, spread, rng)
    dims = ("contact_time", "alpha", "seed")
    return xr.Dataset({"J2_u": (dims, j2), "J": (dims, J)},
                      coords={"contact_time": FIG1_TC, "alpha": FIG1_ALPHA, "seed": SEEDS})


def fig4_ds(J_of, sigma_of, spread=0.05, seed=0):
    rng = np.random.default_rng(seed)
    j2, J = _both(np.array([J_of(t) for t in FIG4_TC]), spread, rng)
    s = _seeds(np.array([sigma_of(t) for t in FIG4_TC]), spread, rng)
    dims = ("contact_time", "seed")
    return xr.Dataset({"J2_u": (dims, j2), "J": (dims, J), "sigma": (dims, s)},
                      coords={"contact_time": FIG4_TC, "seed": SEEDS})


def paperlike_J(tc, a):
    """Onset at α_c (≈ 1 for large t_c, above 2 for the smallest), a rise over Δα = 0.5, dilution above α = 3."""
    onset = {0.141: 0.9, 0.1: 1.1, 0.0316: 1.6, 0.00316: 2.6}[tc]
    strength = 1.0 if tc >= 0.1 else 0.5
    return strength * min(1.0, max(0.0, (a - onset) / 0.5)) * (1.0 if a <= 3 else 0.4)


# -- the verdict algebra -------------------------------------------------------------------
def test_greater_and_combine():
    assert rules.greater(Stat(2.0, 0.1, 3), Stat(1.0, 0.1, 3)).verdict == REPRODUCED
    assert rules.greater(Stat(1.1, 0.1, 3), Stat(1.0, 0.1, 3)).verdict == AMBIGUOUS  # right sign, < 2 s.e.
    assert rules.greater(Stat(0.9, 0.1, 3), Stat(1.0, 0.1, 3)).verdict == NOT_REPRODUCED
    assert rules.greater(Stat(1.0, math.nan, 1), Stat(0.5, 0.1, 3)).verdict == AMBIGUOUS  # one seed: no error bar
    assert rules.greater(Stat(0.5, 0.1, 3), rules.constant(0.2)).verdict == REPRODUCED
    assert rules.combine([REPRODUCED, REPRODUCED]) == REPRODUCED
    assert rules.combine([REPRODUCED, AMBIGUOUS]) == AMBIGUOUS
    assert rules.combine([AMBIGUOUS, NOT_REPRODUCED, REPRODUCED]) == NOT_REPRODUCED
    assert rules.combine([REPRODUCED, INTERMEDIATE]) == INTERMEDIATE
    assert rules.combine([INTERMEDIATE, AMBIGUOUS]) == AMBIGUOUS
    assert rules.combine([INTERMEDIATE, NOT_REPRODUCED]) == NOT_REPRODUCED
    assert rules.combine([]) == AMBIGUOUS
    assert spearman([1, 2, 3, 4], [1, 3, 2, 4]) == pytest.approx(0.8)
    assert spearman([1, 2, 3], [3, 2, 1]) == pytest.approx(-1.0)
    assert math.isnan(spearman([1, 2], [1, 2]))


# -- claim 1 ---------------------------------------------------------------------------------
def test_claim1_rise_and_fall():
    v = claims.claim1(fig1_ds(paperlike_J))
    assert v.verdict == REPRODUCED and len(v.rows) == len(FIG1_TC)


def test_claim1_flat_is_not_reproduced_and_no_fall_is_ambiguous():
    assert claims.claim1(fig1_ds(lambda tc, a: 1.0, spread=0.05)).verdict != REPRODUCED
    falling = claims.claim1(fig1_ds(lambda tc, a: 4.5 - a))  # largest at the smallest α
    assert falling.verdict == NOT_REPRODUCED and falling.parts["(a) rise with α"] == NOT_REPRODUCED
    rising = claims.claim1(fig1_ds(lambda tc, a: a))  # rises, never dilutes within the grid
    assert rising.parts["(a) rise with α"] == REPRODUCED
    assert rising.parts["(b) fall at large α"] == AMBIGUOUS and rising.verdict == AMBIGUOUS


def test_claims_judge_the_unbiased_J2_not_the_floor_of_J():
    # no mean flow except a weak one at α ≥ 2: the paper's J carries its floor at every α, Ĵ² does not
    ds = fig1_ds(lambda tc, a: 0.3 if a >= 2 else 0.0, spread=1e-6)
    v = claims.claim2(ds)
    # the threshold (0.05 × 0.3)² is crossed on the straight line from Ĵ² = 0 at α = 1.5 to 0.09 at α = 2
    assert v.data["var"] == "J2_u" and v.data["threshold"] == pytest.approx(0.015**2, rel=1e-3)
    assert v.data["onsets"][0.141].value == pytest.approx(1.5 + 0.5 * 0.015**2 / 0.09, abs=1e-3)
    old = ds.drop_vars("J2_u")  # a sweep of vibrobed 0.2: judged on J
    assert claims.claim2(old).data["var"] == "J" and any("paper's J" in n for n in claims.claim2(old).notes)


# -- claim 2 ---------------------------------------------------------------------------------
def test_claim2_onsets_like_the_paper():
    v = claims.claim2(fig1_ds(paperlike_J))
    assert v.verdict == REPRODUCED
    # threshold J_th = 0.05 × max J_u = 0.05, so Ĵ² = 0.0025, crossed just above the last α with no flow
    assert v.data["threshold"] == pytest.approx(0.0025, rel=0.01)
    assert 0.75 < v.data["onsets"][0.141].value < 0.8 and 1.0 < v.data["onsets"][0.1].value < 1.05
    assert 2.5 < v.data["onsets"][0.00316].value < 2.55


def test_claim2_late_onset_for_large_tc_or_early_for_small_is_not_reproduced():
    late = claims.claim2(fig1_ds(lambda tc, a: max(0.0, a - 1.9)))  # every t_c starts near α = 2
    assert late.verdict == NOT_REPRODUCED and late.parts["large t_c = 0.141"] == NOT_REPRODUCED
    early = claims.claim2(fig1_ds(lambda tc, a: max(0.0, a - 0.8)))  # the smallest t_c starts at α ≈ 1 too
    assert early.parts["large t_c = 0.141"] == REPRODUCED
    assert early.parts["smallest t_c = 0.00316"] == NOT_REPRODUCED and early.verdict == NOT_REPRODUCED


def test_claim2_an_onset_measured_inside_the_grey_band_is_intermediate():
    def J(tc, a):  # large t_c start at α ≈ 1.27, between "near 1" (≤ 1.25) and "late" (> 1.5)
        return min(1.0, max(0.0, (a - 1.4) / 0.5)) if tc >= 0.1 else paperlike_J(tc, a)

    v = claims.claim2(fig1_ds(J, spread=1e-5))
    assert v.parts["large t_c = 0.141"] == INTERMEDIATE and v.parts["smallest t_c = 0.00316"] == REPRODUCED
    assert v.verdict == INTERMEDIATE


def test_claim2_bands_on_the_onset_intervals():
    from vibrobed.analysis.onsets import Onset

    def band(lo, hi, large=True):
        return claims._band(Onset(0.5 * (lo + hi), lo, hi, 12, 0.0), *((1.25, 1.5) if large else (1.5, 2.0)), large, 6.0)

    assert band(1.1, 1.2) == REPRODUCED and band(1.3, 1.45) == INTERMEDIATE and band(1.55, 1.7) == NOT_REPRODUCED
    assert band(1.2, 1.3) == AMBIGUOUS and band(1.4, 1.6) == AMBIGUOUS  # across an edge: more seeds could decide
    assert band(2.1, math.inf, False) == REPRODUCED and band(1.6, 1.9, False) == INTERMEDIATE
    assert band(1.0, 1.4, False) == NOT_REPRODUCED and band(1.9, 2.2, False) == AMBIGUOUS
    no_onset = Onset(None, math.inf, math.inf, 12, 1.0)
    assert claims._band(no_onset, 1.25, 1.5, True, 6.0) == NOT_REPRODUCED
    assert claims._band(no_onset, 1.5, 2.0, False, 6.0) == REPRODUCED
    assert claims._band(no_onset, 1.5, 2.0, False, 1.8) == AMBIGUOUS  # a grid that stops below 2 cannot tell


def test_claim2_negligible_flux_is_not_an_onset():
    # the smallest t_c flows at α ≥ 1 with J_u = 0.02, below the threshold 0.05: no onset
    def J(tc, a):
        return paperlike_J(tc, a) if tc != 0.00316 else (0.02 if a >= 1 else 0.0)

    v = claims.claim2(fig1_ds(J, spread=1e-5))
    assert v.data["onsets"][0.00316].value is None and v.parts["smallest t_c = 0.00316"] == REPRODUCED


# -- claim 3 ---------------------------------------------------------------------------------
def test_claim3_J_falls_with_tc():
    v = claims.claim3(fig4_ds(lambda t: 3 + math.log10(t), lambda t: 1.0))
    assert v.verdict == REPRODUCED and v.data["rho"] > 0.9


def test_claim3_J_rising_as_tc_falls_or_flat():
    v = claims.claim3(fig4_ds(lambda t: 1 - math.log10(t), lambda t: 1.0))
    assert v.verdict == NOT_REPRODUCED
    flat = claims.claim3(fig4_ds(lambda t: 1.0, lambda t: 1.0, spread=0.3))
    assert flat.verdict != REPRODUCED


# -- claim 4 ---------------------------------------------------------------------------------
SEEDS12 = list(range(12))


def fractions(values: dict[float, dict[str, float]], spread=0.02, seed=0, seeds=SEEDS12):
    rng = np.random.default_rng(seed)
    tcs = sorted(values, reverse=True)
    keys = ("all", "lower", "upper", "top", "below_top")
    data = {k: (("contact_time", "seed"),
                np.clip(_seeds(np.array([values[t][k] for t in tcs]), spread, rng, seeds), 0, 1)) for k in keys}
    return xr.Dataset(data, coords={"contact_time": tcs, "seed": seeds})


def _fr(lower, upper, top, below_top):
    return {"all": (lower + upper) / 2, "lower": lower, "upper": upper, "top": top, "below_top": below_top}


def test_claim4_whole_volume_upper_half_top_layer():
    v = claims.claim4(fractions({0.222: _fr(0.6, 0.9, 1.0, 0.7), 0.1: _fr(0.05, 0.7, 0.95, 0.3),
                                 0.01: _fr(0.0, 0.15, 0.6, 0.02)}))
    assert v.verdict == REPRODUCED and len(v.parts) == 5
    assert v.data["counts"][0.1]["lower"] == {"convects": 0, "partly": 0, "still": 12}


def test_claim4_all_still_or_all_moving_is_not_reproduced():
    still = claims.claim4(fractions({t: _fr(0.02, 0.05, 0.2, 0.03) for t in (0.222, 0.1, 0.01)}))
    assert still.verdict == NOT_REPRODUCED and still.parts["t_c = 0.222: lower half convects"] == NOT_REPRODUCED
    moving = claims.claim4(fractions({t: _fr(0.8, 0.9, 1.0, 0.85) for t in (0.222, 0.1, 0.01)}))
    assert moving.verdict == NOT_REPRODUCED and moving.parts["t_c = 0.01: still below the top layer"] == NOT_REPRODUCED


def test_claim4_counts_seeds_and_a_split_bed_is_intermediate():
    from vibrobed.reproduction import regions

    assert regions.share_verdict(12, 12)[0] == REPRODUCED and regions.share_verdict(0, 12)[0] == NOT_REPRODUCED
    # two populations of seeds, each established (interval within [0.05, 0.95]) and neither the majority
    assert regions.share_verdict(6, 12)[0] == INTERMEDIATE and regions.share_verdict(3, 12)[0] == INTERMEDIATE
    assert regions.share_verdict(9, 12)[0] == INTERMEDIATE  # 0.47–0.93: straddles 1/2
    assert regions.share_verdict(10, 12)[0] == REPRODUCED  # 0.56–0.97
    assert regions.share_verdict(3, 3)[0] == AMBIGUOUS  # 3 of 3: the 90 % interval reaches down to 0.37
    assert regions.share_verdict(1, 6)[0] == AMBIGUOUS  # 0.01–0.58: the minority state is not established
    lo, hi = regions.share_verdict(9, 12)[1]
    from scipy.stats import beta  # Clopper–Pearson: beta quantiles

    assert lo == pytest.approx(beta.ppf(0.05, 9, 4)) and hi == pytest.approx(beta.ppf(0.95, 10, 3))
    split = fractions({0.222: _fr(0.6, 0.9, 1.0, 0.7), 0.1: _fr(0.05, 0.7, 0.95, 0.3), 0.01: _fr(0.0, 0.15, 0.6, 0.02)})
    split["lower"].loc[{"contact_time": 0.1, "seed": SEEDS12[:6]}] = 0.6  # half the seeds' lower halves flow
    v = claims.claim4(split)
    assert v.data["counts"][0.1]["lower"] == {"convects": 6, "partly": 0, "still": 6}
    assert v.parts["t_c = 0.1: lower half still"] == INTERMEDIATE and v.verdict == INTERMEDIATE


# -- claim 5 ---------------------------------------------------------------------------------
def _step(t, at):  # J jumps between the grid points around ``at``
    return 0.2 if t < at else 2.0


def test_claim5_sigma_crosses_one_where_J_jumps():
    # σ ∝ 1/t_c crossing 1 at t_c ≈ 0.04; J jumps between 0.0316 and 0.0562; σ(0.00316) ≈ 13 ≫ 3
    v = claims.claim5(fig4_ds(lambda t: _step(t, 0.04), lambda t: 0.04 / t))
    assert v.verdict == REPRODUCED
    assert v.data["t_sigma"] == pytest.approx(0.04, rel=0.1)


def test_claim5_far_apart_or_small_sigma_is_not_reproduced():
    far = claims.claim5(fig4_ds(lambda t: _step(t, 0.15), lambda t: 0.006 / t))  # σ = 1 at 0.006, J jumps at 0.15
    assert far.parts["σ = 1 where J_u rises sharply"] == NOT_REPRODUCED and far.verdict == NOT_REPRODUCED
    small = claims.claim5(fig4_ds(lambda t: _step(t, 0.04), lambda t: 0.005 / t))  # σ(0.00316) ≈ 1.6 < 3
    assert small.parts["σ(t_c = 0.00316) > 3"] == NOT_REPRODUCED
    never = claims.claim5(fig4_ds(lambda t: _step(t, 0.04), lambda t: 5.0))  # σ never drops below 1
    assert never.parts["σ = 1 where J_u rises sharply"] == NOT_REPRODUCED


def test_claim5_reports_the_rise_out_of_the_floor_beside_the_steepest_slope():
    # no flow below 0.01 cs, a slow rise from 0.01 to 0.0316 cs, a jump between 0.0316 and 0.0562 cs
    def J(t):
        return 0.0 if t < 0.009 else 0.3 if t < 0.04 else 2.0

    v = claims.claim5(fig4_ds(J, lambda t: 0.04 / t, spread=0.001))
    assert v.data["t_J"] == pytest.approx(math.sqrt(0.0316 * 0.0562), rel=1e-6)
    assert v.data["t_E"] == pytest.approx(math.sqrt(0.00562 * 0.01), rel=1e-6)  # emerges between 0.00562 and 0.01
    assert any(n.startswith("rise out of the floor (not judged)") for n in v.notes)


# -- claim 6 ---------------------------------------------------------------------------------
def walls_ds(J20, J1, spread=0.05, seed=0):
    rng = np.random.default_rng(seed)
    mean = np.array([J20, J1])  # (wall_factor, contact_time)
    j2 = _seeds(mean**2, spread, rng)
    dims = ("wall_factor", "contact_time", "seed")
    return xr.Dataset({"J2_u": (dims, j2), "J": (dims, np.sqrt(np.maximum(j2, 0) + FLOOR**2))},
                      coords={"wall_factor": [20.0, 1.0], "contact_time": [0.222, 0.1], "seed": SEEDS})


def test_claim6_weaker_without_wall_dissipation():
    assert claims.claim6(walls_ds([2.0, 1.5], [1.0, 0.5])).verdict == REPRODUCED


def test_claim6_stronger_or_equal_without_wall_dissipation():
    assert claims.claim6(walls_ds([1.0, 0.5], [2.0, 1.5])).verdict == NOT_REPRODUCED
    assert claims.claim6(walls_ds([2.0, 1.52], [1.0, 1.5], spread=0.3)).verdict != REPRODUCED


def test_missing_sweeps_give_ambiguous_verdicts():
    for v in (claims.claim1(None), claims.claim2(None), claims.claim3(None), claims.claim4(None),
              claims.claim5(None), claims.claim6(None)):
        assert v.verdict == AMBIGUOUS and v.notes[0].startswith("no data")


# -- the whole report from tiny sweeps ----------------------------------------------------
@pytest.fixture(scope="module")
def tiny_report(tmp_path_factory):
    out = tmp_path_factory.getbasetemp() / "tiny_paper"  # shared with the other modules: runs are reused
    path = pipeline.reproduce(out, specs=pipeline.tiny_specs(), workers=1, progress=False, mode="tiny (test)")
    return out, path


def test_report_has_a_verdict_per_claim_and_inline_figures(tiny_report):
    out, md_path = tiny_report
    md = md_path.read_text()
    for k in range(1, 7):
        line = next(line for line in md.splitlines() if line.startswith(f"## Claim {k}: "))
        assert line.split(": ", 1)[1] in VERDICTS
    # six claims, the realistic t_c, the preparation, "beyond the paper", the wall friction
    assert "**Rule.**" in md and md.count("**Rule.**") == 10
    for name in ("fig1", "fig2", "fig3", "fig4", "walls"):
        assert f"]({name}/{name}.png)" in md and (out / name / f"{name}.png").exists()
    html = (out / "REPORT.html").read_text()
    assert html.count("data:image/png;base64,") == 7 and "<table>" in html  # five figures, the onset curve, models
    verdicts = json.loads((out / "verdicts.json").read_text())
    assert sorted(verdicts) == [str(k) for k in range(1, 7)] and all(v["verdict"] in VERDICTS for v in verdicts.values())


def test_report_states_run_time_machine_and_parameters(tiny_report):
    out, md_path = tiny_report
    md = md_path.read_text()
    meta = json.loads((out / "reproduce.json").read_text())
    assert meta["wall_time_s"] > 0 and meta["machine"]["cpu_count"] >= 1 and meta["mode"] == "tiny (test)"
    assert "wall time of the whole reproduction" in md and meta["machine"]["platform"] in md
    assert "Parameters: tiny (test)" in md and "n_grains = 20" in md
    # the mean ± s.e. in the claim 3 table are those of the fig4 sweep
    from vibrobed.analysis.stats import stat_of
    from vibrobed.reproduction.verdict import ju_text
    from vibrobed.study.sweep import load_sweep

    fig4 = load_sweep(out / "fig4").sel(contact_time=0.222)
    J = fig4["J"].values
    # J_u of the seed mean of Ĵ², then the paper's J beside it
    row = f"| 0.222 | {ju_text(stat_of(fig4['J2_u'].values))} | {J.mean():.3g} ± {J.std(ddof=1) / math.sqrt(3):.2g} | 3 |"
    assert row in md


def test_reproduce_again_recomputes_nothing(tiny_report):
    out, _ = tiny_report
    before = (out / "verdicts.json").read_text()
    fig3 = pipeline.tiny_specs()["fig3"]  # one sweep is enough (and quick to plot)
    pipeline.reproduce(out, specs=[fig3], workers=1, progress=False, mode="tiny (test)")
    meta = json.loads((out / "reproduce.json").read_text())
    assert meta["computed"] == 0 and meta["reused"] == len(list(fig3.points()))
    assert (out / "verdicts.json").read_text() == before  # same runs, same verdicts


def test_html_renders_the_markdown_and_escapes_text(tmp_path):
    from PIL import Image

    Image.new("RGB", (4, 3), "white").save(tmp_path / "f.png")
    md = ("# Title\n\nJ > 2 and <script>x</script> with **bold** and `code`.\n\n| a | b |\n|---|---|\n| 1 \\| 2 | 3 |\n\n"
          "![a figure](f.png)\n")
    html = render.render_html(md, tmp_path)
    assert "<h1>Title</h1>" in html and "<strong>bold</strong>" in html and "<code>code</code>" in html
    assert "&lt;script&gt;" in html and "<script>" not in html and "J &gt; 2" in html
    assert "<table>" in html and "<td>1 | 2</td>" in html
    assert html.count("data:image/png;base64,") == 1 and 'alt="a figure"' in html


def test_beyond_the_paper_section_judges_each_model_or_says_not_yet_run(tiny_report, tmp_path):
    out, path = tiny_report
    md = path.read_text()
    assert "## Beyond the paper: other contact laws" in md
    from vibrobed.study.experiments import MODELS

    for label in MODELS:  # the tiny reproduction ran every model: a verdict each, no "not yet run"
        row = next(line for line in md.splitlines() if line.startswith(f"| {label} |"))
        assert "not yet run" not in row and row.count("**") == 4
    assert "The hard-disk limit t_c → 0 (the event-driven engine) is not a point of this study." in md
    # without the models sweep, every row says so and holds no number
    blocks = beyond.beyond_blocks(tmp_path)
    rows = next(b for b in blocks if b[0] == "table")[2]
    assert all(r[1] == r[2] == "not yet run" for r in rows)


# the polydisperse preparation is a kernel variant of its own (about 20 CPU-s of a cold suite): the default suite
# runs the two monodisperse ones, whose table leaves the third column "not yet run", and the slow suite all three
@pytest.mark.parametrize("n_run", [2, pytest.param(3, marks=pytest.mark.slow)])
def test_preparation_section_says_not_yet_run_then_judges_each_preparation(tmp_path, n_run):
    from vibrobed.study.experiments import PREPARATIONS
    from vibrobed.study.sweep import SweepSpec, run_sweep

    rows = next(b for b in beyond.preparation_blocks(tmp_path) if b[0] == "table")[2]
    assert [r[0] for r in rows] == ["2", "3", "5"] and all("not yet run" in r for r in rows)
    base = dict(n_grains=20, width=5.0, periods=4, transient=1, settle_time=40.0)
    run_these = dict(list(PREPARATIONS.items())[:n_run])
    for sp in (SweepSpec("preparation", {**base, "alpha": 2.0}, {"contact_time": [0.0316, 0.1, 0.222]}, (0, 1),
                         variants=run_these),
               SweepSpec("preparation-onsets", base, {"contact_time": [0.1], "alpha": [1.0, 3.0]}, (0, 1),
                         variants=run_these)):
        run_sweep(sp, tmp_path / sp.name, runs_dir=tmp_path / "runs", progress=False, workers=1)
    blocks = beyond.preparation_blocks(tmp_path)
    rows = next(b for b in blocks if b[0] == "table")[2]
    for r in rows:
        ran, left = r[1:1 + n_run], r[1 + n_run:4]
        assert all(c.strip("*") in VERDICTS for c in ran) and all(c == "not yet run" for c in left)
        assert r[4] == ("no" if len(set(ran)) == 1 else "yes")


def test_reproduce_runs_the_experiments_beyond_the_paper_variant_by_variant(tmp_path_factory):
    out = tmp_path_factory.getbasetemp() / "tiny_paper"  # the first round's runs are reused
    tiny = pipeline.tiny_specs()
    models = tiny.pop("models")
    pipeline.reproduce(out, specs={"fig4": tiny["fig4"]}, workers=1, progress=False, mode="tiny (test)",
                     beyond={"models": models})
    meta = json.loads((out / "reproduce.json").read_text())
    assert set(meta["phases_s"]) == {"first round", "beyond the paper"}
    ds = xr.open_dataset(out / "models" / "sweep.nc")
    assert (ds["status"] == "ok").all() and list(ds["variant"].values) == list(models.variants)
    md = (out / "REPORT.md").read_text()
    assert all(label in md for label in models.variants)


# -- the judge -------------------------------------------------------------------------------
def test_a_judge_holds_its_margins_and_the_fixed_rule_is_the_default():
    a, b = Stat(1.5, 0.1, 3), Stat(1.0, 0.1, 3)  # Δ = 0.5, se = sqrt(0.1² + 0.1²): z = 3.54
    fixed = rules.FIXED.greater(a, b)
    assert fixed.verdict == REPRODUCED and fixed.k == rules.K and fixed.z == pytest.approx(0.5 / math.sqrt(0.02))
    assert rules.greater(a, b) == fixed and rules.FIXED.greater(b, a).verdict == NOT_REPRODUCED  # any wrong sign
    wide = rules.Judge.sequential({rules.K: 4.0, (rules.K, "threshold"): 6.0})
    c = wide.greater(a, b)
    assert c.verdict == AMBIGUOUS and c.k == 4.0  # 3.54 < 4
    assert wide.greater(b, a).verdict == AMBIGUOUS  # both directions alike: −3.54 > −4 is no verdict
    assert wide.greater(Stat(0.0, 0.1, 3), b).verdict == NOT_REPRODUCED  # z = −7.1 < −4
    assert wide.greater(a, b, rules.K_SCAN).k == rules.K_SCAN  # a k it does not map is used as it is
    # against an exact number the threshold margin holds: z = (0.7 − 0.2)/0.1 = 5
    t = wide.greater(Stat(0.7, 0.1, 3), rules.constant(0.2))
    assert t.k == 6.0 and t.verdict == AMBIGUOUS
    assert rules.FIXED.greater(Stat(0.7, 0.1, 3), rules.constant(0.2)).verdict == REPRODUCED
    assert rules.Judge({rules.K: 4.0}).margin(rules.K, threshold=True) == 4.0  # no threshold margin: the pair's
    with pytest.raises(TypeError):
        wide.margins[rules.K] = 1.0  # a judge does not change once made
    # the claims judge by the judge they are given, and by the fixed rule without one
    walls = walls_ds([2.0, 1.5], [1.0, 0.5])
    assert claims.claim6(walls).verdict == REPRODUCED
    assert claims.claim6(walls, rules.Judge.sequential({rules.K: math.inf})).verdict == AMBIGUOUS
    assert rules.FIXED.margins == {} and not rules.FIXED.symmetric  # judging with margins left the default alone


def test_report_opens_with_findings_generated_from_its_data(tiny_report):
    out, md_path = tiny_report
    md = md_path.read_text()
    head = md.split("## Findings", 1)[1].split("\n## ", 1)[0]
    items = [line for line in head.splitlines() if line.startswith("- ")]
    assert 3 <= len(items) <= 8 and all(any(ch.isdigit() for ch in line) for line in items)
    verdicts = json.loads((out / "verdicts.json").read_text())
    tally = {v["verdict"] for v in verdicts.values()}
    assert items[0].startswith("- Of the paper's six claims") and all(t in items[0] for t in tally)
    assert "SPEC" not in md  # the report is self-contained: it cites the paper and the project's own docs


def test_ramp_and_fields_sections_read_what_their_commands_wrote(tmp_path):
    assert beyond.ramp_blocks(tmp_path) == [] and beyond.fields_blocks(tmp_path) == []
    (tmp_path / "ramp").mkdir()
    h = {"onset_up": 1.25, "onset_up_90": [1.16, 1.31], "onset_down": 1.26, "onset_down_90": [1.05, 1.3], "seeds": 8,
         "hysteretic": False, "roll": {"onset_up": 1.32, "onset_up_90": [1.31, 1.33], "onset_down": None,
                                       "onset_down_90": [math.nan, math.nan], "hysteretic": False}}
    (tmp_path / "ramp" / "hysteresis_tc_0.141.json").write_text(json.dumps(h))
    table = next(b for b in beyond.ramp_blocks(tmp_path) if b[0] == "table")
    assert table[2] == [["0.141", "8", "1.25 [1.16, 1.31]", "1.26 [1.05, 1.3]", "1.32 [1.31, 1.33]", "none", "no"]]
    from vibrobed.reproduction.findings import sentences

    line = next(s for s in sentences(tmp_path, claims_none(), None) if "ramping" in s)
    assert "no hysteresis resolved" in line and "1.25" in line and "1.26" in line


def claims_none():
    return [claims.claim1(None), claims.claim2(None), claims.claim3(None), claims.claim4(None), claims.claim5(None),
            claims.claim6(None)]
