"""The settled reproduction on the tiny experiments: rounds, stopping, records, report."""

import json

import pytest

from vibrobed import report
from vibrobed.cli import main
from vibrobed.sequential import boundary, looks


@pytest.fixture(scope="module")
def settled(tmp_path_factory):
    out = tmp_path_factory.getbasetemp() / "tiny_paper"  # shared with test_report: the first round is reused
    report.reproduce(out, specs=report.tiny_specs(), workers=2, progress=False, mode="tiny (test)", settle=True,
                     max_seeds=6)
    return out, json.loads((out / "settle.json").read_text()), json.loads((out / "verdicts.json").read_text())


def test_every_claim_is_decided_or_said_undecided_with_its_seeds(settled):
    out, st, verdicts = settled
    assert st["looks"] == [3, 6]
    assert [r["margins"]["2.0"] for r in st["rounds"]] == pytest.approx(list(boundary(2.0, looks(6)))[: len(st["rounds"])])
    for c in map(str, range(1, 7)):
        v = st["claims"][c]
        assert v["verdict"] in report.VERDICTS
        if v["verdict"] == report.AMBIGUOUS:
            assert v["look"] is None and "undecided within 6 seeds" in v["note"] and v["seeds"] == 6
        else:
            assert v["look"] in (1, 2) and v["seeds"] == 3 * v["look"]
        assert verdicts[c]["verdict"] == v["verdict"] and "verdict_fixed_margin" in verdicts[c]


def test_only_the_sweeps_of_open_claims_get_more_seeds(settled):
    out, st, _ = settled
    open_after_first = {int(c) for c, v in st["rounds"][0]["verdicts"].items() if v == report.AMBIGUOUS}
    grown = {name for name, (lo, hi) in st["seeds_per_point"].items() if hi > 3}
    from vibrobed.settle import CLAIM_SWEEPS

    assert grown == {s for c in open_after_first for s in CLAIM_SWEEPS[c]}
    for name, counts in st["per_point"].items():  # every point's seed count is recorded
        assert all(n == st["seeds_per_point"][name][1] for n in counts.values())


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
