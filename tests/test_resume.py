"""Resume and failure isolation: SIGKILL a run mid-way and rerun it; skip completed runs; NaN losses fail the run
without stopping the sweep."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import pandas as pd
import pytest
import torch

from herlab.run_folder import RunFolderMismatch
from herlab.trainer import CHECKPOINT, NonFiniteLossError, train

from conftest import REPO, run_cli, typed_cfg

BUDGET = ["budget=tiny", "budget.epochs=8", "budget.cycles=3", "budget.batches_per_cycle=8"]


def start_run(args, cwd):
    env = dict(os.environ, OMP_NUM_THREADS="1")
    return subprocess.Popen([sys.executable, "-m", "herlab", *args, "progress=false"], cwd=cwd, env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def rows(path):
    return len(path.read_text().splitlines()) - 1 if path.exists() else 0


@pytest.mark.parametrize("variant", [["buffer=hgr", "strategy=random"], ["algo=td3", "buffer=per", "noise=ou"]])
def test_sigkilled_run_resumes_to_the_same_metrics(tmp_path, variant):
    args = BUDGET + variant
    killed, clean = tmp_path / "killed", tmp_path / "clean"
    process = start_run(args + [f"hydra.run.dir={killed}"], tmp_path)
    deadline = time.time() + 120
    while rows(killed / "metrics.csv") < 3 and time.time() < deadline and process.poll() is None:
        time.sleep(0.02)
    assert process.poll() is None, "the run ended before it could be killed"
    process.send_signal(signal.SIGKILL)
    process.wait()
    info = json.loads((killed / "run.json").read_text())
    # killed after the third row was written, maybe before run.json and the checkpoint caught up with it
    assert info["status"] == "running" and 2 <= info["epochs_completed"] < 8
    assert (killed / CHECKPOINT).exists()

    resumed = run_cli(args + [f"hydra.run.dir={killed}"], cwd=tmp_path)
    assert resumed.returncode == 0, resumed.stderr[-2000:]
    reference = run_cli(args + [f"hydra.run.dir={clean}"], cwd=tmp_path)
    assert reference.returncode == 0
    got, want = pd.read_csv(killed / "metrics.csv"), pd.read_csv(clean / "metrics.csv")
    assert list(got.epoch) == list(range(8))  # no duplicated, missing or torn row
    pd.testing.assert_frame_equal(got.drop(columns="wall_s"), want.drop(columns="wall_s"))
    info = json.loads((killed / "run.json").read_text())
    assert info["status"] == "completed" and len(info["resumed"]) == 1


def test_a_torn_row_after_the_checkpoint_is_dropped(tmp_path):
    overrides = ["budget=tiny", "budget.epochs=3", "progress=false"]
    train(typed_cfg(overrides), tmp_path / "clean")
    folder = tmp_path / "torn"
    train(typed_cfg(overrides), folder)
    assert torch.load(folder / CHECKPOINT, weights_only=False)["epoch"] == 3
    # As if the process died after its last checkpoint, halfway through writing a row, before run.json said so.
    with open(folder / "metrics.csv", "a") as f:
        f.write("3,550,12,4")
    info = json.loads((folder / "run.json").read_text())
    (folder / "run.json").write_text(json.dumps({**info, "status": "running"}))
    train(typed_cfg(overrides), folder)
    pd.testing.assert_frame_equal(pd.read_csv(folder / "metrics.csv").drop(columns="wall_s"),
                                  pd.read_csv(tmp_path / "clean" / "metrics.csv").drop(columns="wall_s"))
    assert json.loads((folder / "run.json").read_text())["status"] == "completed"


def test_completed_runs_are_skipped_and_other_configs_refused(tmp_path):
    cfg = typed_cfg(["budget=tiny", "progress=false"])
    first = train(cfg, tmp_path)
    before = (tmp_path / "metrics.csv").read_text()
    again = train(typed_cfg(["budget=tiny", "progress=false"]), tmp_path)
    assert again.skipped and again.final_success_rate == first.final_success_rate
    assert (tmp_path / "metrics.csv").read_text() == before
    with pytest.raises(RunFolderMismatch, match="another config"):
        train(typed_cfg(["budget=tiny", "progress=false", "k=2"]), tmp_path)


def test_a_nan_loss_fails_the_run(tmp_path):
    with pytest.raises(NonFiniteLossError, match="is nan|is inf"):
        train(typed_cfg(["budget=tiny", "progress=false", "algo.learning_rate=1e30"]), tmp_path)
    info = json.loads((tmp_path / "run.json").read_text())
    assert info["status"] == "failed" and info["error"]["type"] == "NonFiniteLossError"


def test_a_failed_run_does_not_stop_the_sweep(tmp_path):
    sweep = tmp_path / "sweep"
    result = run_cli(["-m", "budget=tiny", "algo.learning_rate=1e30,0.001", f"hydra.sweep.dir={sweep}"], cwd=tmp_path)
    assert result.returncode != 0
    infos = {p.parent.name: json.loads(p.read_text()) for p in sweep.rglob("run.json")}
    assert len(infos) == 2
    statuses = {name.split(",")[0]: info["status"] for name, info in infos.items()}
    assert sorted(statuses.values()) == ["completed", "failed"]
    assert statuses["algo.learning_rate=0.001"] == "completed"
    assert "1 completed, 1 failed" in result.stdout
    assert "NonFiniteLossError" in result.stderr
