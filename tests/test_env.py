"""Tasks: Fetch ids and sizes, the vectorized reward, bit flipping with random goals and termination on success."""

from __future__ import annotations

import numpy as np
import pytest

from herlab.config import ConfigError
from herlab.env import make_task

from conftest import group_options, typed_cfg


@pytest.mark.parametrize("option", [o for o in group_options("env") if o.startswith("fetch")])
def test_fetch_tasks(option):
    cfg = typed_cfg([f"env={option}"])
    task = make_task(cfg.env, discrete=False)
    assert task.max_steps == 50 and task.goal_dim == 3 and task.action_dim == 4
    assert task.obs_dim == (10 if "reach" in option else 25)
    sparse = not option.endswith("dense")
    assert task.reward_range == ((-1.0, 0.0) if sparse else (-1.0, 0.0)) and not task.terminates_on_success
    goals = np.zeros((3, 3), np.float32)
    reward = task.compute_reward(goals + np.array([[0.0, 0, 0], [0.04, 0, 0], [0.2, 0, 0]], np.float32), goals)
    assert reward.shape == (3,)
    if sparse:
        np.testing.assert_array_equal(reward, [0.0, 0.0, -1.0])  # threshold 0.05
    else:
        np.testing.assert_allclose(reward, [0.0, -0.04, -0.2], atol=1e-6)


def test_fetch_env_runs_an_episode_to_truncation():
    task = make_task(typed_cfg(["env=fetch_push"]).env, discrete=False)
    env = task.make()
    obs, _ = env.reset(seed=0)
    assert set(obs) == {"observation", "achieved_goal", "desired_goal"}
    for step in range(1, 51):
        obs, _, terminated, truncated, info = env.step(env.action_space.sample())
        assert not terminated
    assert truncated and "is_success" in info


@pytest.mark.parametrize("discrete", [True, False])
def test_bit_flipping(discrete):
    overrides = ["env=bit_flip", "env.n_bits=6"] + (["algo=dqn"] if discrete else [])
    task = make_task(typed_cfg(overrides).env, discrete=discrete)
    assert (task.obs_dim, task.goal_dim, task.max_steps, task.discrete) == (6, 6, 6, discrete)
    assert task.terminates_on_success and task.reward_range == (-1.0, 0.0)
    env = task.make()
    goals = set()
    for seed in range(20):
        obs, _ = env.reset(seed=seed)
        goals.add(tuple(obs["desired_goal"]))
    assert len(goals) > 10  # a new random goal per episode
    g = np.array([[1, 0, 1, 0, 1, 0]] * 2, np.float32)
    ag = np.array([[1, 0, 1, 0, 1, 0], [1, 1, 1, 0, 1, 0]], np.float32)
    np.testing.assert_array_equal(task.compute_reward(ag, g), [0.0, -1.0])
    np.testing.assert_array_equal(task.is_terminal(ag, g), [1.0, 0.0])


def test_bit_flipping_fixed_goal_is_sb3s_env():
    task = make_task(typed_cfg(["env=bit_flip", "env.random_goal=false"]).env, discrete=False)
    env = task.make()
    assert all((env.reset(seed=s)[0]["desired_goal"] == 1).all() for s in range(5))


def test_unknown_env_id_is_refused():
    cfg = typed_cfg().env
    cfg.id = "NoSuchEnv-v0"
    with pytest.raises(ConfigError, match="gymnasium does not know it"):
        make_task(cfg, discrete=False)
