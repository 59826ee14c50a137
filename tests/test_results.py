"""The committed campaign (results/): its tables come from its run folders, it stays small, and no run is dropped.

Each ``results/<preset>/`` holds ``runs/`` (run folders without checkpoints) and ``report/`` (what
``python -m analysis`` made of them). These tests read what is committed; they train nothing.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pandas as pd
import pytest

from analysis.runs import load_runs, long_table
from analysis.stats import Final
from analysis.tables import results_table

REPO = Path(__file__).resolve().parent.parent
RESULTS = REPO / "results"
# results/<preset>/ and the checks kept inside one (results/precision_check/registered/): every folder with runs/
PRESETS = sorted(str(p.parent.relative_to(RESULTS)) for p in RESULTS.glob("**/runs")
                 if "runs" not in p.parent.relative_to(RESULTS).parts)
ALLOWED_SUFFIXES = {".csv", ".yaml", ".json", ".png", ".pdf", ".md", ".tex", ".gif"}
MAX_FILE_BYTES = 2 * 2**20


def test_there_are_committed_presets():
    assert PRESETS, "results/ holds no preset with runs/"


def report_measure(preset: str) -> Final:
    """How the committed report scored its runs: the --measure and --last of the command its summary.md records."""
    command = re.search(r"^Command: `([^`]*)`", (RESULTS / preset / "report" / "summary.md").read_text(), re.M)
    assert command, f"{preset}'s summary.md records no command"
    measure = re.search(r"--measure (\S+)", command.group(1))
    last = re.search(r"--last (\d+)", command.group(1))
    return Final(measure.group(1) if measure else "last", int(last.group(1)) if last else None)


@pytest.mark.parametrize("preset", PRESETS)
def test_results_table_regenerates_from_the_committed_runs(preset):
    """The committed results.csv is what analysis makes of the committed runs today, by the measure its recorded
    command names (the IQM intervals come from a seeded bootstrap, so they are reproduced exactly too)."""
    run_set = load_runs([RESULTS / preset / "runs"])
    table = long_table(run_set)
    fresh = results_table(table[table.status == "completed"], report_measure(preset))
    committed = pd.read_csv(RESULTS / preset / "report" / "results.csv")
    fresh = pd.read_csv(pd.io.common.StringIO(fresh.to_csv(index=False)))  # the same round trip through CSV
    assert list(fresh.columns) == list(committed.columns)
    pd.testing.assert_frame_equal(fresh, committed, check_exact=False, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("preset", PRESETS)
def test_every_committed_run_is_in_the_report(preset):
    """A completed run is in runs.csv; a failed or cut-short one is named in summary.md with its status (in runs.csv
    too where it wrote rows): shown as such, never dropped."""
    runs = RESULTS / preset / "runs"
    reported = pd.read_csv(RESULTS / preset / "report" / "runs.csv")
    in_table = reported.folder.map(lambda f: Path(f).name)
    summary_lines = (RESULTS / preset / "report" / "summary.md").read_text().splitlines()
    infos = {p.parent.name: json.loads(p.read_text()) for p in runs.rglob("run.json")}
    assert infos
    for name, info in infos.items():
        if info["status"] == "completed":
            assert set(reported.status[in_table == name]) == {"completed"}, name
        else:
            named = [line for line in summary_lines if name in line]
            assert named and info["status"] in named[0], f"{name} ({info['status']}) is not named in summary.md"
    assert set(in_table) <= set(infos)  # and nothing is reported that is not committed


def test_results_stay_small_and_plain():
    files = [p for p in RESULTS.rglob("*") if p.is_file()]
    assert files
    for path in files:
        assert path.suffix in ALLOWED_SUFFIXES, f"{path} is not CSV, YAML, JSON, PNG, PDF, GIF, Markdown or LaTeX"
        assert path.stat().st_size <= MAX_FILE_BYTES, f"{path} is over 2 MB"
        assert path.name not in ("checkpoint.pt", "run.lock")
    total_mb = sum(p.stat().st_size for p in files) / 2**20
    stated = re.search(r"total size[^0-9]*([0-9.]+) MB", (RESULTS / "STATUS.md").read_text(), re.IGNORECASE)
    assert stated, "results/STATUS.md states no total size"
    says = float(stated.group(1))
    assert abs(says - total_mb) < 0.5, f"STATUS.md says {says} MB, results/ is {total_mb:.1f} MB"


COMMITTED_RUNS = sorted(p.parent for p in RESULTS.glob("**/run.json"))


@pytest.mark.parametrize("run_dir", COMMITTED_RUNS, ids=lambda p: str(p.relative_to(RESULTS))[:80])
def test_committed_runs_keep_their_hash_under_todays_schema(run_dir):
    """Keys added to the schema after a run was made (herlab.config.ADDED_KEYS) leave its hash as it was, so its
    folder still resumes, extends or is skipped: the hash of its config.yaml read back today is run.json's."""
    import yaml

    from herlab.config import from_saved
    from herlab.run_folder import config_hash

    saved = yaml.safe_load((run_dir / "config.yaml").read_text())
    digest = config_hash(from_saved(saved))
    if "random_goal" in saved["env"]:
        # saved before env.fixed_goal replaced env.random_goal (a rename, not an added key): read back with the
        # same meaning, but hashed under the new name, so such a run can be read and analysed, not continued
        assert saved["env"]["name"] == "bit_flip"
        return
    assert digest == json.loads((run_dir / "run.json").read_text())["config_hash"]


