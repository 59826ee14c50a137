"""The sum/min tree under random update sequences (hypothesis), and its prefix-sum search."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import stats

from herlab.segment_tree import SumMinTree

# Priorities are 0 (an empty leaf) or at least eps^alpha (1e-6^0.6 > 1e-4) in herlab; denormal floats are not.
priority = st.one_of(st.just(0.0), st.floats(1e-6, 100.0))
updates = st.lists(st.tuples(st.integers(0, 36), priority), min_size=1, max_size=60)


@settings(max_examples=200, deadline=None)
@given(size=st.integers(1, 37), batches=st.lists(updates, min_size=1, max_size=5))
def test_invariants_under_random_updates(size, batches):
    tree = SumMinTree(size)
    leaves = np.zeros(size)
    for batch in batches:
        index = np.array([i % size for i, _ in batch])
        value = np.array([v for _, v in batch])
        tree.update(index, value)
        for i, v in zip(index, value):  # sequential assignment: the last value wins
            leaves[i] = v
        assert tree.total == pytest.approx(leaves.sum(), rel=1e-12, abs=1e-12)
        positive = leaves[leaves > 0]
        assert tree.min == (positive.min() if len(positive) else np.inf)
        np.testing.assert_array_equal(tree[np.arange(size)], leaves)
        # every internal node is the sum / min of its children
        internal = np.arange(1, tree.capacity)
        np.testing.assert_allclose(tree.sums[internal], tree.sums[2 * internal] + tree.sums[2 * internal + 1])
        np.testing.assert_array_equal(tree.mins[internal], np.minimum(tree.mins[2 * internal], tree.mins[2 * internal + 1]))
        if leaves.sum() > 0:
            cumulative = np.cumsum(leaves)
            mass = np.linspace(0, leaves.sum(), 50, endpoint=False)
            found = tree.find_prefix_sum(mass)
            assert (leaves[found] > 0).all()
            expected = np.searchsorted(cumulative, mass, side="right")
            np.testing.assert_array_equal(found, expected)


def test_sampling_frequencies_match_priorities():
    tree = SumMinTree(6)
    priorities = np.array([1.0, 0.0, 3.0, 0.5, 2.5, 3.0])
    tree.update(np.arange(6), priorities)
    rng = np.random.default_rng(0)
    drawn = np.concatenate([tree.sample(256, rng) for _ in range(200)])
    counts = np.bincount(drawn, minlength=6)
    assert counts[1] == 0
    positive = priorities > 0
    expected = priorities[positive] / priorities.sum() * len(drawn)
    assert stats.chisquare(counts[positive], expected).pvalue > 1e-3


def test_bad_updates_are_refused():
    tree = SumMinTree(4)
    with pytest.raises(IndexError):
        tree.update([4], [1.0])
    with pytest.raises(ValueError):
        tree.update([0], [-1.0])
    with pytest.raises(RuntimeError):
        tree.sample(3, np.random.default_rng(0))
