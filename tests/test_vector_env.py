"""n_envs: a cycle's episodes collected from several envs stepped together, in-process or in subprocesses."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from herlab.trainer import Trainer, collect_episodes, make_vector_env, train

from conftest import typed_cfg

BIT_FLIP = ["algo=dqn", "env=bit_flip", "env.n_bits=4", "noise=none", "progress=false"]


def trainer_for(overrides):
    return Trainer(typed_cfg(["budget=tiny", "budget.episodes_per_cycle=4", "progress=false", *overrides]))


@pytest.mark.parametrize("vector_env", ["sync", "async"])
def test_bit_flip_episodes_stay_whole_per_env(vector_env):
    trainer = trainer_for(BIT_FLIP + ["n_envs=4", f"vector_env={vector_env}"])
    episodes = collect_episodes(trainer.train_env, trainer.agent, trainer.task, 12, explore=True)
    assert len(episodes) == 12
    lengths = {e.length for e in episodes}
    assert len(lengths) > 1  # episodes end at different steps: early success or the 4-step limit
    for e in episodes:
        flips = np.abs(np.diff(e.achieved_goal, axis=0)).sum(axis=1)
        np.testing.assert_array_equal(flips, 1.0)  # every step of an episode flips exactly one bit of *its* env
        np.testing.assert_array_equal(e.observation, e.achieved_goal)
        assert (e.desired_goal == e.desired_goal[0]).all()
        reached = (e.achieved_goal[1:] == e.desired_goal).all(axis=1)
        assert e.success == reached[-1]
        assert not reached[:-1].any()  # an episode ends at its first success
        assert e.length == 4 or e.success
    trainer.close()


def test_fetch_episodes_are_continuous_per_env():
    trainer = trainer_for(["env=fetch_reach", "n_envs=2"])
    a, b = collect_episodes(trainer.train_env, trainer.agent, trainer.task, 2, explore=True)
    for e in (a, b):
        assert e.length == 50
        step = np.linalg.norm(np.diff(e.achieved_goal, axis=0), axis=1)
        assert step.max() < 0.1  # the gripper moves a few cm per step: no jump between envs
        assert (e.desired_goal == e.desired_goal[0]).all()
    assert not np.allclose(a.desired_goal[0], b.desired_goal[0])  # two envs, two goals
    trainer.close()


@pytest.mark.parametrize("vector_env", ["sync", "async"])
def test_recorded_episodes_are_what_each_env_did(vector_env):
    """Replaying an episode's actions in a fresh env from the same seed gives back its states and goals: nothing is
    lost or overwritten between the vector env's arrays and the episode (they are reused from step to step)."""
    trainer = trainer_for(["env=fetch_reach", "n_envs=2"])
    venv = make_vector_env(trainer.task, 2, vector_env, seeds=[7, 11])
    episodes = collect_episodes(venv, trainer.agent, trainer.task, 2, explore=True)
    venv.close()
    for i, episode in enumerate(episodes):
        env = trainer.task.make()
        env.reset(seed=[7, 11][i])  # the vector env's reset at construction
        obs, _ = env.reset()
        states, achieved = [obs["observation"]], [obs["achieved_goal"]]
        for action in episode.action:
            np.testing.assert_array_equal(obs["desired_goal"].astype(np.float32), episode.desired_goal[len(states) - 1])
            obs, *_ = env.step(action)
            states.append(obs["observation"]), achieved.append(obs["achieved_goal"])
        np.testing.assert_array_equal(np.asarray(states, np.float32), episode.observation)
        np.testing.assert_array_equal(np.asarray(achieved, np.float32), episode.achieved_goal)
        assert np.abs(np.diff(episode.observation, axis=0)).max() > 0
    trainer.close()


@pytest.mark.parametrize("buffer", ["uniform", "her", "per", "hgr"])
def test_every_buffer_trains_with_several_envs(tmp_path, buffer):
    result = train(typed_cfg(BIT_FLIP + ["budget=tiny", "budget.episodes_per_cycle=4", "n_envs=2",
                                         f"buffer={buffer}"]), tmp_path)
    assert result.epochs == 2
    metrics = pd.read_csv(tmp_path / "metrics.csv")
    assert list(metrics.episodes) == [8, 16]


def test_hgr_pairs_follow_each_envs_episode():
    trainer = trainer_for(BIT_FLIP + ["n_envs=4", "buffer=hgr"])
    trainer.run_epoch()
    buffer = trainer.buffer
    stored = buffer.lengths[: buffer.n_episodes]
    np.testing.assert_array_equal(buffer.n_pairs[: buffer.n_episodes], stored * (stored + 1) // 2)
    batch = buffer.sample(512)
    assert (batch.t < buffer.lengths[batch.episode]).all()
    assert (batch.goal_state <= buffer.lengths[batch.goal_episode]).all()
    trainer.close()


def test_sync_and_async_envs_give_the_same_run(tmp_path):
    overrides = ["budget=tiny", "budget.episodes_per_cycle=2", "n_envs=2", "progress=false"]
    train(typed_cfg(overrides + ["vector_env=sync"]), tmp_path / "sync")
    train(typed_cfg(overrides + ["vector_env=async"]), tmp_path / "async")
    pd.testing.assert_frame_equal(pd.read_csv(tmp_path / "sync" / "metrics.csv").drop(columns="wall_s"),
                                  pd.read_csv(tmp_path / "async" / "metrics.csv").drop(columns="wall_s"))


def test_state_dict_continues_exactly_with_subprocess_envs():
    overrides = BIT_FLIP + ["n_envs=2", "vector_env=async", "budget.epochs=3", "buffer=per"]
    straight = trainer_for(overrides)
    rows = [straight.run_epoch() for _ in range(3)]
    first = trainer_for(overrides)
    first.run_epoch(), first.run_epoch()
    state = first.state_dict()
    second = trainer_for(overrides)
    second.load_state_dict(state)
    row = second.run_epoch()
    for key in ("env_steps", "success_rate", "train_success_rate", "critic_loss", "q_mean"):
        assert row[key] == rows[2][key]
    for t in (straight, first, second):
        t.close()


def test_n_envs_must_divide_the_episodes_of_a_cycle():
    from herlab.config import ConfigError

    with pytest.raises(ConfigError, match="n_envs=3"):
        typed_cfg(["n_envs=3"])  # default budget: 2 episodes per cycle


def test_n_envs_null_steps_every_episode_of_a_cycle_together():
    trainer = trainer_for(BIT_FLIP + ["budget.workers=3"])  # 4 episodes per worker and cycle
    assert trainer.cfg.n_envs is None
    assert trainer.train_env.num_envs == trainer.eval_env.num_envs == 12
    assert trainer.agent.exploration.noise is None  # dqn: epsilon-greedy over 12 envs at once
    actions = trainer.agent.act(*[np.zeros((12, 4), np.float32)] * 2, explore=True)
    assert actions.shape[0] == 12
    trainer.close()
