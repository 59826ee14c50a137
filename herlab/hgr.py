"""``buffer=hgr``: hindsight goal ranking (Luu & Yoo 2021; the HGR presentation, seed 001).

Two levels of prioritization:

- episodes: P(n) = p_n^alpha / sum_m p_m^alpha, with p_n the mean priority of episode n's pairs (seed 001 eq. 4),
  kept in a :class:`SumMinTree`;
- within a sampled episode, a (transition j, hindsight goal i) pair: P'(j, i) = p_ji^alpha' / sum over the
  episode's candidate pairs (eq. 3), one vectorized draw for the whole batch;
- IS weight w = (N_e P(n))^-beta * (L P'(j, i))^-beta' divided by the batch maximum (eq. 5), L the number of
  candidate pairs of the episode, beta and beta' annealed linearly to 1 over the run's gradient steps;
- new episodes get the largest priority seen; after a gradient step the sampled pairs get p = |delta| + eps and
  their episodes' priorities are recomputed.

Candidate pairs follow the strategy (goal states indexed as in :mod:`herlab.strategy`, s_0 .. s_L):

- ``future``: goal state i with j+1 <= i <= L, so i = j+1, the transition's own next state, *is* included, as in
  ``strategy=future``: L(L+1)/2 pairs (1,275 for L = 50; the seed's count without it is L(L-1)/2 = 1,225);
- ``episode``: every (j, i) with 1 <= i <= L: L^2 pairs;
- ``final``: one goal per transition (s_L), so a pair is a transition: the pair level ranks the transitions;
- ``random``: goals come from the whole buffer, so no (j, i) priority can be stored: one priority per transition
  (its latest TD error) feeds the episode's mean, and within an episode transitions are drawn uniformly.

k: as in the seed's sampler, a fraction 1/(1+k) of the batch keeps the episode's original goal: those samples draw
the episode by priority and the transition uniformly (their pair term of the IS weight is 1), and their TD errors
update no pair, since an original-goal transition is no (j, i) pair.

Memory: one float32 priority per candidate pair, so for a 1e6-transition buffer of 50-step episodes with
``future``, 20,000 episodes x 1,275 pairs x 4 bytes = 102 MB (``episode``: 2,500 pairs, 200 MB).
"""

from __future__ import annotations

import numpy as np

from herlab.buffer import Draw, GoalBatch, ReplayBuffer
from herlab.per import AnnealedExponent, PrioritizedBuffer
from herlab.segment_tree import SumMinTree


class PairLayout:
    """The candidate (transition j, goal state i) pairs of a slot, for episodes of at most ``max_steps``.

    ``goal[p] = -1`` marks a pair whose goal is not fixed by the layout: s_L of the episode for ``final``, a state
    drawn from the buffer for ``random``.
    """

    def __init__(self, strategy: str, max_steps: int) -> None:
        T = max_steps
        if strategy == "future":
            j, i = np.triu_indices(T + 1, k=1)  # 0 <= j < i <= T
        elif strategy == "episode":
            j, i = np.divmod(np.arange(T * T), T)
            i = i + 1
        elif strategy in ("final", "random"):
            j, i = np.arange(T), np.full(T, -1)
        else:
            raise ValueError(f"hgr has no pair layout for strategy {strategy!r}")
        self.strategy = strategy
        self.transition = j.astype(np.int64)
        self.goal = i.astype(np.int64)
        self.size = len(self.transition)

    def valid(self, length: int) -> np.ndarray:
        """Which pairs exist in an episode of ``length`` transitions."""
        return (self.transition < length) & (self.goal <= length)

    @property
    def ranks_pairs(self) -> bool:
        """Whether pair priorities rank goals within an episode (not for ``random``: its goals are not stored)."""
        return self.strategy != "random"


