"""The report's wall-friction section: its answer by the rules of claims 3 and 5 at μ_w = 0.5, and its map.

Synthetic sweeps stand in for the runs (as in test_report.py): J_u falls with t_c or not, σ ∝ 1/t_c crosses 1
where J rises; the spread between seeds is small, so each rule's verdict is the designed one."""

import math

import numpy as np
import pytest
import xarray as xr

from vibrobed.analysis.sweeps import SweepData
from vibrobed.reproduction import wall_friction as wf
from vibrobed.reproduction.rules import NOT_REPRODUCED, REPRODUCED
from vibrobed.study.experiments import FIG4_CONTACT_TIMES, REALISTIC_TC, WALL_FRICTIONS, experiment

TCS = sorted([REALISTIC_TC, *FIG4_CONTACT_TIMES])
SEEDS = [0, 1, 2]


def sweep(ju_of, variants=("viscous pairs", "pairs mu = 0.5 + rotation"), mus=WALL_FRICTIONS, seed=0):
    """dims (variant, contact_time, wall_friction, seed): J2_u = ju_of(variant, t_c, μ_w)² ± 2 %, σ = 0.04/t_c."""
    rng = np.random.default_rng(seed)
    shape = (len(variants), len(TCS), len(mus), len(SEEDS))
    j = np.array([[[ju_of(v, t, m) for m in mus] for t in TCS] for v in variants])
    j2 = (j**2)[..., None] * (1 + 0.02 * rng.standard_normal(shape))
    sigma = np.broadcast_to((0.04 / np.array(TCS))[None, :, None, None], shape) * (1 + 0.02 * rng.standard_normal(shape))
    dims = ("variant", "contact_time", "wall_friction", "seed")
    return xr.Dataset({"J2_u": (dims, j2), "J": (dims, np.sqrt(j2 + 0.01)), "sigma": (dims, sigma),
                       "status": (dims, np.full(shape, "ok"))},
                      coords={"variant": list(variants), "contact_time": TCS, "wall_friction": mus, "seed": SEEDS})


def dies(v, t, mu):  # convection jumps on between 0.0316 and 0.0562 cs, where σ = 0.04/t_c crosses 1
    return 0.05 if t < 0.04 else 2.0


def test_the_experiment_spans_fig4_the_realistic_tc_and_the_walls_of_the_question():
    spec = experiment("wall-friction")
    assert spec.grid["wall_friction"] == WALL_FRICTIONS and math.isinf(WALL_FRICTIONS[-1])
    assert spec.grid["contact_time"] == TCS and set(spec.variants) == {"viscous pairs", "pairs mu = 0.5 + rotation"}
    ctl = experiment("wall-friction-controls")
    assert ctl.grid["wall_friction"] == [0.5, math.inf] and len(ctl.variants) == 2
    cfgs = [c for _, c in spec.points()]
    assert len({c.key() for c in cfgs}) == len(cfgs) == 2 * len(TCS) * len(WALL_FRICTIONS) * 3


def test_convection_that_dies_where_sigma_crosses_one_answers_yes():
    rows, judged = wf.verdict_rows(sweep(dies))
    assert judged == {"viscous pairs": (REPRODUCED, REPRODUCED), "pairs mu = 0.5 + rotation": (REPRODUCED, REPRODUCED)}
    assert wf.answer(*judged["viscous pairs"]) == "yes"
    assert sum("(judged)" in r[1] for r in rows) == 2 and len(rows) == 2 * len(WALL_FRICTIONS)


def test_convection_that_grows_as_tc_falls_answers_no():
    # with physical walls the bed convects more as t_c falls: claim 3's rule fails, the answer is no
    rows, judged = wf.verdict_rows(sweep(lambda v, t, mu: 1.0 + 0.3 * math.log10(0.316 / t)))
    assert judged["viscous pairs"][0] == NOT_REPRODUCED and wf.answer(*judged["viscous pairs"]) == "no"


def test_the_section_says_not_yet_run_and_shows_its_rule(tmp_path):
    blocks = wf.wall_friction_blocks(tmp_path)
    text = " ".join(str(b[1]) for b in blocks)
    assert "**Rule.**" in text and "Not yet run" in text and "μ_w = 0.5" in text


def test_the_map_draws_one_row_per_pair_model(tmp_path):
    from vibrobed.viz.common import save
    from vibrobed.viz.wall_friction import wall_friction_map

    axes = wall_friction_map(SweepData(sweep(dies)))
    assert len(axes) == 4
    cells = [t for t in axes[0].texts]
    assert len(cells) == len(TCS) * len(WALL_FRICTIONS)
    assert float(cells[-1].get_text()) == pytest.approx(2.0, rel=0.05)  # 0.316 cs, μ_w = ∞: J_u ≈ 2
    assert [t.get_text() for t in axes[0].get_yticklabels()][-1] == "∞ (paper)"
    assert all(p.exists() for p in save(axes[0].figure, tmp_path / "wall_friction"))
    from vibrobed.viz.figures import figure_name

    assert figure_name(SweepData(sweep(dies), spec=experiment("wall-friction"))) == "wall_friction"


