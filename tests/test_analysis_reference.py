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
    # the seed names no worker count: 1 is herlab's inference, and says so wherever it is shown
    assert {r.inferred for r in table.rows} == {("workers",)}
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
    ("  - {env: fetch_slide, variant: {buffer: her}, value: 0.3, measure: last, epochs: 2, workers: 1, "
     "inferred: [k]}\n", "row 1: inferred=['k'] is not allowed: a list of ['epochs', 'workers']"),
    ("  - {env: fetch_slide, variant: {buffer: her}, claim: better, measure: last, epochs: 2, "
     "inferred: [workers]}\n", "row 1: inferred=['workers'] is not allowed"),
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
    assert her.low == pytest.approx(0.3) and her.high == pytest.approx(0.5) and her.seed_against == "inside"
    assert "| inside (0.300–0.500) |" in markdown  # the seed's 0.315 within herlab's two seeds' 0.3 and 0.5
    readme = (out / "README.md").read_text()
    assert "herlab beside seed 002, Table 1" in readme and f"--reference {reference}" in readme
    assert "dotted line: the seed's budget" in readme  # the figure marks it, and its caption says so


@pytest.mark.parametrize("seed_value, scores, expected", [
    (0.315, [0.3, 0.5, 0.4], "inside"),
    (0.3, [0.3, 0.5], "inside"),  # the ends belong to the range
    (0.5, [0.3, 0.5], "inside"),
    (0.299, [0.3, 0.5], "below"),
    (0.776, [0.52, 0.58, 0.66], "above"),
    (0.315, [0.58], None),  # one seed spans no range
    (0.315, [], None),
    (None, [0.3, 0.5], None),  # a claim has no number to place
    (float("nan"), [0.3, 0.5], None),
])
def test_the_seeds_value_is_placed_against_the_range_of_herlabs_seeds(seed_value, scores, expected):
    import numpy as np

    from analysis.tables import seed_against_range

    assert seed_against_range(seed_value, np.array(scores, dtype=float)) == expected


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


def test_a_paraphrase_is_shown_as_a_reading_and_only_beside_a_claim(tmp_path):
    path = write(tmp_path, "source: a paper a seed cites\nrows:\n" + GOOD_ROW +
                 "  - {env: fetch_slide, variant: {buffer: per}, claim: k = 4 best, paraphrase: true, measure: last}\n")
    assert [r.paraphrase for r in load_reference(path).rows] == [False, True]
    bad = write(tmp_path, "source: a seed\nrows:\n  - {env: fetch_slide, variant: {buffer: her}, value: 0.3, "
                          "paraphrase: true, measure: last, epochs: 2, workers: 1}\n")
    with pytest.raises(ReferenceError, match="row 0: paraphrase=True is not allowed: true or false, and only beside"):
        load_reference(bad)


def reference_report_inputs(tmp_path):
    """Two HER runs of 4 epochs x 1000 env steps (no final test) and a PER run; a reference with a number at 16
    epochs x 1 worker, a paraphrased claim at 8 epochs, and a claim without a budget."""
    from analysis.runs import load_runs, long_table
    from test_analysis import make_run

    sweep = tmp_path / "sweep"
    for seed in (0, 1):
        make_run(sweep, f"her-{seed}", [0.1, 0.2, 0.3, 0.4], buffer="her", seed=seed, env="fetch_slide")
    make_run(sweep, "per-0", [0.0, 0.2, 0.6, 0.1], buffer="per", env="fetch_slide")
    reference = load_reference(write(tmp_path, "source: a seed\nrows:\n"
                                     "  - {env: fetch_slide, variant: {buffer: her}, value: 0.315, "
                                     "measure: final_test, epochs: 16, workers: 1, inferred: [workers]}\n"
                                     "  - {env: fetch_slide, variant: {buffer: per}, claim: PER helps, "
                                     "paraphrase: true, measure: highest, epochs: 8, workers: 1}\n"
                                     "  - {env: fetch_slide, variant: {buffer: uniform}, claim: fails, "
                                     "measure: last}\n"))
    run_set = load_runs([sweep])
    table = long_table(run_set)
    return table, {str(r.folder): r.config for r in run_set.included}, reference


def test_the_seeds_budget_is_placed_on_the_figures_axis_from_herlabs_share_of_it(tmp_path):
    """4 of the seed's 16 epochs: its budget lies at 4 x herlab's 4000 env steps (epoch 15 on the epoch axis);
    a claim is marked by its budget alone; a row without a budget, or that herlab did not run, is not marked."""
    from analysis.tables import reference_marks, reference_table

    table, configs, reference = reference_report_inputs(tmp_path)
    frame = reference_table(table, configs, reference)
    marks = reference_marks(table, configs, reference, frame, "env_steps")
    assert [(m["x"], m["value"]) for m in marks] == [(16000.0, 0.315), (8000.0, None)]
    assert marks[0]["variants"] == list(dict.fromkeys(table[table.folder.str.contains("her-")].variant))
    assert [m["x"] for m in reference_marks(table, configs, reference, frame, "epoch")] == [15.0, 7.0]


