"""Faults of a run folder herlab explains in one line: a damaged checkpoint, one of another run, metrics rows lost,
a folder in use by another process, a rerun of another config (which must not take over the folder's config)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time

import pandas as pd
import pytest

from analysis.runs import find_run_folders, read_run
from herlab.run_folder import RunFolder, RunFolderBusy, RunFolderCorrupt
from herlab.trainer import CHECKPOINT, train

from conftest import epochs_written, run_cli, typed_cfg

TINY = ["budget=tiny", "progress=false"]


def interrupted_run(folder, overrides=TINY):
    """A finished tiny run made to look interrupted after its last checkpoint, so a rerun continues it."""
    train(typed_cfg(overrides), folder)
    info = json.loads((folder / "run.json").read_text())
    (folder / "run.json").write_text(json.dumps({**info, "status": "running"}))


def truncate_checkpoint(folder, tmp_path):
    data = (folder / CHECKPOINT).read_bytes()
    (folder / CHECKPOINT).write_bytes(data[: len(data) // 2])


def garbage_checkpoint(folder, tmp_path):
    (folder / CHECKPOINT).write_bytes(b"not a checkpoint at all")


def checkpoint_of_another_seed(folder, tmp_path):
    other = tmp_path / "other-seed"
    train(typed_cfg(TINY + ["seed=1"]), other)
    (folder / CHECKPOINT).write_bytes((other / CHECKPOINT).read_bytes())


def metrics_missing(folder, tmp_path):
    (folder / "metrics.csv").unlink()


def metrics_short(folder, tmp_path):
    lines = (folder / "metrics.csv").read_text().splitlines(keepends=True)
    (folder / "metrics.csv").write_text("".join(lines[:2]))  # the header and 1 of the checkpoint's 2 rows


FAULTS = {
    "truncated checkpoint": (truncate_checkpoint, "checkpoint.pt is corrupt or truncated"),
    "garbage checkpoint": (garbage_checkpoint, "checkpoint.pt is corrupt or truncated"),
    "checkpoint of another seed": (checkpoint_of_another_seed, "checkpoint.pt belongs to a run of another config"),
    "metrics missing": (metrics_missing, "metrics.csv is missing"),
    "metrics short": (metrics_short, "metrics.csv has 1 complete rows, fewer than the 2 epochs"),
}


@pytest.mark.parametrize("fault", sorted(FAULTS))
def test_a_damaged_run_folder_fails_the_run_with_a_one_line_reason(tmp_path, fault):
    damage, message = FAULTS[fault]
    folder = tmp_path / "run"
    interrupted_run(folder)
    damage(folder, tmp_path)
    with pytest.raises(RunFolderCorrupt, match=message) as caught:
        train(typed_cfg(TINY), folder)
    text = str(caught.value)
    assert "\n" not in text and "rerun with restart=failed" in text
    info = json.loads((folder / "run.json").read_text())
    assert info["status"] == "failed" and info["error"]["type"] == "RunFolderCorrupt"
    assert info["error"]["message"] == text
    # what the message says to type trains the run from scratch, to the rows of a clean run
    train(typed_cfg(TINY + ["restart=failed"]), folder)
    train(typed_cfg(TINY), tmp_path / "clean")
    pd.testing.assert_frame_equal(pd.read_csv(folder / "metrics.csv").drop(columns="wall_s"),
                                  pd.read_csv(tmp_path / "clean" / "metrics.csv").drop(columns="wall_s"))
    assert json.loads((folder / "run.json").read_text())["status"] == "completed"


def test_an_unreadable_run_json_is_retrained_by_restart_failed(tmp_path):
    folder = tmp_path / "run"
    interrupted_run(folder)
    (folder / "run.json").write_text('{"status": "runn')
    with pytest.raises(RunFolderCorrupt, match="run.json is not valid JSON") as caught:
        train(typed_cfg(TINY), folder)
    assert "restart=failed" in str(caught.value)
    train(typed_cfg(TINY + ["restart=failed"]), folder)  # what it says to type
    assert json.loads((folder / "run.json").read_text())["status"] == "completed"


def test_a_completed_run_whose_extension_cannot_continue_stays_completed_and_says_restart_true(tmp_path):
    """restart=failed discards only failed runs, so a completed run's refused extension must not point to it."""
    folder = tmp_path / "run"
    train(typed_cfg(TINY), folder)
    truncate_checkpoint(folder, tmp_path)
    epochs = typed_cfg(TINY).budget.epochs
    with pytest.raises(RunFolderCorrupt, match="checkpoint.pt is corrupt or truncated") as caught:
        train(typed_cfg(TINY + [f"budget.epochs={epochs + 1}"]), folder)
    text = str(caught.value)
    assert "restart=true" in text and "restart=failed" not in text and "stays completed" in text
    assert json.loads((folder / "run.json").read_text())["status"] == "completed"
    train(typed_cfg(TINY + [f"budget.epochs={epochs + 1}", "restart=true"]), folder)
    assert json.loads((folder / "run.json").read_text())["epochs_completed"] == epochs + 1