def test_the_event_points_stand_beside_the_soft_bed_at_the_same_tc_with_their_z():
    spec = experiment("wall-friction-event")
    assert spec.grid["wall_friction"] == [m for m in WALL_FRICTIONS if math.isfinite(m)]
    cfgs = [c for _, c in spec.points()]
    assert {c.engine for c in cfgs} == {"event"} and {c.contact_time for c in cfgs} == {REALISTIC_TC}
    assert all(not c.event_resting for c in cfgs if c.friction_coefficient)  # rough disks: TC model alone
    mus = spec.grid["wall_friction"]
    dims = ("variant", "wall_friction", "seed")
    shape = (2, len(mus), len(SEEDS))
    h = np.broadcast_to(np.array([8.0, 8.2, 8.4])[None, None, :], shape)  # mean 8.2, s.e. 0.2/sqrt(3)
    event = xr.Dataset({k: (dims, np.full(shape, 1.0)) for k in ("J2_u", "sigma", "v0")} | {"h_cm": (dims, h.copy()),
                       "status": (dims, np.full(shape, "ok"))},
                       coords={"variant": list(spec.variants), "wall_friction": mus, "seed": SEEDS})
    soft = sweep(dies)
    soft["v0"] = soft["sigma"] * 0 + 1.0
    soft["h_cm"] = xr.zeros_like(soft["sigma"]) + np.array([7.6, 7.8, 8.0])  # mean 7.8, the same s.e.
    rows = wf.event_rows(event, soft, REALISTIC_TC)
    assert len(rows) == 2 * len(mus) and rows[0][:3] == ["viscous pairs", "0", "3"]
    z = 0.4 / math.hypot(0.2 / math.sqrt(3), 0.2 / math.sqrt(3))  # (8.2 − 7.8)/combined s.e. = 2.45
    assert rows[0][-1].endswith(f"({z:+.1f})") and "8.2 ± 0.12 / 7.8 ± 0.12" in rows[0][-1]
    alone = wf.event_rows(event, None, REALISTIC_TC)
    assert alone[0][-1].endswith("/ not yet run")


def test_the_sigma_map_greys_a_compacted_cell_and_still_writes_its_value():
    from vibrobed.viz.wall_friction import wall_friction_map

    ds = sweep(dies)
    ds["sigma"][0, 1, -1, :] = -3.0  # viscous pairs, 0.00316 cs, the paper's wall: the bed compacted
    axes = wall_friction_map(SweepData(ds))
    texts = {t.get_text() for t in axes[1].texts}
    assert "-3" in texts and len(axes[1].texts) == len(TCS) * len(WALL_FRICTIONS)
    grey = [p for p in axes[1].patches if p.get_facecolor()[:3] == (0.8, 0.8, 0.8)]
    assert len(grey) == 1 and grey[0].get_xy() == (0.5, len(WALL_FRICTIONS) - 1.5)


def test_a_control_that_changes_the_answer_says_so(tmp_path):
    main = sweep(dies)
    ctl = sweep(lambda v, t, mu: 1.0 + 0.3 * math.log10(0.316 / t), variants=("w = 0.05",), mus=[0.5, math.inf])
    for name, ds in (("wall-friction", main), ("wall-friction-controls", ctl)):
        (tmp_path / name).mkdir()
        ds.to_netcdf(tmp_path / name / "sweep.nc")
    text = " ".join(str(b[1]) for b in wf.wall_friction_blocks(tmp_path))
    assert "**Answer (viscous pairs): yes.**" in text
    assert "Control w = 0.05: no at μ_w = 0.5 (claim 3 not reproduced" in text
    assert "where the box of the paper gives yes: the control changes the answer." in text


def test_the_controls_at_the_realistic_tc_stand_beside_the_papers_box_with_their_z(tmp_path):
    """The controls' beds at t_c = 0.001 cs against the paper's box with viscous pairs at the same μ_w: a control
    whose h_cm is 0.4 mm higher with seed s.e. 0.2/sqrt(3) on both sides reads z = +2.4; without the main sweep, the
    cells say so."""
    main = sweep(dies)
    ctl = sweep(dies, variants=("w = 0.05",), mus=[0.5, math.inf])
    for ds, hs in ((main, [7.6, 7.8, 8.0]), (ctl, [8.0, 8.2, 8.4])):
        ds["v0"] = ds["sigma"] * 0 + 1.0
        ds["h_cm"] = xr.zeros_like(ds["sigma"]) + np.array(hs)
    rows = wf.control_rows(ctl, main, REALISTIC_TC)
    assert [r[:3] for r in rows] == [["w = 0.05", "0.5", "3"], ["w = 0.05", "∞ (the paper's wall)", "3"]]
    z = 0.4 / math.hypot(0.2 / math.sqrt(3), 0.2 / math.sqrt(3))
    assert all(r[-1] == f"8.2 ± 0.12 / 7.8 ± 0.12 ({z:+.1f})" for r in rows)
    assert wf.control_rows(ctl, None, REALISTIC_TC)[0][-1].endswith("/ not yet run")
    for name, ds in (("wall-friction", main), ("wall-friction-controls", ctl)):
        (tmp_path / name).mkdir()
        ds.to_netcdf(tmp_path / name / "sweep.nc")
    text = " ".join(str(b[1]) for b in wf.wall_friction_blocks(tmp_path))
    assert f"**The controls at t_c = {REALISTIC_TC:g} cs**" in text


