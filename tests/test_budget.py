"""Budgets: the schedule a run follows (epochs x cycles x episodes and batches, eval episodes)."""

from __future__ import annotations

import pandas as pd
import pytest

from herlab.trainer import train

from conftest import group_options, typed_cfg


@pytest.mark.parametrize("option", group_options("budget"))
def test_budget_options_have_every_field(option):
    budget = typed_cfg([f"budget={option}"]).budget
    assert min(budget.epochs, budget.cycles, budget.episodes_per_cycle, budget.batch_size, budget.eval_episodes) >= 1


def test_run_follows_its_budget(tmp_path):
    cfg = typed_cfg(["budget=tiny", "budget.epochs=3", "budget.cycles=2", "budget.episodes_per_cycle=2",
                     "budget.batches_per_cycle=3", "progress=false"])
    train(cfg, tmp_path)
    metrics = pd.read_csv(tmp_path / "metrics.csv")
    assert list(metrics.epoch) == [0, 1, 2]
    assert list(metrics.env_steps) == [200, 400, 600]  # 2 cycles x 2 episodes x 50 steps per epoch
    assert list(metrics.episodes) == [4, 8, 12]
    assert list(metrics.updates) == [6, 12, 18]
    assert metrics.success_rate.between(0, 1).all()


def test_zero_batches_collects_without_training(tmp_path):
    cfg = typed_cfg(["budget=tiny", "budget.batches_per_cycle=0", "progress=false"])
    train(cfg, tmp_path)
    metrics = pd.read_csv(tmp_path / "metrics.csv")
    assert (metrics.updates == 0).all() and metrics.critic_loss.isna().all()


def test_workers_multiply_episodes_batches_and_test_episodes(tmp_path, monkeypatch):
    """budget.workers=N runs N baselines workers' schedule: per cycle N x episodes_per_cycle episodes, each
    gradient step on N x batch_size transitions, N x eval_episodes test episodes per epoch."""
    import herlab.trainer as trainer_module
    from herlab.algo import GoalAgent

    collected, batch_sizes = [], []
    original_collect, original_train = trainer_module.collect_episodes, GoalAgent.train

    def collect(venv, agent, task, n_episodes, explore):
        collected.append((n_episodes, explore))
        return original_collect(venv, agent, task, n_episodes, explore)

    def train_step(self, n_batches, batch_size):
        batch_sizes.append((n_batches, batch_size))
        return original_train(self, n_batches, batch_size)

    monkeypatch.setattr(trainer_module, "collect_episodes", collect)
    monkeypatch.setattr(GoalAgent, "train", train_step)
    cfg = typed_cfg(["budget=tiny", "budget.workers=3", "budget.epochs=2", "budget.cycles=2",
                     "budget.episodes_per_cycle=2", "budget.batches_per_cycle=4", "budget.batch_size=16",
                     "budget.eval_episodes=2", "progress=false"])
    assert (cfg.budget.cycle_episodes, cfg.budget.update_batch_size, cfg.budget.test_episodes) == (6, 48, 6)
    train(cfg, tmp_path)
    assert collected == [(6, True), (6, True), (6, False)] * 2  # 2 cycles then the test episodes, per epoch
    assert batch_sizes == [(4, 48)] * 4  # the batches per cycle stay those of one worker
    metrics = pd.read_csv(tmp_path / "metrics.csv")
    assert list(metrics.episodes) == [12, 24] and list(metrics.env_steps) == [600, 1200]
    assert list(metrics.updates) == [8, 16]


def test_workers_default_to_one_and_are_checked():
    assert typed_cfg([]).budget.workers == 1
    from herlab.config import ConfigError

    with pytest.raises(ConfigError, match="budget.workers=0"):
        typed_cfg(["budget.workers=0"])
    with pytest.raises(ConfigError, match="n_envs=4 is not allowed"):
        typed_cfg(["budget.workers=3", "n_envs=4"])  # 6 episodes per cycle