def test_the_reference_table_says_why_a_cell_has_no_herlab_number(tmp_path):
    import dataclasses

    from analysis.tables import reference_display, reference_table

    table, configs, reference = reference_report_inputs(tmp_path)
    shown = reference_display(reference_table(table, configs, reference), {}, {})
    assert list(shown["herlab, mean ± sample std"]) == ["— (not in its 2 runs)", "0.600 (n = 1)",
                                                        "— (not run)"]
    assert list(shown["seed's value"]) == ["0.315", "(reading) PER helps", "“fails”"]
    assert list(shown["of the seed's budget"]) == ["25%", "50%", "—"]
    assert list(shown["seed's budget"]) == ["16 epochs × 1 worker (herlab's inference)", "8 epochs × 1 worker", "—"]
    # no herlab score for the number's cell, and the others are claims: nothing to place against a range
    assert list(shown["seed's value against herlab's seeds (their range)"]) == ["—", "—", "—"]
    claims_only = reference_display(reference_table(table, configs, dataclasses.replace(
        reference, rows=reference.rows[1:])), {}, {})
    assert "seed's value against herlab's seeds (their range)" not in claims_only.columns


def test_a_budget_far_beyond_the_axis_is_named_and_its_star_sits_on_the_right_edge(tmp_path):
    """The seed's 16 epochs are 4 times herlab's axis: drawn to scale they would squash the curves, so the panel
    keeps herlab's range, names the budget in its corner and puts the seed's star on the right edge; a budget
    within BEYOND of the axis is a dotted line at its place."""
    import matplotlib.pyplot as plt

    from analysis.figures import _draw_marks

    styles = {"her": {"color": "C0"}}
    fig, ax = plt.subplots()
    ax.plot([1000, 4000], [0.1, 0.4])
    right = ax.get_xlim()[1]
    assert _draw_marks(ax, [{"env": "e", "variants": ["her"], "x": 16000.0, "value": 0.315}], styles, "env_steps")
    assert ax.get_xlim()[1] == right
    assert [t.get_text() for t in ax.texts] == ["seed's budget → 16k env steps"]
    star = ax.lines[-1]
    assert star.get_marker() == "*" and list(star.get_xdata()) == [right] and list(star.get_ydata()) == [0.315]
    fig2, ax2 = plt.subplots()
    ax2.plot([1000, 4000], [0.1, 0.4])
    assert _draw_marks(ax2, [{"env": "e", "variants": ["her"], "x": 5000.0, "value": None}], styles, "env_steps")
    assert not ax2.texts and [list(line.get_xdata()) for line in ax2.lines[1:]] == [[5000.0, 5000.0]]
    assert not _draw_marks(ax2, [], styles, "env_steps")
    plt.close(fig)
    plt.close(fig2)


def test_stars_of_nearly_one_value_at_one_budget_are_drawn_side_by_side_inside_the_axes():
    """Table 1's PickAndPlace cells (0.776 and 0.778) would be one star: the second is moved 9 points aside,
    towards the inside of the axes (leftwards in the right half, where a budget that ends the curves sits, so the
    frame cuts none), a star of a clearly different value is not moved."""
    import matplotlib.pyplot as plt
    import numpy as np

    from analysis.figures import _draw_marks

    fig, ax = plt.subplots()
    ax.plot([1000, 4000], [0.1, 0.4])
    styles = {"her": {"color": "C0"}, "per": {"color": "C1"}, "other": {"color": "C2"}}
    _draw_marks(ax, [{"env": "e", "variants": ["her"], "x": 3000.0, "value": 0.776},
                     {"env": "e", "variants": ["per"], "x": 3000.0, "value": 0.778},
                     {"env": "e", "variants": ["other"], "x": 3000.0, "value": 0.2}], styles, "env_steps")
    stars = {line.get_color(): line for line in ax.lines if line.get_marker() == "*"}

    def shift_in_points(star):
        point = (star.get_xdata()[0], star.get_ydata()[0])
        return (star.get_transform().transform(point) - ax.transData.transform(point)) * 72 / fig.dpi

    assert np.allclose(shift_in_points(stars["C0"]), 0) and np.allclose(shift_in_points(stars["C2"]), 0)
    assert np.allclose(shift_in_points(stars["C1"]), (-9, 0))
    # in the left half the second star moves right; at the end of the curves, and on the right edge for a budget
    # beyond the axis, every star is whole inside the frame
    fig2, ax2 = plt.subplots()
    ax2.plot([1000, 4000], [0.1, 0.4])
    _draw_marks(ax2, [{"env": "e", "variants": ["her"], "x": 1500.0, "value": 0.5},
                      {"env": "e", "variants": ["per"], "x": 1500.0, "value": 0.51}], styles, "env_steps")
    left_stars = {line.get_color(): line for line in ax2.lines if line.get_marker() == "*"}
    assert np.allclose(shift_in_points(left_stars["C1"]), (9, 0))
    for marks in ([{"env": "e", "variants": ["her"], "x": 4000.0, "value": 0.776},
                   {"env": "e", "variants": ["per"], "x": 4000.0, "value": 0.778}],
                  [{"env": "e", "variants": ["her"], "x": 40000.0, "value": 0.3},
                   {"env": "e", "variants": ["per"], "x": 40000.0, "value": 0.31}]):
        fig3, ax3 = plt.subplots()
        ax3.plot([1000, 4000], [0.1, 0.4])
        _draw_marks(ax3, marks, styles, "env_steps")
        fig3.canvas.draw()
        box = ax3.get_window_extent()
        radius = 13 / 2 * fig3.dpi / 72  # the star's half size in pixels
        for star in (line for line in ax3.lines if line.get_marker() == "*"):
            cx, cy = star.get_transform().transform((star.get_xdata()[0], star.get_ydata()[0]))
            assert box.x0 + radius <= cx <= box.x1 - radius + 1e-6, (marks[0]["x"], cx, box)
        plt.close(fig3)
    plt.close(fig)
    plt.close(fig2)
