"""Resume and failure isolation: SIGKILL a run mid-way and rerun it; skip completed runs; NaN losses fail the run
without stopping the sweep; extend a finished run to more epochs; restart=true trains from scratch."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import pandas as pd
import pytest
import numpy as np
import torch
import torch as th

from herlab.run_folder import RunFolderMismatch
from herlab.trainer import CHECKPOINT, NonFiniteLossError, Trainer, restore_checkpoint, train

from conftest import REPO, epochs_written, run_cli, typed_cfg

BUDGET = ["budget=tiny", "budget.epochs=8", "budget.cycles=3", "budget.batches_per_cycle=8"]


def start_run(args, cwd):
    env = dict(os.environ, OMP_NUM_THREADS="1")
    return subprocess.Popen([sys.executable, "-m", "herlab", *args, "progress=false"], cwd=cwd, env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


@pytest.mark.parametrize("variant", [["buffer=hgr", "strategy=random"], ["algo=td3", "buffer=per", "noise=ou"]])
def test_sigkilled_run_resumes_to_the_same_metrics(tmp_path, variant):
    args = BUDGET + variant
    killed, clean = tmp_path / "killed", tmp_path / "clean"
    process = start_run(args + [f"hydra.run.dir={killed}"], tmp_path)
    # the uninterrupted reference trains beside it, on the other core
    reference = start_run(args + [f"hydra.run.dir={clean}"], tmp_path)
    deadline = time.time() + 120
    while len(epochs_written(killed / "metrics.csv")) < 3 and time.time() < deadline and process.poll() is None:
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
    assert reference.wait(timeout=300) == 0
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


def test_a_single_run_whose_loss_is_nan_fails_in_one_line(tmp_path):
    result = run_cli(["budget=tiny", "algo.learning_rate=1e30", f"hydra.run.dir={tmp_path / 'run'}"], cwd=tmp_path)
    assert result.returncode == 1
    assert "herlab: run failed: NonFiniteLossError" in result.stderr and "Traceback" not in result.stderr
    assert json.loads((tmp_path / "run" / "run.json").read_text())["status"] == "failed"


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
    assert "restart=failed" in result.stderr
    # restart=failed trains the failed run again from scratch (it fails again, at that learning rate) and skips
    # the completed one
    started = {name: info["started"] for name, info in infos.items()}
    again = run_cli(["-m", "budget=tiny", "algo.learning_rate=1e30,0.001", f"hydra.sweep.dir={sweep}",
                     "restart=failed"], cwd=tmp_path)
    assert again.returncode == 1
    after = {p.parent.name: json.loads(p.read_text()) for p in sweep.rglob("run.json")}
    for name, info in after.items():
        retrained = info["started"] != started[name]
        assert retrained == (infos[name]["status"] == "failed"), name


def test_a_finished_run_is_extended_to_more_epochs(tmp_path):
    folder = tmp_path / "run"
    args = ["budget=tiny", f"hydra.run.dir={folder}"]
    first = run_cli(args, cwd=tmp_path)
    assert first.returncode == 0, first.stderr[-2000:]
    before = (folder / "metrics.csv").read_text().splitlines()
    extended = run_cli(args + ["budget.epochs=3"], cwd=tmp_path)
    assert extended.returncode == 0, extended.stderr[-2000:]
    after = (folder / "metrics.csv").read_text().splitlines()
    assert len(after) == 4 and after[:3] == before  # the header and the first 2 rows unchanged
    info = json.loads((folder / "run.json").read_text())
    assert info["status"] == "completed" and info["epochs"] == 3 and info["epochs_completed"] == 3
    assert [(e["from_epochs"], e["to_epochs"], e["epochs_completed"]) for e in info["extended"]] == [(2, 3, 2)]
    assert "epochs: 3" in (folder / "config.yaml").read_text()
    # with uniform goals and HER nothing depends on the planned epochs: the rows of a run of 3 epochs from the start
    train(typed_cfg(["budget=tiny", "budget.epochs=3", "progress=false"]), tmp_path / "clean")
    pd.testing.assert_frame_equal(pd.read_csv(folder / "metrics.csv").drop(columns="wall_s"),
                                  pd.read_csv(tmp_path / "clean" / "metrics.csv").drop(columns="wall_s"))
    again = run_cli(args + ["budget.epochs=3"], cwd=tmp_path)
    assert again.returncode == 0 and "skipped" in again.stdout
    lowered = run_cli(args + ["budget.epochs=2"], cwd=tmp_path)
    assert lowered.returncode == 1 and "Traceback" not in lowered.stderr
    assert "trained for 3 epochs, more than budget.epochs=2" in lowered.stderr, lowered.stderr
    assert (folder / "metrics.csv").read_text().splitlines() == after
    assert json.loads((folder / "run.json").read_text())["status"] == "completed"
    assert "epochs: 3" in (folder / "config.yaml").read_text()


def test_a_finished_run_is_given_its_final_test_in_its_own_folder(tmp_path):
    # budget.final_test_episodes runs after the last epoch, so a run without one is the same run: a later command
    # with it (and the same or more epochs) continues that run from its checkpoint instead of refusing the folder
    folder = tmp_path / "run"
    args = ["budget=tiny", f"hydra.run.dir={folder}"]
    assert run_cli(args, cwd=tmp_path).returncode == 0
    before = (folder / "metrics.csv").read_text()
    tested = run_cli(args + ["budget.final_test_episodes=4"], cwd=tmp_path)
    assert tested.returncode == 0, tested.stderr[-2000:]
    assert "final policy over 4 test episodes" in tested.stdout
    assert (folder / "metrics.csv").read_text() == before  # no epoch trained again
    info = json.loads((folder / "run.json").read_text())
    assert info["status"] == "completed" and info["epochs_completed"] == 2 and info["final_test"]["episodes"] == 4
    # the same final test as a run that had it from the start
    train(typed_cfg(["budget=tiny", "budget.final_test_episodes=4", "progress=false"]), tmp_path / "clean")
    clean = json.loads((tmp_path / "clean" / "run.json").read_text())
    assert info["final_test"] == clean["final_test"] and info["identity_hash"] == clean["identity_hash"]
    extended = run_cli(args + ["budget.final_test_episodes=4", "budget.epochs=3"], cwd=tmp_path)
    assert extended.returncode == 0, extended.stderr[-2000:]
    info = json.loads((folder / "run.json").read_text())
    assert info["epochs_completed"] == 3 and info["final_test"]["episodes"] == 4


def test_each_resume_records_its_threads_and_device(tmp_path):
    folder = tmp_path / "run"
    args = ["budget=tiny", f"hydra.run.dir={folder}", "device=cpu"]
    assert run_cli(args + ["torch_threads=1"], cwd=tmp_path).returncode == 0
    extended = run_cli(args + ["torch_threads=2", "budget.epochs=3"], cwd=tmp_path)
    assert extended.returncode == 0, extended.stderr[-2000:]
    info = json.loads((folder / "run.json").read_text())
    assert info["torch_threads"] == 1  # what the run started with
    assert [(r["epochs_completed"], r["torch_threads"], r["device"]) for r in info["resumed"]] == [(2, 2, "cpu")]
    # another thread count rounds the gradient steps' sums differently: the user is told the run is no longer exact
    said = extended.stdout + extended.stderr
    assert "continues with torch_threads 1 -> 2" in said and "from epoch 2 on" in said, said[-2000:]
    again = run_cli(args + ["torch_threads=2", "budget.epochs=4"], cwd=tmp_path)
    assert again.returncode == 0 and "continues with" not in again.stdout + again.stderr  # as the last segment


def test_run_json_records_the_machine_of_every_segment_and_a_resume_on_another_cpu_says_so(tmp_path):
    folder = tmp_path / "run"
    args = ["budget=tiny", f"hydra.run.dir={folder}", "device=cpu", "torch_threads=1"]
    assert run_cli(args, cwd=tmp_path).returncode == 0
    info = json.loads((folder / "run.json").read_text())
    assert info["cpu"] and info["cpu_capability"] == th.backends.cpu.get_cpu_capability()
    assert info["precision"] == "float32" and info["matmuls"] == "onednn"  # herlab's CPU layers (herlab.precision)
    assert info["versions"]["numpy"] == np.__version__ and info["versions"]["mujoco"]
    assert info["commit"] is None or len(info["commit"].split("+")[0]) == 40
    info["cpu"] = "Another CPU"  # as if the run had started on another machine
    (folder / "run.json").write_text(json.dumps(info))
    extended = run_cli(args + ["budget.epochs=3"], cwd=tmp_path)
    assert extended.returncode == 0, extended.stderr[-2000:]
    said = extended.stdout + extended.stderr
    assert "continues with cpu Another CPU -> " in said and "from epoch 2 on" in said, said[-2000:]
    (segment,) = json.loads((folder / "run.json").read_text())["resumed"]
    assert segment["cpu"] != "Another CPU" and segment["cpu_capability"] == info["cpu_capability"]


def test_extending_without_a_checkpoint_is_refused(tmp_path):
    train(typed_cfg(["budget=tiny", "progress=false", "checkpoint=false"]), tmp_path / "none")
    with pytest.raises(RunFolderMismatch, match="no checkpoint.pt .it ran with checkpoint=false"):
        train(typed_cfg(["budget=tiny", "progress=false", "budget.epochs=3"]), tmp_path / "none")
    train(typed_cfg(["budget=tiny", "progress=false"]), tmp_path / "some")
    with pytest.raises(RunFolderMismatch, match="which checkpoint=false does not read"):
        train(typed_cfg(["budget=tiny", "progress=false", "budget.epochs=3", "checkpoint=false"]), tmp_path / "some")
    for name in ("none", "some"):
        info = json.loads((tmp_path / name / "run.json").read_text())
        assert info["status"] == "completed" and info["epochs_completed"] == 2 and info["extended"] == []


@pytest.mark.parametrize("buffer", ["per", "hgr"])
def test_an_extended_prioritized_run_keeps_its_beta_schedule(tmp_path, buffer):
    overrides = ["budget=tiny", "progress=false", f"buffer={buffer}"]
    train(typed_cfg(overrides), tmp_path)  # 2 epochs x 2 cycles x 4 batches
    original = 2 * 2 * 4
    train(typed_cfg(overrides + ["budget.epochs=4"]), tmp_path)
    metrics = pd.read_csv(tmp_path / "metrics.csv")
    assert list(metrics.epoch) == list(range(4)) and metrics.critic_loss.notna().all()
    state = torch.load(tmp_path / CHECKPOINT, weights_only=False)
    assert state["total_batches"] == original and state["epoch"] == 4
    # the run's beta reached 1 after its original 16 batches and stays there, instead of re-annealing over 32
    trainer = Trainer(typed_cfg(overrides + ["budget.epochs=4"]))
    try:
        assert trainer.buffer.beta.total_steps == 4 * 2 * 4  # what the new budget alone would give
        restore_checkpoint(trainer, state, tmp_path / CHECKPOINT)
        exponents = [trainer.buffer.beta] + ([trainer.buffer.beta_pair] if buffer == "hgr" else [])
        for exponent in exponents:
            assert exponent.total_steps == original
            assert exponent(trainer.buffer.batches_sampled) == 1.0 and exponent(original + 1) == 1.0
    finally:
        trainer.close()


def test_restart_discards_the_folder_and_trains_from_scratch(tmp_path):
    folder = tmp_path / "run"
    train(typed_cfg(["budget=tiny", "progress=false"]), folder)
    result = train(typed_cfg(["budget=tiny", "progress=false", "k=2", "restart=true"]), folder)
    assert not result.skipped
    train(typed_cfg(["budget=tiny", "progress=false", "k=2"]), tmp_path / "clean")
    pd.testing.assert_frame_equal(pd.read_csv(folder / "metrics.csv").drop(columns="wall_s"),
                                  pd.read_csv(tmp_path / "clean" / "metrics.csv").drop(columns="wall_s"))
    info = json.loads((folder / "run.json").read_text())
    assert info["status"] == "completed" and info["resumed"] == [] and info["extended"] == []
    assert "k: 2" in (folder / "config.yaml").read_text()
    # restart=true never changes results: without it, the rerun of the same config is skipped
    assert train(typed_cfg(["budget=tiny", "progress=false", "k=2"]), folder).skipped
