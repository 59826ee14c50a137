"""`python -m herlab` end to end: a single run and a sweep, each run in a folder of its own named with its seed."""

from __future__ import annotations

import json

import pandas as pd
import pytest

from conftest import run_cli


def test_single_run_prints_success_and_folder(tmp_path):
    result = run_cli(["budget=tiny", f"hydra.run.dir={tmp_path}/single"], cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert "final success rate:" in result.stdout
    assert f"run folder: {tmp_path}/single" in result.stdout
    assert (tmp_path / "single" / ".hydra" / "config.yaml").exists()


def test_sweep_writes_one_folder_per_run(tmp_path):
    sweep = tmp_path / "sweep"
    result = run_cli(
        ["-m", "budget=tiny", "buffer=her,per", "strategy=final,future", "seed=0,1", f"hydra.sweep.dir={sweep}"],
        cwd=tmp_path,
        timeout=600,
    )
    assert result.returncode == 0, result.stderr[-3000:]
    runs = sorted(p.parent for p in sweep.rglob("run.json"))
    assert len(runs) == 8 and len({r.name for r in runs}) == 8
    for folder in runs:
        assert folder.name.endswith(("seed=0", "seed=1")) and "buffer=" in folder.name
        info = json.loads((folder / "run.json").read_text())
        assert info["status"] == "completed"
        assert len(pd.read_csv(folder / "metrics.csv")) == 2
        assert (folder / ".hydra" / "config.yaml").exists()


def test_prioritized_sweep_from_the_design_card(tmp_path):
    sweep = tmp_path / "sweep"
    result = run_cli(["-m", "budget=tiny", "buffer=per,hgr", "strategy=final,future", f"hydra.sweep.dir={sweep}"],
                     cwd=tmp_path, timeout=600)
    assert result.returncode == 0, result.stderr[-3000:]
    infos = [json.loads(p.read_text()) for p in sweep.rglob("run.json")]
    assert len(infos) == 4 and all(info["status"] == "completed" for info in infos)


@pytest.mark.parametrize("mode,key", [([], "hydra.run.dir"), (["-m", "seed=0,1"], "hydra.sweep.dir")])
def test_a_folder_that_cannot_be_written_is_one_line_before_anything_starts(tmp_path, mode, key):
    """A read-only file system, or here a file where the run's folder must go: one line, exit 1, no traceback."""
    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder")
    result = run_cli([*mode, "budget=tiny", f"{key}={blocker / 'run'}"], cwd=tmp_path)
    assert result.returncode == 1
    assert f"herlab: cannot write {blocker / 'run'}: {blocker} is not a folder" in result.stderr
    assert "Traceback" not in result.stderr and blocker.read_text() == "not a folder"