def test_runs_of_one_config_agree_on_the_epochs_both_have():
    """An arm two presets share (strategies' `future` is her_vs_ddpg's Push her arm, ...) is committed in both
    folders as a copy of one run, and a run trained on further (bitflip_probe) starts as its shorter twin did:
    wherever two committed runs have the same identity hash (the config but for budget.epochs), their metrics agree
    on the epochs both have. Runs of one config repeat digit for digit only at one thread count and device (they
    round the gradient steps' sums), so those are part of what must match."""
    by_identity = {}
    for run_dir in COMMITTED_RUNS:
        info = json.loads((run_dir / "run.json").read_text())
        segments = [(info.get("torch_threads"), info.get("device"))] + [
            (r.get("torch_threads"), r.get("device")) for r in info.get("resumed", [])]
        by_identity.setdefault((info["identity_hash"], frozenset(segments)), []).append(run_dir)
    shared = {digest: dirs for digest, dirs in by_identity.items() if len(dirs) > 1}
    assert shared  # the copies above are committed, so this test compares something
    for dirs in shared.values():
        first = pd.read_csv(dirs[0] / "metrics.csv").drop(columns="wall_s")
        for other in dirs[1:]:
            again = pd.read_csv(other / "metrics.csv").drop(columns="wall_s")
            common = min(len(first), len(again))
            pd.testing.assert_frame_equal(first.head(common), again.head(common),
                                          obj=f"{dirs[0].relative_to(RESULTS)} vs {other.relative_to(RESULTS)}")


def readme_results_section() -> str:
    text = (REPO / "README.md").read_text()
    start = text.index("\n## Results\n")
    end = text.find("\n## ", start + 1)
    return text[start:end if end > 0 else None]


def markdown_tables(text: str):
    """Each run of consecutive lines starting with "|", as a list of lines."""
    tables, current = [], []
    for line in text.splitlines() + [""]:
        if line.startswith("|"):
            current.append(line)
        elif current:
            tables.append(current)
            current = []
    return tables


def test_readme_results_show_only_what_analysis_wrote():
    """Every table in the README's Results is a committed report's table, verbatim (final_success.md,
    final_vs_KEY.md, ...), and every figure there is a committed report's figure: none is typed by hand."""
    section = readme_results_section()
    # the summary table between its markers is analysis.summary's, checked by tests/test_analysis_summary.py
    begin, end = section.index("<!-- summary: "), section.index("<!-- /summary -->")
    assert markdown_tables(section[begin:end]), "the README's Results has no summary table"
    section = section[:begin] + section[end:]
    tables = markdown_tables(section)
    figures = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", section)
    assert figures
    reports = {path: path.read_text().splitlines() for path in RESULTS.glob("**/report/*.md")}
    for table in tables:
        found = [path for path, lines in reports.items()
                 if any(lines[i:i + len(table)] == table for i in range(len(lines) - len(table) + 1))]
        assert found, "a README Results table that no committed report wrote:\n" + "\n".join(table)
    for figure in figures:
        path = REPO / figure
        assert path.parent.name == "report" and RESULTS in path.parents and path.is_file(), figure
