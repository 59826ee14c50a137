"""The results summary: each number read from a committed report's CSV, a bad field refused before writing."""

from __future__ import annotations

from pathlib import Path

import pytest

from analysis.summary import SummaryError, fill, main, readme_with_summary, summary_table

REPO = Path(__file__).resolve().parent.parent


def reports(tmp_path: Path) -> Path:
    (tmp_path / "her" / "report").mkdir(parents=True)
    (tmp_path / "her" / "report" / "results.csv").write_text(
        "env,variant,mean,seeds\nfetch_push,buffer=her,0.9876,3\nfetch_push,buffer=uniform,0.0612,3\n")
    return tmp_path


def test_fields_are_filled_from_the_one_matching_row(tmp_path):
    root = reports(tmp_path)
    text = "HER {her/report/results.csv|env=fetch_push|variant=buffer=her|mean}, alone " \
           "{her/report/results.csv|variant=buffer=uniform|mean:.3f} ({her/report/results.csv|variant=buffer=her|seeds:d} seeds)"
    assert fill(text, root) == "HER 0.99, alone 0.061 (3 seeds)"


@pytest.mark.parametrize("field,needle", [
    ("{her/report/nothing.csv|env=fetch_push|mean}", "no file"),
    ("{her/report/results.csv|env=fetch_push|mean}", "2 rows of"),
    ("{her/report/results.csv|env=fetch_slide|mean}", "0 rows of"),
    ("{her/report/results.csv|variant=buffer=her|median}", "no column 'median'"),
    ("{her/report/results.csv|budget=3|variant=buffer=her|mean}", "'budget=3' is not COLUMN=VALUE"),
])
def test_a_field_that_names_no_single_number_is_refused(tmp_path, field, needle):
    with pytest.raises(SummaryError) as err:
        fill(field, reports(tmp_path))
    assert needle in str(err.value) and field in str(err.value)


def test_the_table_goes_into_the_readme_with_its_links_rebased(tmp_path, capsys):
    root = reports(tmp_path / "results")
    summary = root / "summary.yaml"
    summary.write_text("columns: [experiment, finding, verdict]\nrows:\n"
                       "  - {experiment: '[HER vs DDPG](her/README.md)', "
                       "finding: 'HER {her/report/results.csv|variant=buffer=her|mean}', verdict: agrees}\n")
    assert summary_table(summary) == ("| experiment | finding | verdict |\n| --- | --- | --- |\n"
                                      "| [HER vs DDPG](her/README.md) | HER 0.99 | agrees |\n")
    readme = tmp_path / "README.md"
    readme.write_text("# x\n\n<!-- summary: results/summary.yaml -->\nold table\n<!-- /summary -->\n\nafter\n")
    assert main([str(summary), "--readme", str(readme)]) == 0
    assert readme.read_text() == ("# x\n\n<!-- summary: results/summary.yaml -->\n| experiment | finding | verdict |\n"
                                  "| --- | --- | --- |\n| [HER vs DDPG](results/her/README.md) | HER 0.99 | agrees |\n"
                                  "<!-- /summary -->\n\nafter\n")
    bad = root / "bad.yaml"
    bad.write_text("columns: [experiment, verdict]\nrows:\n  - {experiment: k, verdict: maybe}\n")
    before = readme.read_text()
    assert main([str(bad), "--readme", str(readme)]) == 2
    assert "verdict='maybe' is not allowed" in capsys.readouterr().err and readme.read_text() == before
    readme.write_text("no markers\n")
    with pytest.raises(SummaryError, match="no lines"):
        readme_with_summary(readme, summary)


def test_the_readmes_summary_is_what_its_file_and_the_reports_give_today():
    """The README's results summary regenerates from results/summary.yaml and the committed reports: a number in it
    that a report no longer holds fails here."""
    readme = REPO / "README.md"
    assert readme.read_text() == readme_with_summary(readme, REPO / "results" / "summary.yaml")
