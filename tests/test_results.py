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
from analysis.tables import results_table

REPO = Path(__file__).resolve().parent.parent
RESULTS = REPO / "results"
PRESETS = sorted(p.parent.name for p in RESULTS.glob("*/runs"))
ALLOWED_SUFFIXES = {".csv", ".yaml", ".json", ".png", ".pdf", ".md", ".tex", ".gif"}
MAX_FILE_BYTES = 2 * 2**20


def test_there_are_committed_presets():
    assert PRESETS, "results/ holds no preset with runs/"


@pytest.mark.parametrize("preset", PRESETS)
def test_results_table_regenerates_from_the_committed_runs(preset):
    """The committed results.csv is what analysis makes of the committed runs today (the IQM intervals come from a
    seeded bootstrap, so they are reproduced exactly too)."""
    run_set = load_runs([RESULTS / preset / "runs"])
    table = long_table(run_set)
    fresh = results_table(table[table.status == "completed"])
    committed = pd.read_csv(RESULTS / preset / "report" / "results.csv")
    fresh = pd.read_csv(pd.io.common.StringIO(fresh.to_csv(index=False)))  # the same round trip through CSV
    assert list(fresh.columns) == list(committed.columns)
    pd.testing.assert_frame_equal(fresh, committed, check_exact=False, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("preset", PRESETS)
def test_every_committed_run_is_in_the_report(preset):
    """Every run folder is in runs.csv with its status: a failed or cut-short run is shown, never dropped."""
    folders = {p.parent.name for p in (RESULTS / preset / "runs").rglob("run.json")}
    reported = pd.read_csv(RESULTS / preset / "report" / "runs.csv")
    assert {Path(f).name for f in reported.folder} == folders
    for name in folders:
        info = json.loads(next((RESULTS / preset / "runs").rglob(f"{name}/run.json")).read_text())
        statuses = set(reported.status[reported.folder.map(lambda f: Path(f).name) == name])
        assert statuses == {info["status"]}
        if info["status"] != "completed":
            summary = (RESULTS / preset / "report" / "summary.md").read_text()
            assert name in summary  # named among the runs left out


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
    assert abs(float(stated.group(1)) - total_mb) < 0.5, f"STATUS.md says {stated.group(1)} MB, results/ is {total_mb:.1f}"