def test_a_section_is_spliced_in_place_of_its_old_text():
    from vibrobed.reproduction.render import splice_section

    md = "# R\n\n## A\n\nold a\n\n## B\n\nold b\n\n## C\n\nc\n"
    assert splice_section(md, "## B\n\nnew b\n") == "# R\n\n## A\n\nold a\n\n## B\n\nnew b\n\n## C\n\nc\n"
    assert splice_section(md, "## C\n\nnew c") == "# R\n\n## A\n\nold a\n\n## B\n\nold b\n\n## C\n\nnew c\n"
    with pytest.raises(ValueError, match="no section 'D'"):
        splice_section(md, "## D\n\nx")
    with pytest.raises(ValueError, match="heading"):
        splice_section(md, "no heading")


def test_the_wall_friction_section_is_rebuilt_from_its_sweeps_alone(tmp_path, capsys):
    """`vibrobed reproduce --section wall-friction` sets the section rebuilt from the sweeps into REPORT.md and
    REPORT.html and leaves every other section as it was (their runs are not needed); other sections are refused."""
    from vibrobed.cli.main import main

    head = "## Beyond the paper: wall friction against contact time"
    (tmp_path / "REPORT.md").write_text(f"# Report\n\n## Claim 1\n\nkept\n\n{head}\n\nstale\n\n## Later\n\nkept too\n")
    assert main(["reproduce", "--out", str(tmp_path), "--section", "wall-friction"]) == 0
    md = (tmp_path / "REPORT.md").read_text()
    assert "stale" not in md and "Not yet run" in md and md.count("kept") == 2 and md.index(head) < md.index("## Later")
    assert "Not yet run" in (tmp_path / "REPORT.html").read_text()
    (tmp_path / "wall-friction").mkdir()
    sweep(dies).to_netcdf(tmp_path / "wall-friction" / "sweep.nc")
    assert main(["reproduce", "--out", str(tmp_path), "--section", "wall-friction"]) == 0
    assert "**Answer (viscous pairs): yes.**" in (tmp_path / "REPORT.md").read_text()
    assert main(["reproduce", "--out", str(tmp_path), "--section", "fig4"]) == 2
    # the contact models' section alone, the same way: without its sweep every model reads "not yet run"
    models = "## Beyond the paper: other contact laws"
    (tmp_path / "REPORT.md").write_text(f"# Report\n\n{models}\n\nstale\n\n{head}\n\nkept\n")
    assert main(["reproduce", "--out", str(tmp_path), "--section", "models"]) == 0
    md = (tmp_path / "REPORT.md").read_text()
    assert "stale" not in md and md.count("| not yet run | not yet run |") == 5 and md.endswith(f"{head}\n\nkept\n")
    assert "is not a point of this study" in md
    assert main(["reproduce", "--out", str(tmp_path / "none"), "--section", "wall-friction"]) == 2
    assert "no report" in capsys.readouterr().err


def test_runs_that_shared_a_bed_across_the_walls_are_named_in_the_section(tmp_path):
    """Rest heights bit-identical across μ_w at one (pair model, t_c, seed) mean one shared prepared bed: of 6 μ_w
    sharing one, 5 started from another's; distinct rest heights (each run its own bed) give no caveat."""
    ds = sweep(dies)
    n_groups = ds.sizes["variant"] * ds.sizes["contact_time"] * ds.sizes["seed"]
    rng = np.random.default_rng(3)
    own = rng.uniform(7.0, 7.4, (ds.sizes["variant"], ds.sizes["contact_time"], ds.sizes["wall_friction"], ds.sizes["seed"]))
    ds["h_cm0"] = (ds["J2_u"].dims, own)
    assert wf.shared_beds(ds) == (0, own.size) and wf.shared_beds_text("wall-friction", ds) is None
    one = np.broadcast_to(own[:, :, :1, :], own.shape).copy()  # every μ_w the first one's bed
    ds["h_cm0"] = (ds["J2_u"].dims, one)
    assert wf.shared_beds(ds) == (n_groups * (ds.sizes["wall_friction"] - 1), one.size)
    (tmp_path / "wall-friction").mkdir()
    ds.to_netcdf(tmp_path / "wall-friction" / "sweep.nc")
    text = " ".join(str(b[1]) for b in wf.wall_friction_blocks(tmp_path))
    assert f"**Caveat (wall-friction).** {n_groups * 5} of {one.size} runs started from a bed" in text
