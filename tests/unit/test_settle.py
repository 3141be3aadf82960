"""The settled reproduction on the tiny experiments: rounds, stopping, records, report."""

import json

import pytest

from vibrobed.analysis.sequential import boundary, looks
from vibrobed.cli.main import main
from vibrobed.reproduction import pipeline, rules, sections

# every test that shares the tiny reproduction in the session's tiny_paper directory runs on one xdist
# worker (--dist loadgroup), so the reproduction is made once, not once per worker
pytestmark = pytest.mark.xdist_group("tiny_paper")


@pytest.fixture(scope="module")
def settled(tmp_path_factory):
    out = tmp_path_factory.getbasetemp() / "tiny_paper"  # shared with test_report: the first round is reused
    pipeline.reproduce(out, specs=pipeline.tiny_specs(), workers=1, progress=False, mode="tiny (test)", adaptive_seeds=True,
                     max_seeds=6)
    return out, json.loads((out / "settle.json").read_text()), json.loads((out / "verdicts.json").read_text())


def test_every_claim_is_decided_or_said_undecided_with_its_seeds(settled):
    out, st, verdicts = settled
    assert st["looks"] == [3, 6]
    n = len(st["rounds"])
    assert [r["margins"]["2"] for r in st["rounds"]] == pytest.approx(list(boundary(2.0, looks(6)))[:n])
    assert [r["margins"]["2 (threshold)"] for r in st["rounds"]] == pytest.approx(
        list(boundary(2.0, looks(6), one_sample=True))[:n])
    for c in map(str, range(1, 7)):
        v = st["claims"][c]
        assert v["verdict"] in rules.VERDICTS
        if v["verdict"] == rules.AMBIGUOUS:
            assert v["look"] is None and "undecided within 6 seeds" in v["note"] and v["seeds"] == 6
        else:
            assert v["look"] in (1, 2) and v["seeds"] == 3 * v["look"]
        assert verdicts[c]["verdict"] == v["verdict"] and "verdict_fixed_margin" in verdicts[c]


def test_only_the_points_of_open_parts_get_more_seeds(settled):
    out, st, _ = settled
    from vibrobed.reproduction.adaptive import CLAIM_SWEEPS, feeds

    first = st["rounds"][0]
    open_parts = {int(c): ps for c, ps in first["open_parts"].items()}
    for name, counts in st["per_point"].items():  # every point's seed count is recorded
        if name not in {"fig1", "fig2", "fig3", "fig4", "walls", "models"}:
            continue
        for label, n in counts.items():
            coords = json.loads(label) if label != "all" else {}
            fed = any(feeds(p, coords) for c, ps in open_parts.items() if name in CLAIM_SWEEPS[c] for p in ps)
            assert n == 3 or (fed and n > 3), (name, label, n)
    decided_first = {int(c) for c in st["claims"] if st["claims"][c]["look"] == 1}
    assert not decided_first & set(open_parts)


def test_a_decided_part_keeps_its_verdict(settled):
    _, st, _ = settled
    for v in st["claims"].values():
        for part, d in v["part_looks"].items():
            assert d["seeds"] == 3 * d["look"] and d["verdict"] != rules.AMBIGUOUS
            if v["verdict"] != rules.AMBIGUOUS:
                assert v["parts"][part] == d["verdict"]


def test_onsets_are_bisected_with_each_rows_seeds(settled):
    out, st, _ = settled
    from vibrobed.analysis.sweeps import REFINE, merged_fig1
    from vibrobed.study.sweep import load_sweep

    bis = st.get("bisection") or json.loads((out / "reproduce.json").read_text())["settle"]["bisection"]
    if not bis:
        pytest.skip("no onset inside the tiny grid to bisect")
    ref = load_sweep(out / REFINE)
    fig1 = load_sweep(out / "fig1")
    for tc, alphas in bis.items():
        grid = fig1["alpha"].values
        assert alphas[0] > grid.min() and alphas[0] < grid.max() and alphas[0] not in grid
        done = (ref["status"].sel(contact_time=float(tc), alpha=alphas[0]) == "ok").sum().item()
        assert done == (fig1["status"].sel(contact_time=float(tc)) == "ok").all("alpha").sum().item()
    merged = merged_fig1(out)
    assert set(merged["alpha"].values) == set(fig1["alpha"].values) | set(ref["alpha"].values)


def test_report_states_the_design_and_keeps_the_fixed_rule_beside(settled):
    out, st, _ = settled
    md = (out / "REPORT.md").read_text()
    assert "Group-sequential design fixed before the data" in md and "fixed-margin rule" in md
    assert st["design"] in md


def test_max_seeds_needs_settle_and_a_number(capsys, tmp_path):
    assert main(["reproduce", "--out", str(tmp_path / "x"), "--max-seeds", "6"]) == 2
    assert main(["reproduce", "--out", str(tmp_path / "x"), "--settle", "--max-seeds", "2"]) == 2
    assert "--max-seeds" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()