class HindsightGoalRankingBuffer(PrioritizedBuffer):
    """HGR: episodes in a :class:`SumMinTree` by mean pair priority, pairs within an episode by their priority.

    Takes :class:`PrioritizedBuffer`'s arguments; ``cfg`` also gives ``alpha_pair`` and ``beta0_pair``.
    """

    slot_arrays = ReplayBuffer.slot_arrays + ("pair_mass", "priority_sum", "n_pairs")
    state_fields = PrioritizedBuffer.state_fields + ("episode_tree",)

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.layout = PairLayout(self.strategy_name, self.max_steps)
        self.alpha_pair = self.cfg.alpha_pair
        self.beta_pair = AnnealedExponent(self.cfg.beta0_pair, self.total_batches)
        self.episode_tree = SumMinTree(self.n_slots)
        # Pairs are drawn with mass p^alpha'. Storing the mass itself (not p) spares a power over every candidate
        # pair of every sampled episode; p is recovered for the few pairs an update touches. With alpha' = 0 (or
        # strategy=random) the draw within an episode is uniform and p itself is stored.
        self.uniform_pairs = not (self.layout.ranks_pairs and self.alpha_pair > 0)
        self.stored_exponent = 1.0 if self.uniform_pairs else self.alpha_pair
        self.pair_mass = np.zeros((self.n_slots, self.layout.size), dtype=np.float32)  # 0: no such pair
        self.priority_sum = np.zeros(self.n_slots, dtype=np.float64)  # sum of p over each episode's pairs
        self.n_pairs = np.zeros(self.n_slots, dtype=np.int64)

    def _on_episode_added(self, slot: int) -> None:
        # Overwriting a slot resets every pair priority of the episode that was there.
        valid = self.layout.valid(int(self.lengths[slot]))
        self.pair_mass[slot] = np.where(valid, self.max_priority**self.stored_exponent, 0.0)
        self.n_pairs[slot] = int(valid.sum())
        self.priority_sum[slot] = self.max_priority * self.n_pairs[slot]
        self.episode_tree.update([slot], [self.max_priority**self.alpha])

    @property
    def pair_priority(self) -> np.ndarray:
        """p of every pair slot (0 where no pair exists): a full copy, for inspection."""
        return self.pair_mass.astype(np.float64) ** (1.0 / self.stored_exponent)

    def draw(self, n: int) -> Draw:
        batch_index = self.start_batch()
        beta, beta_pair = self.beta(batch_index), self.beta_pair(batch_index)
        ep = self.episode_tree.sample(n, self.rng)
        episode_probability = self.episode_tree[ep] / self.episode_tree.total
        weight = (self.n_episodes * episode_probability) ** (-beta)  # eq. (5), episode term

        relabeled = self.rng.random(n) < self.relabel_probability
        pair = np.full(n, -1, dtype=np.int64)
        lengths = self.lengths[ep]
        t = (self.rng.random(n) * lengths).astype(np.int64)  # original-goal samples: uniform transition
        goal_episode, goal_state = ep.copy(), t.copy()
        if relabeled.any():
            rows = ep[relabeled]
            chosen, pair_probability = self._draw_pairs(rows)
            pair[relabeled] = chosen
            t[relabeled] = self.layout.transition[chosen]
            goal_state[relabeled] = np.where(self.layout.goal[chosen] >= 0, self.layout.goal[chosen], lengths[relabeled])
            if self.strategy_name == "random":
                goal_episode[relabeled], goal_state[relabeled] = self.strategy(
                    rows, t[relabeled], self.lengths, self.rng, self.sample_transitions
                )
            weight[relabeled] *= (self.n_pairs[rows] * pair_probability) ** (-beta_pair)  # eq. (5), pair term
        weight = weight / weight.max()
        return Draw(ep, t, relabeled, goal_episode, goal_state, weight=weight.astype(np.float32), pair=pair)

    def _draw_pairs(self, rows: np.ndarray):
        """One pair per sampled episode, P'(j, i) ∝ p_ji^alpha' over its candidate pairs (eq. 3), all at once:
        one cumulative sum over the sampled rows laid end to end, one searchsorted for every sample."""
        mass = self.pair_mass[rows]
        if self.uniform_pairs:
            mass = (mass > 0).astype(np.float32)
        flat = np.cumsum(mass, axis=None, dtype=np.float64)
        row_end = flat[self.layout.size - 1 :: self.layout.size]
        row_start = np.concatenate([[0.0], row_end[:-1]])
        row_total = row_end - row_start
        target = row_start + self.rng.random(len(rows)) * row_total
        position = np.searchsorted(flat, target, side="right")
        # Keep each draw inside its own row, and off empty pairs when rounding lands on a boundary.
        position = np.clip(position, np.arange(len(rows)) * self.layout.size, np.arange(1, len(rows) + 1) * self.layout.size - 1)
        chosen = position % self.layout.size
        probability = mass[np.arange(len(rows)), chosen] / row_total
        return chosen, probability

    def update_priorities(self, batch: GoalBatch, td_error: np.ndarray) -> None:
        has_pair = batch.pair >= 0
        if not has_pair.any():
            return
        rows, pairs = batch.episode[has_pair], batch.pair[has_pair]
        priority = self.priorities(td_error[has_pair])
        # A pair drawn twice keeps its last error, as a sequential update would.
        flat = rows * self.layout.size + pairs
        _, last = np.unique(flat[::-1], return_index=True)
        keep = len(flat) - 1 - last
        rows, pairs, priority = rows[keep], pairs[keep], priority[keep]
        old = self.pair_mass[rows, pairs].astype(np.float64) ** (1.0 / self.stored_exponent)
        self.pair_mass[rows, pairs] = priority**self.stored_exponent
        np.add.at(self.priority_sum, rows, priority - old)
        touched = np.unique(rows)
        episode_priority = np.maximum(self.priority_sum[touched], 0.0) / self.n_pairs[touched]
        self.episode_tree.update(touched, episode_priority**self.alpha)

    @property
    def memory_bytes(self) -> int:
        return super().memory_bytes + self.pair_mass.nbytes
