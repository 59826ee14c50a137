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