@pytest.mark.parametrize("verdict, at_last, without, stands", [
    (rules.REPRODUCED, rules.REPRODUCED, rules.AMBIGUOUS, True),  # a margin established it
    (rules.NOT_REPRODUCED, rules.NOT_REPRODUCED, rules.AMBIGUOUS, True),
    (rules.NOT_REPRODUCED, rules.AMBIGUOUS, rules.NOT_REPRODUCED, False),  # a late onset made by the wide margin
    (rules.NOT_REPRODUCED, rules.NOT_REPRODUCED, rules.NOT_REPRODUCED, False),  # a wrong sign needs no margin
    (rules.REPRODUCED, rules.AMBIGUOUS, rules.AMBIGUOUS, False),
])
def test_an_early_verdict_stands_only_where_the_margin_established_it(verdict, at_last, without, stands):
    from vibrobed.reproduction.adaptive import established

    assert established(verdict, at_last, without) is stands


def test_realistic_onset_order_by_intervals():
    import math

    from vibrobed.analysis.onsets import Onset

    def o(lo, hi):
        return Onset(None if math.isinf(lo) else (lo + hi) / 2, lo, hi, 3, 0.0)

    inf = math.inf
    assert rules.onset_not_earlier(o(2.6, 3.0), o(2.1, 2.5)) == rules.REPRODUCED
    assert rules.onset_not_earlier(o(1.5, 1.9), o(2.1, 2.5)) == rules.NOT_REPRODUCED
    assert rules.onset_not_earlier(o(2.2, 3.0), o(2.1, 2.5)) == rules.AMBIGUOUS
    assert rules.onset_not_earlier(o(5.5, inf), o(2.1, 2.5)) == rules.REPRODUCED  # beyond the grid at 0.001
    assert rules.onset_not_earlier(o(inf, inf), o(inf, inf)) == rules.AMBIGUOUS  # neither has an onset
    assert rules.onset_not_earlier(o(1.5, 2.0), o(inf, inf)) == rules.NOT_REPRODUCED


@pytest.mark.slow
def test_settle_runs_unchanged_on_a_dask_cluster(tmp_path):
    # the same rounds on a Dask LocalCluster give the same decisions and seed counts as on the process pool
    tiny = pipeline.tiny_specs()
    specs = {k: tiny[k] for k in ("fig4", "walls")}
    pipeline.reproduce(tmp_path / "pool", specs=dict(specs), workers=2, progress=False, mode="tiny (test)", adaptive_seeds=True,
                     max_seeds=6)
    pipeline.reproduce(tmp_path / "dask", specs=dict(specs), scheduler="local", workers=2, progress=False,
                     mode="tiny (test)", adaptive_seeds=True, max_seeds=6)
    a, b = (json.loads((tmp_path / d / "settle.json").read_text()) for d in ("pool", "dask"))
    assert a["claims"] == b["claims"] and a["per_point"] == b["per_point"]


def test_the_report_says_why_each_undecided_claim_stays_undecided(settled):
    out, st, _ = settled
    why = sections.why_undecided(out, st)
    undecided = {c for c, v in st["claims"].items() if v["verdict"] == rules.AMBIGUOUS}
    assert set(why) == undecided
    md = (out / "REPORT.md").read_text()
    for c in undecided:
        open_parts = [p for p, v in st["claims"][c]["parts"].items() if v == rules.AMBIGUOUS]
        assert len(why[c]) == len(open_parts) and all(line.startswith(p) for line, p in zip(why[c], open_parts))
    if undecided:
        assert "Why the undecided claims stay undecided" in md
    verdicts = json.loads((out / "verdicts.json").read_text())
    assert {c for c, v in verdicts.items() if "undecided" in v} == undecided


def test_the_0_2_names_still_work_with_a_deprecation_warning(tmp_path):
    from vibrobed.reproduction import adaptive

    with pytest.warns(DeprecationWarning, match="adaptive_seeds"):
        pipeline.reproduce(tmp_path / "a", specs={}, progress=False, settle=True, max_seeds=6)
    meta = json.loads((tmp_path / "a" / "reproduce.json").read_text())
    assert meta["settle"]["looks"] == [3, 6] and set(meta["settle"]["claims"]) == {str(k) for k in range(1, 7)}
    with pytest.warns(DeprecationWarning, match="add_seed_rounds"):
        record = adaptive.settle(tmp_path / "b", {}, max_seeds=6)
    assert record["claims"] == meta["settle"]["claims"]  # no data: the same six undecided claims
    assert adaptive.SETTLE_FILE == adaptive.ROUNDS_FILE == "settle.json"


def test_the_0_2_module_paths_hold_their_0_2_names():
    import importlib
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        report, plots, settle = (importlib.import_module(f"vibrobed.{m}") for m in ("report", "plots", "settle"))
    for name in ("reproduce", "write_report", "evaluate", "claim1", "claim4", "greater", "combine", "paper_grid",
                 "fractions_dataset", "stats_along", "spearman", "settled_blocks", "RULE2", "ONSET_MIN_RISE", "K_SCAN"):
        assert hasattr(report, name), name
    for name in ("fig1", "plot_sweep", "load", "SweepData", "mobile_fractions", "run_mobile_fractions", "mean_field",
                 "log_crossing", "seed_stats", "stat_of", "MOVE_THRESHOLD_D0", "onsets_by_variant", "save"):
        assert hasattr(plots, name), name
    assert not hasattr(plots, "Stat") and not hasattr(report, "margins")  # gone: vibrobed.analysis.stats, a Judge
    for name in ("settle", "add_seeds", "feeds", "established", "merged_fig1", "refine_onsets", "REFINE", "SETTLE_FILE"):
        assert hasattr(settle, name), name
    assert report.reproduce is pipeline.reproduce and settle.settle is not settle.add_seed_rounds
