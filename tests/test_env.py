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
    task = make_task(typed_cfg(["env=bit_flip", "env.fixed_goal=true"]).env, discrete=False)
    env = task.make()
    assert all((env.reset(seed=s)[0]["desired_goal"] == 1).all() for s in range(5))


@pytest.mark.parametrize("option", ["fetch_reach", "fetch_push"])
def test_fetch_fixed_goal_is_one_draw_of_the_tasks_goal_distribution(option):
    task = make_task(typed_cfg([f"env={option}", "env.fixed_goal=true"]).env, discrete=False)
    env, other = task.make(), task.make()
    goals = [env.reset(seed=s)[0]["desired_goal"] for s in range(6)] + [other.reset(seed=99)[0]["desired_goal"]]
    np.testing.assert_array_equal(goals, [goals[0]] * len(goals))
    free = make_task(typed_cfg([f"env={option}"]).env, discrete=False).make()
    np.testing.assert_array_equal(goals[0], free.reset(seed=0)[0]["desired_goal"])  # fixed_goal_seed=0's draw
    reseeded = make_task(typed_cfg([f"env={option}", "env.fixed_goal=true", "env.fixed_goal_seed=1"]).env,
                         discrete=False).make()
    assert not np.allclose(reseeded.reset(seed=0)[0]["desired_goal"], goals[0])
    # the env's reward and success read the fixed goal too: reaching it counts as success
    obs, _, _, _, info = env.step(np.zeros(4, np.float32))
    assert info["is_success"] == float(np.linalg.norm(obs["achieved_goal"] - goals[0]) < 0.05)
    assert env.unwrapped.compute_reward(goals[0], obs["desired_goal"], None) == 0.0


@pytest.mark.parametrize("env", ["fetch_reach", "bit_flip"])
def test_fixed_goal_holds_in_every_collected_episode(env):
    from herlab.trainer import Trainer, collect_episodes

    algo = ["algo=dqn", "env.n_bits=8"] if env == "bit_flip" else []
    trainer = Trainer(typed_cfg([f"env={env}", *algo, "env.fixed_goal=true", "budget=tiny",
                                 "budget.episodes_per_cycle=2", "progress=false"]))
    episodes = collect_episodes(trainer.train_env, trainer.agent, trainer.task, 6, explore=True)
    episodes += collect_episodes(trainer.eval_env, trainer.agent, trainer.task, 4, explore=False)
    goals = np.concatenate([e.desired_goal for e in episodes])
    assert (goals == goals[0]).all()
    if env == "bit_flip":
        assert len({tuple(e.achieved_goal[0]) for e in episodes}) > 1  # the start states still vary
    trainer.close()


def test_unknown_env_id_is_refused():
    cfg = typed_cfg().env
    cfg.id = "NoSuchEnv-v0"
    with pytest.raises(ConfigError, match="gymnasium does not know it"):
        make_task(cfg, discrete=False)


def test_squared_distance_is_the_seeds_shaped_reward():
    """env.dense_reward=squared_distance: r = -|g - ag|^2 (seed 000's Figure 5), recomputed for relabeled goals too."""
    task = make_task(typed_cfg(["env=fetch_push_dense", "env.dense_reward=squared_distance"]).env, discrete=False)
    goals = np.array([[1.0, 1.0, 0.4], [1.2, 0.8, 0.4]], np.float32)
    achieved = goals + np.array([[0.3, 0.4, 0.0], [0.0, 0.0, 0.1]], np.float32)  # distances 0.5 and 0.1
    np.testing.assert_allclose(task.compute_reward(achieved, goals), [-0.25, -0.01], rtol=1e-5)
    assert task.reward_range == (-1.0, 0.0)
    distance = make_task(typed_cfg(["env=fetch_push_dense"]).env, discrete=False)  # gymnasium's -distance
    np.testing.assert_allclose(distance.compute_reward(achieved, goals), [-0.5, -0.1], rtol=1e-5)


@pytest.mark.parametrize("overrides,message", [
    (["env=fetch_push", "env.dense_reward=squared_distance"], "'distance' .* for the sparse env.id='FetchPush-v4'"),
    (["env=fetch_push_dense", "env.dense_reward=cubic"], r"one of \['distance', 'squared_distance'\]"),
])
def test_a_dense_reward_that_does_nothing_or_does_not_exist_is_refused(overrides, message):
    from herlab.validation import validate

    with pytest.raises(ConfigError, match=message):
        validate(typed_cfg(overrides))


def test_the_shaped_presets_dense_arm_uses_the_squared_distance():
    assert typed_cfg(["+sweep=shaped", "env=fetch_push_dense"]).env.dense_reward == "squared_distance"
    assert typed_cfg(["+sweep=shaped", "env=fetch_push"]).env.dense_reward == "distance"
