"""Reference files: a seed's own numbers with their conditions, refused with a clear message when a row is bad."""

from __future__ import annotations

from pathlib import Path

import pytest

from analysis.reference import ReferenceError, budget_fraction, load_reference

REFERENCES = Path(__file__).resolve().parent.parent / "analysis" / "references"
GOOD_ROW = "  - {env: fetch_slide, variant: {buffer: her}, value: 0.315, measure: final_test, epochs: 200, workers: 1}\n"


def write(tmp_path, text: str) -> Path:
    path = tmp_path / "reference.yaml"
    path.write_text(text)
    return path


@pytest.mark.parametrize("path", sorted(REFERENCES.glob("*.yaml")), ids=lambda p: p.stem)
def test_every_committed_reference_file_loads(path):
    assert load_reference(path).rows


def test_table_1_holds_its_five_cells_with_their_conditions():
    table = load_reference(REFERENCES / "per_vs_her.yaml")
    cells = {(r.env, r.variant["buffer"], r.variant["seeding"]): r.value for r in table.rows}
    assert cells == {("fetch_slide", "her", "shared"): 0.315, ("fetch_slide", "per", "shared"): 0.426,
                     ("fetch_slide", "per", "independent"): 0.40, ("fetch_pick_and_place", "her", "shared"): 0.776,
                     ("fetch_pick_and_place", "per", "shared"): 0.778}
    assert {(r.measure, r.epochs, r.workers) for r in table.rows} == {("final_test", 200, 1)}
    row = table.rows[0]
    assert row.matches({"buffer": "her", "seeding": "shared", "k": 4})
    assert not row.matches({"buffer": "per", "seeding": "shared"})
    assert budget_fraction(row, epochs=50, workers=1) == 0.25


@pytest.mark.parametrize("row,needle", [
    ("  - {env: fetch_slide, variant: {buffer: her}, value: 31.5, measure: final_test, epochs: 200, workers: 1}\n",
     "row 1: value=31.5 is not allowed: a success rate in [0, 1]"),
    ("  - {env: fetch_slide, variant: {buffer: her}, measure: final_test, epochs: 200, workers: 1}\n",
     "row 1: value=None is not allowed"),
    ("  - {env: fetch_slide, variant: {buffer: her}, value: 0.3, claim: better, measure: last, epochs: 2, "
     "workers: 1}\n", "row 1: value=0.3 is not allowed: a number in [0, 1] or a `claim`"),
    ("  - {env: fetch_slide, variant: {buffer: her}, value: 0.3, measure: best, epochs: 200, workers: 1}\n",
     "row 1: measure='best' is not allowed: one of ['last', 'highest', 'average', 'final_test']"),
    ("  - {env: fetch_slide, variant: {buffer: her}, value: 0.3, measure: last, epochs: 0, workers: 1}\n",
     "row 1: epochs=0 is not allowed"),
    ("  - {env: fetch_slide, variant: {buffer: her}, value: 0.3, measure: last, workers: 1}\n",
     "row 1: epochs=None is not allowed: an integer >= 1: a number is quoted with the budget"),
    ("  - {env: fetch_slide, variant: her, value: 0.3, measure: last, epochs: 2, workers: 1}\n",
     "row 1: variant='her' is not allowed"),
    ("  - {env: fetch_slide, variant: {buffer: her}, value: 0.3, measure: last, epochs: 2, workers: 1, "
     "seeds: 0}\n", "row 1: seeds=0 is not allowed"),
    ("  - {env: fetch_slide, variant: {buffer: her}, value: 0.3, measure: last, epochs: 2, workers: 1, "
     "budget: 3}\n", "row 1: budget=3 is not allowed: one of the keys"),
])
def test_a_bad_row_is_refused_naming_file_row_key_and_what_is_allowed(tmp_path, row, needle):
    path = write(tmp_path, "source: a seed\nrows:\n" + GOOD_ROW + row)
    with pytest.raises(ReferenceError) as err:
        load_reference(path)
    assert str(err.value).startswith(f"{path}: ") and needle in str(err.value)


@pytest.mark.parametrize("text", ["rows: []\n", "source: a seed\nrows: []\n", "- a list\n", "source: [unclosed\n"])
def test_a_file_that_is_no_reference_is_refused(tmp_path, text):
    with pytest.raises(ReferenceError):
        load_reference(write(tmp_path, text))


def test_a_report_puts_herlab_beside_the_seed_by_the_seeds_measure(tmp_path):
    """--reference: reference.md holds each of the seed's cells with herlab's runs of it, scored by the seed's
    measure (here final_test from run.json, and highest over training), and the share of the seed's budget."""
    import json

    from analysis.report import main as analysis_main
    from test_analysis import make_run

    sweep = tmp_path / "sweep"
    for seed, rate in enumerate([0.3, 0.5]):
        folder = make_run(sweep, f"her-{seed}", [0.1, 0.9, 0.2, 0.4], buffer="her", seed=seed, env="fetch_slide")
        info = json.loads((folder / "run.json").read_text())
        info["final_test"] = {"episodes": 50, "success_rate": rate, "after_epochs": 4}
        (folder / "run.json").write_text(json.dumps(info))
    make_run(sweep, "per-0", [0.0, 0.2, 0.6, 0.1], buffer="per", env="fetch_slide")
    reference = write(tmp_path, "source: seed 002, Table 1\nrows:\n"
                      "  - {env: fetch_slide, variant: {buffer: her}, value: 0.315, measure: final_test, "
                      "epochs: 200, workers: 1}\n"
                      "  - {env: fetch_slide, variant: {buffer: per}, claim: PER helps, measure: highest, "
                      "epochs: 16, workers: 1, seeds: 3}\n")
    out = tmp_path / "report"
    assert analysis_main([str(sweep), "--out", str(out), "--reference", str(reference), "--bootstrap-reps",
                          "200"]) == 0
    import pandas as pd

    frame = pd.read_csv(out / "reference.csv")
    her, per = frame.iloc[0], frame.iloc[1]
    assert her["mean"] == pytest.approx(0.4) and her.seeds == 2 and her.fraction == pytest.approx(4 / 200)
    assert per["mean"] == pytest.approx(0.6) and per.fraction == pytest.approx(4 / 16)  # highest of per-0
    markdown = (out / "reference.md").read_text()
    assert "| 0.315 |" in markdown and "“PER helps”" in markdown and "| 2% |" in markdown
    readme = (out / "README.md").read_text()
    assert "herlab beside seed 002, Table 1" in readme and f"--reference {reference}" in readme


def test_a_bad_reference_file_stops_the_report_before_anything_is_written(tmp_path, capsys):
    from analysis.report import main as analysis_main
    from test_analysis import make_run

    make_run(tmp_path / "sweep", "her-0", [0.1, 0.2])
    bad = write(tmp_path, "source: a seed\nrows:\n  - {env: fetch_slide, variant: {buffer: her}, value: 42, "
                          "measure: last, epochs: 2, workers: 1}\n")
    with pytest.raises(SystemExit) as err:
        analysis_main([str(tmp_path / "sweep"), "--reference", str(bad)])
    assert err.value.code == 2 and "row 0: value=42 is not allowed" in capsys.readouterr().err
    assert not (tmp_path / "sweep" / "report").exists()
