"""``buffer=per``: proportional prioritized replay over transitions (Schaul et al. 2015), with HER relabeling.

The HER+PER report (seed 002): transitions are sampled with P(i) = p_i^alpha / sum_k p_k^alpha, p_i = |delta_i| + eps;
a new transition gets the largest priority seen so far (``buffer.new_priority=max``: Schaul et al.'s algorithm, the
report's Figure 2) or its own |delta| under the networks that collected it, with the goal it pursued
(``buffer.new_priority=td``: the report's section 6.1); the IS weight is w_i = (N P(i))^-beta / max_j w_j, where the
maximum is over the whole buffer (the smallest P, from the min tree); beta goes linearly from beta0 to 1 over the
run's gradient steps. The sampled transition's goal is then relabeled as in ``her``; the TD error of that relabeled
transition updates the transition's priority.
"""

from __future__ import annotations

import numpy as np
from stable_baselines3.common.utils import LinearSchedule

from herlab.replay import Draw, GoalBatch, ReplayBuffer
from herlab.config import BufferConfig
from herlab.env import GoalTask
from herlab.segment_tree import SumMinTree


# buffer.new_priority (herlab.config.PERConfig)
NEW_PRIORITIES = ("max", "td")


class AnnealedExponent:
    """beta(step) linear from beta0 at the first batch to 1 at ``total_steps`` batches, then 1."""

    def __init__(self, beta0: float, total_steps: int) -> None:
        self.schedule = LinearSchedule(beta0, 1.0, end_fraction=1.0)  # SB3's: takes progress_remaining, 1 -> 0
        self.total_steps = max(1, total_steps)

    def __call__(self, step: int) -> float:
        return float(self.schedule(max(0.0, 1.0 - step / self.total_steps)))


class PrioritizedBuffer(ReplayBuffer):
    """What PER and HGR share: alpha and eps, beta annealed over the run's batches, the largest priority seen
    (given to new data) and the count of batches sampled.

    :param cfg: ``alpha``, ``beta0``, ``eps`` (and HGR's pair values)
    :param total_batches: gradient steps of the run, over which beta reaches 1
    """

    state_fields = ReplayBuffer.state_fields + ("max_priority", "batches_sampled")
    prioritized = True

    def __init__(
        self,
        task: GoalTask,
        capacity: int,
        strategy: str,
        relabel_probability: float,
        rng: np.random.Generator,
        cfg: BufferConfig,
        total_batches: int,
    ) -> None:
        super().__init__(task, capacity, strategy, relabel_probability, rng, cfg.overwrite)
        self.cfg, self.total_batches = cfg, total_batches
        self.alpha, self.eps = cfg.alpha, cfg.eps
        self.beta = AnnealedExponent(cfg.beta0, total_batches)
        self.max_priority = 1.0  # largest p = |delta| + eps seen
        self.batches_sampled = 0

    def start_batch(self) -> int:
        """Count a batch; returns its index for the beta schedules. Refuses an empty buffer."""
        self.require_transitions()
        self.batches_sampled += 1
        return self.batches_sampled - 1

    def priorities(self, td_error: np.ndarray) -> np.ndarray:
        """p = |delta| + eps, remembering the largest."""
        priority = np.abs(td_error).astype(np.float64) + self.eps
        self.max_priority = max(self.max_priority, float(priority.max()))
        return priority


class PrioritizedReplayBuffer(PrioritizedBuffer):
    """PER over transitions (slot, t), leaf ``slot * max_steps + t`` of one :class:`SumMinTree`."""

    state_fields = PrioritizedBuffer.state_fields + ("tree",)

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.tree = SumMinTree(self.n_slots * self.max_steps)

    def _on_episode_added(self, slot: int) -> None:
        # The slot's old transitions are gone: its leaves get max priority for the new steps, 0 past its end.
        first = slot * self.max_steps
        leaves = np.arange(first, first + self.max_steps)
        values = np.where(np.arange(self.max_steps) < self.lengths[slot], self.max_priority**self.alpha, 0.0)
        self.tree.update(leaves, values)

    def draw(self, n: int) -> Draw:
        beta = self.beta(self.start_batch())
        leaf = self.tree.sample(n, self.rng)
        ep, t = np.divmod(leaf, self.max_steps)
        probability = self.tree[leaf] / self.tree.total
        smallest = self.tree.min / self.tree.total
        # w_i = (N P(i))^-beta / max_j (N P(j))^-beta = (P(i) / P_min)^-beta
        weight = (probability / smallest) ** (-beta)
        relabeled, goal_episode, goal_state = self.relabel(ep, t)
        return Draw(ep, t, relabeled, goal_episode, goal_state, weight=weight.astype(np.float32))

    def update_priorities(self, batch: GoalBatch, td_error: np.ndarray) -> None:
        self.tree.update(batch.episode * self.max_steps + batch.t, self.priorities(td_error) ** self.alpha)

    @property
    def new_priority_from_td(self) -> bool:
        """``buffer.new_priority=td``: the trainer gives each new episode's transitions their own |delta|."""
        return self.cfg.new_priority == "td"

    def set_episode_priorities(self, slot: int, td_error: np.ndarray) -> None:
        """The stored episode in ``slot`` gets p = |delta| + eps for its transitions, in step order."""
        if len(td_error) != self.lengths[slot]:
            raise ValueError(f"{len(td_error)} TD errors for an episode of {self.lengths[slot]} steps")
        leaves = slot * self.max_steps + np.arange(self.lengths[slot])
        self.tree.update(leaves, self.priorities(td_error) ** self.alpha)
