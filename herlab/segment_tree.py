"""A vectorized sum tree with a min tree beside it, shared by the PER and HGR buffers.

Leaves hold non-negative priorities (already raised to alpha). Internal node n holds the sum (and the min) of its
children 2n and 2n+1; the root is node 1. Updates and prefix-sum searches work on a whole batch at once: one pass
per tree level, each a numpy operation over the batch, never a Python loop over samples.
"""

from __future__ import annotations

import numpy as np


class SumMinTree:
    """Sums and minima over ``size`` leaves, for sampling proportional to priority and for the largest IS weight.

    :param size: number of leaves (priorities); empty leaves hold 0 and never count towards the minimum
    """

    def __init__(self, size: int) -> None:
        if size < 1:
            raise ValueError(f"a tree needs at least one leaf, got {size}")
        self.size = size
        self.capacity = 1 << max(0, (size - 1).bit_length())  # leaves padded to a power of two
        self.depth = self.capacity.bit_length() - 1
        self.sums = np.zeros(2 * self.capacity, dtype=np.float64)
        self.mins = np.full(2 * self.capacity, np.inf, dtype=np.float64)

    @property
    def total(self) -> float:
        return float(self.sums[1])

    @property
    def min(self) -> float:
        """Smallest positive leaf (inf when every leaf is empty)."""
        return float(self.mins[1])

    def __getitem__(self, index) -> np.ndarray:
        return self.sums[self.capacity + np.asarray(index)]

    def update(self, index: np.ndarray, value: np.ndarray) -> None:
        """Set leaves ``index`` to ``value`` (0 empties a leaf); with repeated indices the last value wins."""
        index = np.asarray(index, dtype=np.int64).ravel()
        value = np.broadcast_to(np.asarray(value, dtype=np.float64), index.shape)
        if index.size == 0:
            return
        if (index < 0).any() or (index >= self.size).any():
            raise IndexError(f"leaf index out of range [0, {self.size})")
        if (value < 0).any() or not np.isfinite(value).all():
            raise ValueError("priorities must be finite and >= 0")
        # Keep the last occurrence of each index, so repeated indices behave like sequential assignment.
        reversed_unique, first_in_reversed = np.unique(index[::-1], return_index=True)
        value = value[::-1][first_in_reversed]
        node = reversed_unique + self.capacity
        self.sums[node] = value
        self.mins[node] = np.where(value > 0, value, np.inf)
        for _ in range(self.depth):
            node = np.unique(node >> 1)
            left, right = 2 * node, 2 * node + 1
            self.sums[node] = self.sums[left] + self.sums[right]
            self.mins[node] = np.minimum(self.mins[left], self.mins[right])

    def find_prefix_sum(self, mass: np.ndarray) -> np.ndarray:
        """For each ``mass`` in [0, total), the leaf i with sum(leaves < i) <= mass < sum(leaves <= i)."""
        mass = np.array(mass, dtype=np.float64, copy=True)
        node = np.ones(mass.shape, dtype=np.int64)
        for _ in range(self.depth):
            left = 2 * node
            go_right = mass >= self.sums[left]
            mass -= np.where(go_right, self.sums[left], 0.0)
            node = left + go_right
        leaf = node - self.capacity
        # Rounding can push a search past the last positive leaf; step back to it.
        empty = self.sums[node] <= 0
        if empty.any():
            positive = np.flatnonzero(self.sums[self.capacity : self.capacity + self.size] > 0)
            leaf[empty] = positive[np.clip(np.searchsorted(positive, leaf[empty]) - 1, 0, len(positive) - 1)]
        return leaf

    def sample(self, n: int, rng: np.random.Generator) -> np.ndarray:
        """``n`` leaves drawn with probability proportional to their value, stratified over n equal segments of
        the total mass (as in Schaul et al. 2015)."""
        if self.total <= 0:
            raise RuntimeError("cannot sample from a tree whose priorities are all zero")
        mass = (np.arange(n) + rng.random(n)) * (self.total / n)
        return self.find_prefix_sum(np.minimum(mass, np.nextafter(self.total, 0)))
