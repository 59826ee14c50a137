"""buffer=per: proportional prioritization over transitions with HER relabeling."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from herlab.buffer import build_buffer
from herlab.config import SCHEMAS
from herlab.per import AnnealedExponent

from helpers import line_episode, line_task

L = 4


def per_buffer(episodes=3, size=1000, total_batches=100, k=4, alpha=0.6, beta0=0.4):
    cfg = SCHEMAS["buffer"]["per"](size=size, alpha=alpha, beta0=beta0, eps=1e-6)
    buffer = build_buffer(cfg, line_task(L), "future", k, np.random.default_rng(0), total_batches)
    for n in range(episodes):
        buffer.add_episode(line_episode(L, offset=10.0 * n))
    return buffer


def set_priorities(buffer, priorities):
    """Give every stored transition a priority p (|delta| = p - eps) through the public update path."""
    batch = buffer.sample(1)
    n = len(priorities)
    batch.episode, batch.t = np.divmod(np.arange(n), L)
    buffer.update_priorities(batch, np.asarray(priorities) - buffer.eps)


def test_new_transitions_get_the_maximum_priority():
    buffer = per_buffer(episodes=1)
    set_priorities(buffer, [0.5, 2.0, 1.0, 3.0])
    buffer.add_episode(line_episode(L, offset=10.0))
    np.testing.assert_allclose(buffer.tree[np.arange(4, 8)], 3.0**0.6)


def test_an_episode_can_get_its_own_td_errors_as_priorities():
    buffer = per_buffer(episodes=2)
    buffer.set_episode_priorities(1, np.array([0.5, -2.0, 0.0, 1.0]))  # |delta| + eps, to the alpha
    np.testing.assert_allclose(buffer.tree[np.arange(4, 8)], (np.array([0.5, 2.0, 0.0, 1.0]) + 1e-6) ** 0.6)
    np.testing.assert_allclose(buffer.tree[np.arange(4)], 1.0)  # slot 0 keeps the largest priority seen then
    with pytest.raises(ValueError, match="3 TD errors for an episode of 4 steps"):
        buffer.set_episode_priorities(0, np.zeros(3))


def new_priority_trainer(new_priority):
    """A FetchReach trainer whose first epoch collects 2 cycles of 2 episodes and trains nothing, with the
    normalizer held still, so that each stored transition's |delta| can be computed again afterwards."""
    from herlab.trainer import Trainer

    from conftest import typed_cfg

    trainer = Trainer(typed_cfg(["buffer=per", f"buffer.new_priority={new_priority}", "budget=tiny",
                                 "budget.episodes_per_cycle=2", "budget.batches_per_cycle=0", "progress=false"]))
    calls = []
    td, update = trainer.agent.abs_td_errors, trainer.agent.normalizer.update
    trainer.agent.abs_td_errors = lambda batch: calls.append("td") or td(batch)
    trainer.agent.normalizer.update = lambda *args: calls.append("normalizer")
    return trainer, calls


def test_new_priority_td_gives_each_new_transition_its_own_td_error():
    from herlab.replay import Episode, collected_batch

    trainer, calls = new_priority_trainer("td")
    trainer.run_epoch()
    # each cycle's |delta| are taken under the normalizer that collected the episodes: before it takes them in
    assert calls == ["td", "td", "normalizer", "normalizer"] * 2
    buffer, L = trainer.buffer, trainer.buffer.max_steps
    for slot in range(4):
        stored = Episode(buffer.observation[slot], buffer.achieved_goal[slot], buffer.desired_goal[slot],
                         buffer.action[slot], success=False)
        batch = collected_batch(stored, trainer.task)
        assert not batch.relabeled.any() and (batch.goal == buffer.desired_goal[slot]).all()  # the pursued goals
        expected = (trainer.agent.abs_td_errors(batch) + buffer.eps) ** buffer.alpha
        np.testing.assert_allclose(buffer.tree[slot * L + np.arange(L)], expected, rtol=1e-6)
        assert not np.allclose(expected, 1.0)  # not the largest priority, which is still the initial 1


def test_new_priority_max_is_the_default_and_computes_no_td_error():
    trainer, calls = new_priority_trainer("max")
    trainer.run_epoch()
    assert calls == ["normalizer"] * 4
    np.testing.assert_allclose(trainer.buffer.tree[np.arange(4 * trainer.buffer.max_steps)], 1.0)


def test_sampled_frequencies_match_priorities():
    buffer = per_buffer(episodes=3)
    priorities = np.arange(1, 13, dtype=float)
    set_priorities(buffer, priorities)
    drawn = np.concatenate([(lambda b: b.episode * L + b.t)(buffer.sample(256)) for _ in range(200)])
    expected = priorities**0.6 / (priorities**0.6).sum() * len(drawn)
    assert stats.chisquare(np.bincount(drawn, minlength=12), expected).pvalue > 1e-3


def test_importance_weights_match_the_formula():
    buffer = per_buffer(episodes=1, total_batches=10, beta0=0.4)
    priorities = np.array([1.0, 2.0, 4.0, 8.0])
    set_priorities(buffer, priorities)
    buffer.batches_sampled = 5  # beta = 0.4 + 0.6 * 5/10 = 0.7
    batch = buffer.sample(64)
    P = priorities**0.6 / (priorities**0.6).sum()
    N = 4
    w = (N * P) ** -0.7
    expected = (w / w.max())[batch.t]
    np.testing.assert_allclose(batch.weight, expected, rtol=1e-5)
    assert batch.weight.max() <= 1.0


def test_beta_is_annealed_linearly_to_one():
    beta = AnnealedExponent(0.4, total_steps=100)
    assert beta(0) == pytest.approx(0.4) and beta(50) == pytest.approx(0.7) and beta(100) == 1.0 and beta(500) == 1.0


def test_td_error_updates_the_sampled_transition():
    buffer = per_buffer(episodes=2)
    batch = buffer.sample(3)
    buffer.update_priorities(batch, np.array([0.1, 0.2, 0.3]))
    leaves = batch.episode * L + batch.t
    last = {leaf: td for leaf, td in zip(leaves, [0.1, 0.2, 0.3])}  # the last write wins on a repeated leaf
    for leaf, td in last.items():
        assert buffer.tree[leaf] == pytest.approx((td + 1e-6) ** 0.6)
    assert buffer.sample(64).relabeled.mean() > 0.5  # HER relabeling still applies (k = 4: 0.8)


def test_wrap_around_resets_the_overwritten_episode():
    buffer = per_buffer(episodes=2, size=2 * L)
    set_priorities(buffer, [5.0] * 8)
    buffer.add_episode(line_episode(2, offset=50.0))  # overwrites slot 0 with a 2-step episode
    np.testing.assert_allclose(buffer.tree[np.arange(4)], [5.0**0.6, 5.0**0.6, 0.0, 0.0])
    batches = [buffer.sample(64) for _ in range(20)]
    ep, t = np.concatenate([b.episode for b in batches]), np.concatenate([b.t for b in batches])
    assert ((ep != 0) | (t < 2)).all() and (ep == 0).any()  # no step past the new episode's end