@pytest.mark.parametrize("fault", ["truncated checkpoint", "checkpoint of another seed"])
def test_the_cli_reports_a_damaged_run_folder_in_one_line_without_a_traceback(tmp_path, fault):
    damage, message = FAULTS[fault]
    folder = tmp_path / "run"
    interrupted_run(folder)
    damage(folder, tmp_path)
    result = run_cli(TINY + [f"hydra.run.dir={folder}"], cwd=tmp_path)
    assert result.returncode == 1
    assert "Traceback" not in result.stderr
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("herlab: ") and message in lines[0], result.stderr
    assert str(folder / CHECKPOINT) in lines[0] and "restart=failed" in lines[0]
    assert json.loads((folder / "run.json").read_text())["status"] == "failed"


def test_a_locked_folder_is_refused(tmp_path):
    folder = RunFolder(tmp_path / "run")
    with folder.locked():
        with pytest.raises(RunFolderBusy, match=f"in use by herlab pid {os.getpid()}"):
            train(typed_cfg(TINY), folder.path)
    assert not (folder.path / "run.json").exists()
    train(typed_cfg(TINY), folder.path)  # the lock went with the block
    assert json.loads((folder.path / "run.json").read_text())["status"] == "completed"


def test_a_second_process_on_a_running_folder_is_refused_at_once(tmp_path):
    folder = tmp_path / "run"
    metrics = folder / "metrics.csv"
    # more epochs than the test waits for: the first run is still training whenever the second starts
    args = ["budget=tiny", "budget.epochs=100000", "progress=false", f"hydra.run.dir={folder}"]
    first = subprocess.Popen([sys.executable, "-m", "herlab", *args], cwd=tmp_path,
                             env=dict(os.environ, OMP_NUM_THREADS="1"),
                             stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.time() + 120
        while time.time() < deadline and first.poll() is None and not epochs_written(metrics):
            time.sleep(0.05)
        assert first.poll() is None and epochs_written(metrics), first.stderr.read()[-2000:]
        started = time.time()
        second = run_cli(args, cwd=tmp_path)
        assert second.returncode == 1
        assert time.time() - started < 60
        assert f"in use by herlab pid {first.pid}" in second.stderr and "run.lock" in second.stderr, second.stderr
        assert "Traceback" not in second.stderr
        # the first run goes on training undisturbed: more rows, in order, and the folder still its own
        seen = len(epochs_written(metrics))
        while time.time() < deadline + 60 and first.poll() is None and len(epochs_written(metrics)) <= seen + 1:
            time.sleep(0.05)
        assert first.poll() is None, first.stderr.read()[-2000:]
    finally:
        first.kill()
        first.wait()
    epochs = epochs_written(metrics)
    assert len(epochs) > seen + 1 and epochs == list(range(len(epochs)))
    info = json.loads((folder / "run.json").read_text())
    assert info["status"] == "running" and info["epochs"] == 100000


def test_a_refused_rerun_leaves_the_runs_config(tmp_path):
    folder = tmp_path / "run"
    first = run_cli(TINY + [f"hydra.run.dir={folder}"], cwd=tmp_path)
    assert first.returncode == 0, first.stderr[-2000:]
    refused = run_cli(TINY + ["k=2", f"hydra.run.dir={folder}"], cwd=tmp_path)
    assert refused.returncode == 1
    assert "holds a run of another config (differs in k: 4 -> 2)" in refused.stderr, refused.stderr
    assert "Traceback" not in refused.stderr
    # Hydra rewrote its .hydra/config.yaml for the refused command; herlab's copy and the analysis keep the run's
    assert "k: 2" in (folder / ".hydra" / "config.yaml").read_text()
    assert find_run_folders([tmp_path]) == [folder]
    run = read_run(folder)
    assert run.config["k"] == 4 and run.status == "completed"


def test_analysis_falls_back_to_hydras_config(tmp_path):
    folder = tmp_path / "run"
    train(typed_cfg(TINY), folder)
    assert read_run(folder).config["k"] == 4
    (folder / ".hydra").mkdir()
    (folder / "config.yaml").rename(folder / ".hydra" / "config.yaml")  # a run from before herlab wrote its copy
    assert find_run_folders([tmp_path]) == [folder]
    assert read_run(folder).config["k"] == 4 and read_run(folder).status == "completed"
