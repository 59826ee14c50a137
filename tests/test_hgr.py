"""buffer=hgr: episodes ranked by mean pair priority, (transition, goal) pairs ranked within an episode."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from herlab.buffer import build_buffer
from herlab.config import HGRConfig
from herlab.hgr import PairLayout

from conftest import typed_cfg
from helpers import line_episode, line_task

L = 4


def hgr_buffer(strategy="future", episodes=3, size=1000, k=4, total_batches=10, **cfg):
    config = HGRConfig(size=size, **{"alpha": 0.6, "beta0": 0.4, "alpha_pair": 0.6, "beta0_pair": 0.4, "eps": 1e-6,
                                     **cfg})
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


def test_uniform_original_goal_samples_have_no_pair_and_update_nothing():
    buffer = hgr_buffer(episodes=2, k=1, original_goal="uniform")
    batch = buffer.sample(512)
    kept = ~batch.relabeled
    assert abs(kept.mean() - 0.5) < 0.08  # 1/(1+k) keep their goal
    assert (batch.pair[kept] == -1).all() and (batch.pair[~kept] >= 0).all()
    np.testing.assert_array_equal(batch.goal[kept, 0], -100.0)  # line_episode's desired goal
    before, tree_before = buffer.pair_priority, buffer.episode_tree[[0, 1]].copy()
    only_kept = buffer.sample(1)
    only_kept.episode, only_kept.pair = batch.episode[kept], batch.pair[kept]
    buffer.update_priorities(only_kept, np.linspace(0.0, 9.0, kept.sum()))
    np.testing.assert_array_equal(buffer.pair_priority, before)
    np.testing.assert_array_equal(buffer.episode_tree[[0, 1]], tree_before)


def test_uniform_original_goal_with_k0_never_changes_priorities():
    buffer = hgr_buffer(episodes=2, k=0, original_goal="uniform")
    batch = buffer.sample(256)
    assert not batch.relabeled.any() and (batch.pair == -1).all()
    buffer.update_priorities(batch, np.linspace(0.0, 9.0, 256))
    assert buffer.episode_tree[0] == buffer.episode_tree[1] == pytest.approx(1.0)


def test_pairs_original_goal_samples_draw_a_pair_and_keep_their_goal():
    buffer = hgr_buffer(episodes=2, k=1)  # original_goal=pairs is the default
    assert buffer.cfg.original_goal == "pairs"
    batch = buffer.sample(512)
    kept = ~batch.relabeled
    assert 0.42 < kept.mean() < 0.58
    assert (batch.pair >= 0).all()  # every sample drew a (j, i) pair
    np.testing.assert_array_equal(batch.t, buffer.layout.transition[batch.pair])  # t = j of the pair
    np.testing.assert_array_equal(batch.goal[kept, 0], -100.0)  # ... with the episode's original desired goal
    goal_state = buffer.layout.goal[batch.pair[~kept]]  # m(s_i) = 10 n + i in episode n
    np.testing.assert_array_equal(batch.goal[~kept, 0], 10.0 * batch.episode[~kept] + goal_state)


def test_pairs_with_k0_still_learn_priorities():
    """k = 0: no sample is relabeled, yet their TD errors rank pairs and episodes (fails with original_goal=uniform)."""
    buffer = hgr_buffer(episodes=3, k=0)
    batch = buffer.sample(256)
    assert not batch.relabeled.any()
    buffer.update_priorities(batch, np.linspace(0.0, 20.0, 256))  # stratified draw: later samples, later episodes
    tree = buffer.episode_tree[[0, 1, 2]]
    assert np.ptp(tree) > 0.1 * tree.max()  # no longer uniform
    updated = buffer.pair_priority[batch.episode, batch.pair]
    assert np.ptp(updated) > 1.0


def test_pairs_sampling_law_is_episode_then_pair():
    """Every sample, relabeled or not, follows P(n) P'(j, i | n) (eqs. 3 and 4)."""
    buffer = hgr_buffer(episodes=2, k=1)
    set_pair_priorities(buffer, 0, np.arange(1.0, 11.0))
    set_pair_priorities(buffer, 1, np.full(10, 3.0))
    batches = [buffer.sample(256) for _ in range(100)]
    episode = np.concatenate([b.episode for b in batches])
    pair = np.concatenate([b.pair for b in batches])
    relabeled = np.concatenate([b.relabeled for b in batches])
    p_episode = np.array([5.5, 3.0]) ** 0.6
    p_episode /= p_episode.sum()
    p_pair = np.stack([np.arange(1.0, 11.0) ** 0.6, np.full(10, 3.0) ** 0.6])
    p_pair /= p_pair.sum(axis=1, keepdims=True)
    expected = (p_episode[:, None] * p_pair).ravel()
    for subset in (~relabeled, relabeled):  # the original-goal samples follow the same law as the relabeled ones
        counts = np.bincount(episode[subset] * 10 + pair[subset], minlength=20)
        assert stats.chisquare(counts, expected * subset.sum()).pvalue > 1e-3
        assert 0.5 * np.abs(counts / subset.sum() - expected).sum() < 0.03  # total variation


