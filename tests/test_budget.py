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
