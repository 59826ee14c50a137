"""Learning, not just running: DQN + HER solves 10-bit flipping on a small budget; plain replay does not."""

from __future__ import annotations

import pandas as pd
import pytest

from herlab.trainer import train

from conftest import typed_cfg

BIT_FLIP_10 = ["algo=dqn", "env=bit_flip", "env.n_bits=10", "noise=none", "budget=default", "budget.epochs=12",
               "budget.batch_size=128", "budget.eval_episodes=50", "progress=false", "seed=1"]


@pytest.mark.slow
def test_dqn_her_learns_bit_flipping_and_uniform_replay_does_not(tmp_path):
    # Measured with seeds 1-3: HER reaches 1.0 by epoch 10, uniform replay stays at 0.0 (random goals, 10 bits).
    train(typed_cfg(BIT_FLIP_10 + ["buffer=her"]), tmp_path / "her")
    train(typed_cfg(BIT_FLIP_10 + ["buffer=uniform"]), tmp_path / "uniform")
    her = pd.read_csv(tmp_path / "her" / "metrics.csv")
    uniform = pd.read_csv(tmp_path / "uniform" / "metrics.csv")
    assert her.success_rate.iloc[-1] >= 0.9
    assert uniform.success_rate.iloc[-1] <= 0.3
