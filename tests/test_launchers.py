"""Launchers: the basic one (a run alone gets all cores for its updates), joblib (torch threads = cores / jobs) and
submitit (through submitit_local, 1 thread a job)."""

from __future__ import annotations

import json
import os

import pytest

from conftest import run_cli

CORES = len(os.sched_getaffinity(0))


@pytest.mark.parametrize("n_jobs", [1, 2])
def test_joblib_shares_the_cores_among_jobs(tmp_path, n_jobs):
    sweep = tmp_path / "sweep"
    result = run_cli(["-m", "budget=tiny", "buffer=uniform,her", "hydra/launcher=joblib",
                      f"hydra.launcher.n_jobs={n_jobs}", f"hydra.sweep.dir={sweep}"], cwd=tmp_path)
    assert result.returncode == 0, result.stderr[-3000:]
    infos = [json.loads(p.read_text()) for p in sweep.rglob("run.json")]
    assert len(infos) == 2 and all(i["status"] == "completed" for i in infos)
    assert {i["torch_threads"] for i in infos} == {max(1, CORES // n_jobs)}


def test_basic_launcher_gives_each_run_all_cores_and_explicit_threads_win(tmp_path):
    # torch_threads never changes results, so it is not in folder names: one folder per job here
    result = run_cli(["-m", "budget=tiny", "torch_threads=null,1,3", f"hydra.sweep.dir={tmp_path}/s",
                      "hydra.sweep.subdir=job${hydra.job.num}"], cwd=tmp_path)
    assert result.returncode == 0, result.stderr[-3000:]
    threads = sorted(json.loads(p.read_text())["torch_threads"] for p in (tmp_path / "s").rglob("run.json"))
    assert threads == sorted([CORES, 1, 3])
    single = run_cli(["budget=tiny", f"hydra.run.dir={tmp_path}/one"], cwd=tmp_path)
    assert single.returncode == 0, single.stderr[-3000:]
    assert json.loads((tmp_path / "one" / "run.json").read_text())["torch_threads"] == CORES


def test_submitit_local(tmp_path):
    sweep = tmp_path / "sweep"
    result = run_cli(["-m", "budget=tiny", "buffer=her,hgr", "hydra/launcher=submitit_local",
                      f"hydra.sweep.dir={sweep}"], cwd=tmp_path, timeout=600)
    assert result.returncode == 0, result.stderr[-3000:]
    infos = [json.loads(p.read_text()) for p in sweep.rglob("run.json")]
    assert len(infos) == 2 and all(i["status"] == "completed" for i in infos)
    assert {i["torch_threads"] for i in infos} == {1}  # submitit may start every job at once
