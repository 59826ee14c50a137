"""The trainer and its run folder: columns, run.json, determinism, seeding, failures."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from herlab.config import Seeding
from herlab.run_folder import METRICS_COLUMNS
from herlab.env import make_task
from herlab.trainer import derive_seeds, env_seeds, make_vector_env, train

from conftest import run_cli, typed_cfg

TINY = ["budget=tiny", "progress=false"]


def run(tmp_path, name, overrides):
    folder = tmp_path / name
    train(typed_cfg(TINY + overrides), folder)
    return pd.read_csv(folder / "metrics.csv"), json.loads((folder / "run.json").read_text())


def test_run_folder_holds_metrics_and_run_json(tmp_path):
    metrics, info = run(tmp_path, "a", [])
    assert tuple(metrics.columns) == METRICS_COLUMNS
    assert len(metrics) == 2
    assert info["status"] == "completed" and info["epochs_completed"] == 2
    assert info["final_success_rate"] == metrics.success_rate.iloc[-1]
    assert set(info["versions"]) >= {"herlab", "torch", "stable-baselines3", "gymnasium", "gymnasium-robotics",
                                     "mujoco"}
    assert all(info["versions"].values())


def test_the_final_policy_is_tested_on_final_test_episodes(tmp_path):
    """budget.final_test_episodes (seed 002's Table 1: 50): the final policy's test, in run.json."""
    metrics, info = run(tmp_path, "a", ["budget.final_test_episodes=5"])
    final = info["final_test"]
    assert final["episodes"] == 5 and final["after_epochs"] == 2
    assert final["success_rate"] in {n / 5 for n in range(6)}
    assert "final_test" not in run(tmp_path, "b", [])[1]


@pytest.mark.parametrize("overrides", [[], ["algo=td3", "noise=ou", "strategy=random"],
                                       ["algo=dqn", "env=bit_flip", "noise=none", "strategy=episode"]])
def test_same_config_and_seed_give_identical_metrics(tmp_path, overrides):
    first, _ = run(tmp_path, "first", overrides)
    second, _ = run(tmp_path, "second", overrides)
    pd.testing.assert_frame_equal(first.drop(columns="wall_s"), second.drop(columns="wall_s"))
    other_seed, _ = run(tmp_path, "other", overrides + ["seed=1"])
    assert not first.drop(columns="wall_s").equals(other_seed.drop(columns="wall_s"))


def test_dqn_has_no_actor_loss(tmp_path):
    metrics, _ = run(tmp_path, "dqn", ["algo=dqn", "env=bit_flip", "noise=none"])
    assert metrics.actor_loss.isna().all() and metrics.critic_loss.notna().all()


def test_seeding_shared_and_independent():
    shared = derive_seeds(7, Seeding.shared)
    assert shared.env == shared.numpy == shared.torch == 7
    independent = derive_seeds(7, Seeding.independent)
    assert len({independent.env, independent.numpy, independent.torch}) == 3
    assert independent == derive_seeds(7, Seeding.independent) != derive_seeds(8, Seeding.independent)


def test_independent_seeding_changes_the_run(tmp_path):
    shared, _ = run(tmp_path, "shared", [])
    independent, _ = run(tmp_path, "independent", ["seeding=independent"])
    assert not shared.drop(columns="wall_s").equals(independent.drop(columns="wall_s"))


def test_a_failing_run_is_marked_failed_with_its_error(tmp_path, monkeypatch):
    from herlab import algo

    def broken(self, n_batches, batch_size):
        raise RuntimeError("exploded on purpose")

    monkeypatch.setattr(algo.GoalAgent, "train", broken)
    with pytest.raises(RuntimeError, match="on purpose"):
        train(typed_cfg(TINY), tmp_path)
    info = json.loads((tmp_path / "run.json").read_text())
    assert info["status"] == "failed" and info["final_success_rate"] is None
    assert info["error"]["type"] == "RuntimeError" and "on purpose" in info["error"]["traceback"]


ALGO_OVERRIDES = {"ddpg": ["algo=ddpg"], "td3": ["algo=td3"], "dqn": ["algo=dqn", "env=bit_flip", "noise=none"]}


@pytest.mark.parametrize("buffer", ["uniform", "her", "per", "hgr"])
@pytest.mark.parametrize("algo", sorted(ALGO_OVERRIDES))
def test_every_algo_trains_with_every_buffer(tmp_path, algo, buffer):
    metrics, info = run(tmp_path, f"{algo}-{buffer}", ALGO_OVERRIDES[algo] + [f"buffer={buffer}"])
    assert info["status"] == "completed" and len(metrics) == 2
    assert metrics.critic_loss.notna().all() and (metrics.updates > 0).all()


def test_no_two_runs_share_an_env_stream():
    """Every training and eval env of seeds 0..19 with 8 envs gets a seed of its own, and those seeds give distinct
    goal sequences: with seed + i, env 1 of seed 0 was env 0 of seed 1."""
    for seeding in Seeding:
        all_seeds = []
        for seed in range(20):
            train_seeds, eval_seeds = env_seeds(derive_seeds(seed, seeding).env, 8)
            all_seeds += train_seeds + eval_seeds
        assert len(set(all_seeds)) == len(all_seeds) == 20 * 16
        assert all(0 <= s < 2**32 for s in all_seeds)
    # the streams themselves: the first goals of seed 0's env 1 and seed 1's env 0 differ
    task = make_task(typed_cfg(["env=bit_flip", "env.n_bits=16"]).env, discrete=True)
    first_goals = []
    for seed, index in ((0, 1), (1, 0)):
        venv = make_vector_env(task, 2, "sync", env_seeds(derive_seeds(seed, Seeding.shared).env, 2)[0])
        obs, _ = venv.reset()
        first_goals.append(obs["desired_goal"][index].copy())
        venv.close()
    assert not np.array_equal(*first_goals)


def test_numpy_blas_threads_leave_results_unchanged(tmp_path):
    """herlab runs numpy's OpenBLAS on one thread for speed (herlab/__init__.py): acting's matmuls are small. Its
    8-worker acting batches (8 states by 256 x 256) are large enough for OpenBLAS to split over two threads, and a
    run made that way has the same metrics."""
    metrics = []
    for threads in ("1", "2"):
        folder = tmp_path / f"blas{threads}"
        done = run_cli(["budget=tiny", "env=fetch_push", "budget.workers=8", "seed=3", f"hydra.run.dir={folder}"],
                       cwd=tmp_path, env={"OPENBLAS_NUM_THREADS": threads})
        assert done.returncode == 0, done.stderr
        metrics.append(pd.read_csv(folder / "metrics.csv").drop(columns="wall_s"))
    assert len(metrics[0]) == 2
    pd.testing.assert_frame_equal(metrics[0], metrics[1])
