"""Replay buffers: relabeled fraction for k, recomputed rewards, done flags, ring wrap-around, uniform sampling."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from herlab.buffer import BUFFERS, build_buffer, memory_bytes, relabel_probability
from herlab.config import SCHEMAS
from herlab.strategy import STRATEGIES

from helpers import line_episode, line_task

L = 5


def filled(name: str, k: int, strategy: str = "future", task=None, episodes=4):
    task = task or line_task(L)
    buffer = build_buffer(SCHEMAS["buffer"][name](size=1000), task, strategy, k, np.random.default_rng(1))
    for n in range(episodes):
        buffer.add_episode(line_episode(L, offset=10.0 * n))
    return buffer


def test_registry_has_every_buffer():
    assert set(BUFFERS) == {"uniform", "her", "per", "hgr"}


@pytest.mark.parametrize("k", [0, 1, 4, 8])
def test_her_relabels_a_fraction_k_over_1_plus_k(k):
    batch = filled("her", k).sample(20_000)
    expected = k / (1 + k)
    assert relabel_probability(k) == pytest.approx(expected)
    assert abs(batch.relabeled.mean() - expected) < 0.015  # > 5 standard errors at n = 20,000


def test_uniform_never_relabels_whatever_k():
    batch = filled("uniform", k=8).sample(5000)
    assert not batch.relabeled.any()
    assert (batch.goal == -100.0).all()  # the desired goal the episodes were collected with
    assert (batch.reward == -1.0).all()


@pytest.mark.parametrize("strategy", sorted(STRATEGIES))
def test_rewards_are_recomputed_for_the_new_goal(strategy):
    batch = filled("her", k=4, strategy=strategy).sample(5000)
    next_achieved = batch.next_observation[:, :1]
    expected = -(np.abs(next_achieved - batch.goal).sum(axis=1) > 0.5).astype(np.float32)
    np.testing.assert_array_equal(batch.reward, expected)
    if strategy == "future":
        own_next = batch.relabeled & (batch.goal_state == batch.t + 1)
        assert own_next.any() and (batch.reward[own_next] == 0.0).all()
        later = batch.relabeled & (batch.goal_state > batch.t + 1)
        assert (batch.reward[later] == -1.0).all()
    assert (batch.weight == 1.0).all()
    assert (batch.done == 0.0).all()  # this task never ends on success


def test_done_marks_reached_goals_in_tasks_that_end_on_success():
    batch = filled("her", k=4, strategy="future", task=line_task(L, terminates_on_success=True)).sample(5000)
    np.testing.assert_array_equal(batch.done, (batch.reward == 0.0).astype(np.float32))
    assert batch.done.any()


def test_transitions_are_consistent_with_the_stored_episode():
    batch = filled("her", k=4).sample(2000)
    offset = 10.0 * batch.episode
    np.testing.assert_array_equal(batch.observation[:, 0], offset + batch.t)
    np.testing.assert_array_equal(batch.next_observation[:, 0], offset + batch.t + 1)
    np.testing.assert_allclose(batch.action[:, 0], np.linspace(-1, 1, L, dtype=np.float32)[batch.t])


def test_ring_overwrites_the_oldest_episode():
    task = line_task(L)
    buffer = build_buffer(SCHEMAS["buffer"]["her"](size=3 * L, overwrite="oldest"), task, "future", 4,
                          np.random.default_rng(0))
    assert buffer.n_slots == 3
    for n in range(5):  # episodes 0..4; slots end with 3, 4, 2
        buffer.add_episode(line_episode(L, offset=10.0 * n))
    assert buffer.n_episodes == 3 and buffer.n_transitions == 3 * L
    np.testing.assert_array_equal(buffer.observation[:, 0, 0], [30.0, 40.0, 20.0])
    seen = set((buffer.sample(3000).observation[:, 0] // 10).astype(int).tolist())
    assert seen == {2, 3, 4}
    buffer.add_episode(line_episode(2, offset=50.0))  # a short episode over a long one
    assert buffer.n_transitions == 2 * L + 2


def test_sampling_is_uniform_over_transitions_with_unequal_lengths():
    task = line_task(L)
    buffer = build_buffer(SCHEMAS["buffer"]["uniform"](size=100), task, "future", 0, np.random.default_rng(0))
    buffer.add_episode(line_episode(1, offset=0.0))
    buffer.add_episode(line_episode(4, offset=10.0))
    ep = buffer.sample(50_000).episode
    counts = np.bincount(ep, minlength=2)[:2]
    assert stats.chisquare(counts, f_exp=[10_000, 40_000]).pvalue > 1e-3


def test_sampling_follows_the_stored_episodes_as_they_change():
    """Draws must follow every change of the stored episodes (sampling keeps their cumulative lengths between
    changes): a new episode, a short episode over a long one, and a state loaded into another buffer."""
    task = line_task(L)
    buffer = build_buffer(SCHEMAS["buffer"]["uniform"](size=2 * L), task, "future", 0, np.random.default_rng(0))
    buffer.add_episode(line_episode(L, offset=0.0))
    assert set(buffer.sample(500).episode.tolist()) == {0}
    buffer.add_episode(line_episode(L, offset=10.0))
    assert set(buffer.sample(500).episode.tolist()) == {0, 1}
    buffer.add_episode(line_episode(1, offset=20.0))  # over slot 0: 1 of 6 transitions now
    for source in (buffer, None):
        if source is None:  # the same state in a fresh buffer that had sampled its own episodes before
            other = build_buffer(SCHEMAS["buffer"]["uniform"](size=2 * L), task, "future", 0, np.random.default_rng(1))
            other.add_episode(line_episode(L, offset=30.0))
            other.sample(10)
            other.load_state_dict(buffer.state_dict())
            source = other
        batch = source.sample(30_000)
        short = batch.episode == 0
        assert (batch.t[short] == 0).all() and (batch.observation[short, 0] == 20.0).all()
        assert abs(short.mean() - 1 / 6) < 0.01


def test_empty_buffer_and_bad_episode_are_refused():
    buffer = build_buffer(SCHEMAS["buffer"]["her"](size=100), line_task(L), "future", 4,
                          np.random.default_rng(0))
    with pytest.raises(RuntimeError, match="empty"):
        buffer.sample(4)
    with pytest.raises(ValueError, match="length"):
        buffer.add_episode(line_episode(L + 1))


def test_priority_update_is_a_no_op_for_uniform_and_her():
    buffer = filled("her", 4)
    state = (buffer.observation.copy(), buffer.lengths.copy())
    batch = buffer.sample(16)
    buffer.update_priorities(batch, np.ones(16))
    np.testing.assert_array_equal(buffer.observation, state[0])
    assert (buffer.sample(16).weight == 1.0).all()


def test_a_full_buffer_overwrites_random_slots_as_baselines_does():
    """buffer.overwrite=random (the default): once every slot holds an episode, a new one takes a slot drawn
    uniformly; over many episodes every slot is overwritten, not in order."""
    task = line_task(L)
    cfg = SCHEMAS["buffer"]["her"](size=4 * L)
    assert cfg.overwrite == "random"
    buffer = build_buffer(cfg, task, "future", 4, np.random.default_rng(0))
    slots = [buffer.add_episode(line_episode(L, offset=10.0 * n)) for n in range(4 + 40)]
    assert slots[:4] == [0, 1, 2, 3]  # filled in order first
    later = slots[4:]
    assert set(later) == {0, 1, 2, 3} and later != [n % 4 for n in range(4, 44)]
    assert buffer.n_episodes == 4 and buffer.n_transitions == 4 * L


def test_each_emulated_worker_keeps_a_replay_of_its_own_size():
    """budget.workers=N: N x buffer.size transitions, as N baselines workers with one buffer each; the memory check
    counts them."""
    task = line_task(L)
    cfg = SCHEMAS["buffer"]["her"](size=4 * L)
    assert build_buffer(cfg, task, "future", 4, np.random.default_rng(0), workers=8).n_slots == 32
    one, eight = (memory_bytes(cfg, task, "future", workers=n) for n in (1, 8))
    assert eight == 8 * one
