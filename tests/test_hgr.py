"""buffer=hgr: episodes ranked by mean pair priority, (transition, goal) pairs ranked within an episode."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from herlab.buffer import build_buffer
from herlab.config import BufferConfig
from herlab.hgr import PairLayout

from helpers import line_episode, line_task

L = 4


def hgr_buffer(strategy="future", episodes=3, size=1000, k=4, total_batches=10, **cfg):
    config = BufferConfig(name="hgr", size=size, **{"alpha": 0.6, "beta0": 0.4, "alpha_pair": 0.6,
                                                     "beta0_pair": 0.4, "eps": 1e-6, **cfg})
    buffer = build_buffer(config, line_task(L), strategy, k, np.random.default_rng(0), total_batches)
    for n in range(episodes):
        buffer.add_episode(line_episode(L, offset=10.0 * n))
    return buffer


def set_pair_priorities(buffer, slot, priorities):
    """Set the pair priorities of one episode through the public update path."""
    batch = buffer.sample(1)
    n = len(priorities)
    batch.episode, batch.pair = np.full(n, slot), np.arange(n)
    buffer.update_priorities(batch, np.asarray(priorities, dtype=float) - buffer.eps)


def test_pair_layouts():
    future = PairLayout("future", L)
    assert future.size == L * (L + 1) // 2 == 10
    assert set(zip(future.transition.tolist(), future.goal.tolist())) == {
        (j, i) for j in range(L) for i in range(j + 1, L + 1)
    }
    assert PairLayout("episode", L).size == L * L
    assert PairLayout("future", 50).size == 1275
    assert PairLayout("final", L).size == L and PairLayout("random", L).size == L
    assert PairLayout("future", L).valid(2).sum() == 3  # (0,1) (0,2) (1,2)


def test_new_episodes_get_the_maximum_priority():
    buffer = hgr_buffer(episodes=1)
    set_pair_priorities(buffer, 0, np.linspace(1, 5, 10))
    buffer.add_episode(line_episode(L, offset=10.0))
    np.testing.assert_allclose(buffer.pair_priority[1], 5.0)
    assert buffer.episode_tree[1] == pytest.approx(5.0**0.6)
    assert buffer.episode_tree[0] == pytest.approx(np.linspace(1, 5, 10).mean() ** 0.6)  # mean of its pairs


def test_episodes_are_sampled_by_mean_pair_priority():
    buffer = hgr_buffer(episodes=3)
    means = [1.0, 2.0, 6.0]
    for slot, mean in enumerate(means):
        set_pair_priorities(buffer, slot, np.full(10, mean))
    drawn = np.concatenate([buffer.sample(256).episode for _ in range(100)])
    expected = np.power(means, 0.6) / np.power(means, 0.6).sum() * len(drawn)
    assert stats.chisquare(np.bincount(drawn, minlength=3), expected).pvalue > 1e-3


def test_pairs_within_an_episode_are_sampled_by_priority():
    buffer = hgr_buffer(episodes=1, k=10**6)  # relabel (almost) every sample
    priorities = np.arange(1.0, 11.0)
    set_pair_priorities(buffer, 0, priorities)
    batches = [buffer.sample(256) for _ in range(100)]
    pairs = np.concatenate([b.pair[b.relabeled] for b in batches])
    expected = priorities**0.6 / (priorities**0.6).sum() * len(pairs)
    assert stats.chisquare(np.bincount(pairs, minlength=10), expected).pvalue > 1e-3
    # the sampled pair's transition and goal state are what the batch holds
    b = batches[0]
    layout = buffer.layout
    np.testing.assert_array_equal(b.t[b.relabeled], layout.transition[b.pair[b.relabeled]])
    np.testing.assert_array_equal(b.goal_state[b.relabeled], layout.goal[b.pair[b.relabeled]])
    np.testing.assert_array_equal(b.goal[b.relabeled, 0], b.goal_state[b.relabeled])  # m(s_i) = i here


def test_importance_weights_match_eq_5():
    buffer = hgr_buffer(episodes=2, k=10**6, total_batches=10)
    set_pair_priorities(buffer, 0, np.arange(1.0, 11.0))
    set_pair_priorities(buffer, 1, np.full(10, 2.0))
    buffer.batches_sampled = 5  # beta = beta' = 0.4 + 0.6 * 0.5 = 0.7
    batch = buffer.sample(128)
    episode_p = np.array([5.5, 2.0]) ** 0.6
    P_episode = episode_p / episode_p.sum()
    pair_p = [np.arange(1.0, 11.0) ** 0.6, np.full(10, 2.0) ** 0.6]
    P_pair = np.array([pair_p[e][p] / pair_p[e].sum() for e, p in zip(batch.episode, batch.pair)])
    w = (2 * P_episode[batch.episode]) ** -0.7 * (10 * P_pair) ** -0.7
    mask = batch.relabeled
    assert mask.all()
    np.testing.assert_allclose(batch.weight, w / w.max(), rtol=1e-5)


def test_original_goal_samples_have_no_pair_and_update_nothing():
    buffer = hgr_buffer(episodes=2, k=1)
    batch = buffer.sample(512)
    kept = ~batch.relabeled
    assert abs(kept.mean() - 0.5) < 0.08  # 1/(1+k) keep their goal
    assert (batch.pair[kept] == -1).all() and (batch.pair[~kept] >= 0).all()
    before = buffer.pair_priority
    batch.pair[:] = -1
    buffer.update_priorities(batch, np.full(512, 9.0))
    np.testing.assert_array_equal(buffer.pair_priority, before)


def test_priority_update_sets_pairs_and_recomputes_the_episode():
    buffer = hgr_buffer(episodes=2)
    set_pair_priorities(buffer, 1, np.full(10, 1.0))
    batch = buffer.sample(1)
    batch.episode, batch.pair = np.array([1]), np.array([3])
    buffer.update_priorities(batch, np.array([11.0 - 1e-6]))
    assert buffer.pair_priority[1, 3] == pytest.approx(11.0)
    assert buffer.episode_tree[1] == pytest.approx(((9 * 1.0 + 11.0) / 10) ** 0.6)
    assert buffer.max_priority == pytest.approx(11.0)


def test_wrap_around_resets_the_overwritten_episode():
    buffer = hgr_buffer(episodes=2, size=2 * L)
    set_pair_priorities(buffer, 0, np.full(10, 0.01))
    buffer.add_episode(line_episode(2, offset=50.0))  # slot 0, now 2 steps: 3 future pairs
    valid = PairLayout("future", L).valid(2)
    np.testing.assert_allclose(buffer.pair_priority[0][valid], buffer.max_priority)
    assert (buffer.pair_priority[0][~valid] == 0).all() and buffer.n_pairs[0] == 3
    batches = [buffer.sample(128) for _ in range(10)]
    assert all(((b.episode != 0) | (b.t < 2)).all() for b in batches)
    assert all(((b.goal_episode != 0) | (b.goal_state <= 2)).all() for b in batches)


@pytest.mark.parametrize("strategy", ["final", "episode", "random"])
def test_other_strategies(strategy):
    buffer = hgr_buffer(strategy=strategy, episodes=3, k=10**6)
    batch = buffer.sample(2000)
    if strategy == "final":
        assert (batch.goal_state == L).all()
    if strategy == "episode":
        assert set(batch.goal_state.tolist()) == set(range(1, L + 1))
    if strategy == "random":
        assert (batch.goal_episode != batch.episode).any()
    next_achieved = batch.next_observation[:, :1]
    np.testing.assert_array_equal(batch.reward, -(np.abs(next_achieved - batch.goal).sum(1) > 0.5).astype(np.float32))
