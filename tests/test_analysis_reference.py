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
