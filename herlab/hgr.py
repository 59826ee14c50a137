"""``buffer=hgr``: hindsight goal ranking (Luu & Yoo 2021; the HGR presentation, seed 001).

Two levels of prioritization, equations numbered as in seed 001:

- within an episode, a (transition j, hindsight goal i) pair: P'(j, i) = p_ji^alpha' / sum of p^alpha' over the
  episode's candidate pairs (eq. 3), one vectorized draw for the whole batch;
- episodes: P(n) = p_n^alpha / sum_m p_m^alpha, with p_n the mean priority of episode n's pairs (eq. 4), kept in a
  :class:`SumMinTree`;
- IS weight w = (N_e P(n))^-beta * (L_n P'(j, i))^-beta' (eq. 5), N_e the stored episodes, L_n the candidate pairs
  of episode n, beta and beta' annealed linearly to 1 over the run's gradient steps; then normalized by
  ``buffer.weight_norm``:

  - ``batch`` (default, seed 001): w divided by the batch's largest w;
  - ``global`` (the authors' ``global_norm``, their setting for Push and Slide): each level divided by the largest
    weight it can take, and no batch maximum. Episode level: (N_e P_min)^-beta, P_min from the episode tree's min,
    so (P(n) / P_min)^-beta. Pair level, as the authors' ``_encode_sample`` does it: per sampled episode, the
    weight of its least likely pair, (L_n P'_min(n))^-beta', so (P'(j, i) / P'_min(n))^-beta'. Both terms are <= 1.

- new episodes get the largest priority seen; after a gradient step each sampled pair gets p = |delta| + eps and its
  episode's priority (the mean) is recomputed.

k: a fraction 1/(1+k) of the batch keeps the episode's original desired goal. ``buffer.original_goal`` says what
those samples are:

- ``pairs`` (default, the authors' code): every sample draws its episode by priority and a (j, i) pair by P'; an
  original-goal sample uses t = j of its pair with the desired goal the episode was collected with, carries the pair
  term of eq. 5 and sends its TD error to that pair like any other sample (so with k = 0 priorities still learn);
- ``uniform``: original-goal samples draw the episode by priority and the transition uniformly; their pair term is 1
  and their TD errors update nothing, since an original-goal transition is no (j, i) pair.

Candidate pairs follow the strategy (goal states indexed as in :mod:`herlab.strategy`, s_0 .. s_L):

- ``future``: goal state i with j+1 <= i <= L, so i = j+1, the transition's own next state, *is* included, as in
  ``strategy=future`` and in the authors' lookup table: L(L+1)/2 pairs (1,275 for L = 50; the seed's count without
  it is L(L-1)/2 = 1,225);
- ``episode``: every (j, i) with 1 <= i <= L: L^2 pairs;
- ``final``: one goal per transition (s_L), so a pair is a transition: the pair level ranks the transitions;
- ``random``: goals come from the whole buffer, so no (j, i) priority can be stored: one priority per transition
  (its latest TD error) feeds the episode's mean, and within an episode transitions are drawn uniformly.

The authors' code: github.com/tunglm2203/hgr, baselines/baselines/her/replay_buffer.py (PrioritizedReplayBuffer:
``sample``, ``_encode_sample``, ``update_priorities``). Where herlab differs from it: with ``weight_norm=batch``
their pair term uses the pair's mass p^alpha' in place of P'(j, i) = p^alpha' / sum (the sum cancels under
``global``, not under the batch maximum); herlab follows eq. 5. Their ddpg.py anneals beta' on beta's own schedule
(their beta0' is unused); herlab keeps ``beta0_pair``.

Memory: one float32 priority per candidate pair, so for a 1e6-transition buffer of 50-step episodes with
``future``, 20,000 episodes x 1,275 pairs x 4 bytes = 102 MB (``episode``: 2,500 pairs, 200 MB).
"""

from __future__ import annotations

import numpy as np

from herlab.replay import Draw, GoalBatch, ReplayBuffer
from herlab.per import AnnealedExponent, PrioritizedBuffer
from herlab.segment_tree import SumMinTree


# buffer.original_goal and buffer.weight_norm (herlab.config.HGRConfig)
HGR_ORIGINAL_GOAL = ("pairs", "uniform")
HGR_WEIGHT_NORMS = ("batch", "global")