def test_original_goal_weights_include_the_pair_term():
    buffer = hgr_buffer(episodes=2, k=0, total_batches=10)
    set_pair_priorities(buffer, 0, np.arange(1.0, 11.0))
    set_pair_priorities(buffer, 1, np.full(10, 2.0))
    buffer.batches_sampled = 5  # beta = beta' = 0.7
    batch = buffer.sample(128)
    assert not batch.relabeled.any()
    P_episode = np.array([5.5, 2.0]) ** 0.6 / (np.array([5.5, 2.0]) ** 0.6).sum()
    pair_mass = np.stack([np.arange(1.0, 11.0) ** 0.6, np.full(10, 2.0) ** 0.6])
    P_pair = pair_mass[batch.episode, batch.pair] / pair_mass[batch.episode].sum(axis=1)
    w = (2 * P_episode[batch.episode]) ** -0.7 * (10 * P_pair) ** -0.7
    np.testing.assert_allclose(batch.weight, w / w.max(), rtol=1e-5)
    assert np.ptp(batch.weight[batch.episode == 0]) > 0.1  # the pair term varies within episode 0


def test_global_weight_norm_matches_a_hand_computation():
    """The authors' global_norm: each level over its largest weight in the buffer, no batch maximum.

    Episode priorities are the means 5.5 (pairs 1..10) and 2.0, so P(0) / P_min = (5.5 / 2)^0.6 and episode 1 is
    the least likely; within episode 0, P'(pair p) / P'_min = ((p + 1) / 1)^0.6; episode 1's pairs are all equal.
    With beta = beta' = 0.7: w = (5.5 / 2)^(-0.42) (p + 1)^(-0.42) in episode 0 and 1 in episode 1."""
    buffer = hgr_buffer(episodes=2, k=4, total_batches=10, weight_norm="global")
    set_pair_priorities(buffer, 0, np.arange(1.0, 11.0))
    set_pair_priorities(buffer, 1, np.full(10, 2.0))
    buffer.batches_sampled = 5
    batch = buffer.sample(256)
    in_0 = batch.episode == 0
    expected = np.where(in_0, (5.5 / 2.0) ** -0.42 * (batch.pair + 1.0) ** -0.42, 1.0)
    np.testing.assert_allclose(batch.weight, expected, rtol=1e-5)
    assert in_0.any() and (~in_0).any()
    # no batch maximum: a batch of episode 0 alone keeps weights below 1
    set_pair_priorities(buffer, 1, np.full(10, 1e-3))
    batch = buffer.sample(64)
    assert (batch.episode == 0).mean() > 0.9 and batch.weight[batch.episode == 0].max() < 1.0


def test_global_weight_norm_with_uniform_pairs_has_no_pair_term():
    """alpha' = 0 (the authors' FetchPush): pairs are drawn uniformly and the pair term is 1."""
    buffer = hgr_buffer(episodes=2, k=4, total_batches=10, weight_norm="global", alpha_pair=0.0)
    set_pair_priorities(buffer, 0, np.arange(1.0, 11.0))
    set_pair_priorities(buffer, 1, np.full(10, 2.0))
    buffer.batches_sampled = 5
    batch = buffer.sample(256)
    expected = np.where(batch.episode == 0, (5.5 / 2.0) ** -0.42, 1.0)
    np.testing.assert_allclose(batch.weight, expected, rtol=1e-5)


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


# The hgr preset runs each task with the HGR authors' settings (conf/preset_task/hgr.yaml): budget for every buffer,
# alpha, beta0, alpha', weight_norm for buffer=hgr only. (epochs, cycles, batches_per_cycle), (alpha, beta0, alpha',
# beta0', weight_norm).
AUTHORS_SETTINGS = {
    "fetch_reach": ((10, 10, 50), (0.6, 0.4, 0.6, 0.4, "batch")),
    "fetch_push": ((300, 50, 40), (0.8, 0.5, 0.0, 0.4, "global")),  # beta0' unused with alpha' = 0: the default
    "fetch_pick_and_place": ((500, 50, 40), (0.6, 0.4, 0.6, 0.4, "batch")),
    "fetch_slide": ((300, 50, 40), (0.6, 0.4, 0.6, 0.4, "global")),
}


@pytest.mark.parametrize("env", sorted(AUTHORS_SETTINGS))
@pytest.mark.parametrize("buffer", ["her", "per", "hgr"])
def test_hgr_preset_applies_the_authors_settings_per_task(env, buffer):
    budget, hgr = AUTHORS_SETTINGS[env]
    cfg = typed_cfg(["+sweep=hgr", f"env={env}", f"buffer={buffer}"])
    assert (cfg.budget.epochs, cfg.budget.cycles, cfg.budget.batches_per_cycle) == budget
    assert (cfg.budget.episodes_per_cycle, cfg.budget.batch_size) == (2, 256)
    if buffer == "hgr":
        b = cfg.buffer
        assert (b.alpha, b.beta0, b.alpha_pair, b.beta0_pair, b.weight_norm) == hgr and b.original_goal == "pairs"
    else:  # her and per arms: the buffer exactly as without the preset (no alpha keys for her)
        assert cfg.buffer == typed_cfg([f"env={env}", f"buffer={buffer}"]).buffer
        assert buffer == "per" or not hasattr(cfg.buffer, "alpha")


def test_per_task_settings_are_a_no_op_outside_the_hgr_preset():
    cfg = typed_cfg(["env=fetch_push", "buffer=hgr"])
    assert (cfg.buffer.alpha, cfg.buffer.alpha_pair, cfg.buffer.weight_norm) == (0.6, 0.6, "batch")
    assert cfg.budget == typed_cfg(["env=fetch_push"]).budget
    other = typed_cfg(["+sweep=per_vs_her", "env=fetch_push", "buffer=hgr", "budget=hgr"])
    assert (other.buffer.alpha, other.budget.epochs, other.budget.batches_per_cycle) == (0.6, 50, 50)