def pairs_per_episode(strategy: str, max_steps: int) -> int:
    """Candidate (transition, goal) pairs of an episode of ``max_steps`` transitions (the pair array's width)."""
    T = max_steps
    return {"future": T * (T + 1) // 2, "episode": T * T}.get(strategy, T)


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

    Takes :class:`PrioritizedBuffer`'s arguments; ``cfg`` (:class:`herlab.config.HGRConfig`) also gives
    ``alpha_pair``, ``beta0_pair``, ``original_goal`` and ``weight_norm``.
    """

    slot_arrays = ReplayBuffer.slot_arrays + ("pair_mass", "priority_sum", "n_pairs")
    state_fields = PrioritizedBuffer.state_fields + ("episode_tree",)

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.layout = PairLayout(self.strategy_name, self.max_steps)
        self.alpha_pair = self.cfg.alpha_pair
        self.beta_pair = AnnealedExponent(self.cfg.beta0_pair, self.total_batches)
        # pairs: every sample's transition comes from a ranked pair; uniform: only the relabeled samples'
        self.every_sample_ranked = self.cfg.original_goal == "pairs"
        self.global_norm = self.cfg.weight_norm == "global"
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
        ep = self.episode_tree.sample(n, self.rng)  # eq. (4)
        lengths = self.lengths[ep]
        relabeled = self.rng.random(n) < self.relabel_probability
        ranked = np.ones(n, dtype=bool) if self.every_sample_ranked else relabeled  # relabeled is always ranked

        pair = np.full(n, -1, dtype=np.int64)
        t = np.zeros(n, dtype=np.int64)
        pair_weight = np.ones(n)  # 1 for a sample whose transition was drawn uniformly
        if ranked.any():
            rows = ep[ranked]
            chosen, probability, least_probable = self._draw_pairs(rows)  # eq. (3)
            pair[ranked] = chosen
            t[ranked] = self.layout.transition[chosen]
            if self.global_norm:  # (L P')^-beta' over its largest value in the episode, (L P'_min)^-beta'
                pair_weight[ranked] = (probability / least_probable) ** (-beta_pair)
            else:
                pair_weight[ranked] = (self.n_pairs[rows] * probability) ** (-beta_pair)  # eq. (5), pair term
        unranked = ~ranked
        if unranked.any():  # original_goal=uniform: a uniform transition of the episode
            t[unranked] = (self.rng.random(int(unranked.sum())) * lengths[unranked]).astype(np.int64)

        # Samples that keep the original goal carry their own (episode, t) as placeholders (see ReplayBuffer.relabel).
        goal_episode, goal_state = ep.copy(), t.copy()
        if relabeled.any():
            goal = self.layout.goal[pair[relabeled]]
            goal_state[relabeled] = np.where(goal >= 0, goal, lengths[relabeled])  # -1: s_L of the episode (final)
            if self.strategy_name == "random":
                goal_episode[relabeled], goal_state[relabeled] = self.strategy(
                    ep[relabeled], t[relabeled], self.lengths, self.rng, self.sample_transitions
                )

        episode_probability = self.episode_tree[ep] / self.episode_tree.total
        if self.global_norm:  # (N_e P)^-beta over its largest value in the buffer, (N_e P_min)^-beta
            smallest = self.episode_tree.min / self.episode_tree.total
            weight = (episode_probability / smallest) ** (-beta) * pair_weight
        else:
            weight = (self.n_episodes * episode_probability) ** (-beta) * pair_weight  # eq. (5)
            weight = weight / weight.max()
        return Draw(ep, t, relabeled, goal_episode, goal_state, weight=weight.astype(np.float32), pair=pair)

    def _draw_pairs(self, rows: np.ndarray):
        """One pair per sampled episode, P'(j, i) ∝ p_ji^alpha' over its candidate pairs (eq. 3), all at once:
        one cumulative sum over the sampled rows laid end to end, one searchsorted for every sample.

        Returns the chosen pair of each row, its probability P', and (for ``weight_norm=global``, else None) the
        smallest P' among the row's candidate pairs."""
        mass = self.pair_mass[rows]
        if self.uniform_pairs:
            mass = (mass > 0).astype(np.float32)
        flat = np.cumsum(mass, axis=None, dtype=np.float64)
        row_end = flat[self.layout.size - 1 :: self.layout.size]
        row_start = np.concatenate([[0.0], row_end[:-1]])
        row_total = row_end - row_start
        target = row_start + self.rng.random(len(rows)) * row_total
        # Rounding may put a target on its row's end, past the row's last pair with mass: keep it just below.
        target = np.minimum(target, np.nextafter(row_end, -np.inf))
        position = np.searchsorted(flat, target, side="right")
        # Keep each draw inside its own row.
        first = np.arange(len(rows)) * self.layout.size
        position = np.clip(position, first, first + self.layout.size - 1)
        chosen = position % self.layout.size
        probability = mass[np.arange(len(rows)), chosen] / row_total
        least_probable = None
        if self.global_norm:  # a pass over the rows only when it is needed
            least_probable = np.where(mass > 0, mass, np.inf).min(axis=1) / row_total
        return chosen, probability, least_probable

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
