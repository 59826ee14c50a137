"""Observation and goal normalization as OpenAI baselines' HER does it: running statistics with clipping, and the
transitions that feed them (``algo.normalizer_update``)."""

from __future__ import annotations

import numpy as np

from herlab.config import AlgoConfig
from herlab.replay import Episode, ReplayBuffer


class Normalizer:
    """Running mean/std of a vector, kept as OpenAI baselines' HER normalizer keeps it: sums of x and x^2 and a
    count that starts at 1 (a pseudo-observation at 0), mean = sum / count, std = sqrt(max(eps^2, sumsq / count -
    mean^2)); applied as clip((x - mean) / std, -clip, clip). Before its first update it is the identity before
    clipping (mean 0, std 1): baselines' mean and std variables start at 0 and 1 and take the sums' values only at
    the first ``recompute_stats``, after the first stored episodes (SB3's ``RunningMeanStd`` also starts at std 1,
    with a count of 1e-4).

    ``workers``: baselines' N MPI workers each keep these sums over their own episodes and average them (sum,
    sum of squares and count) over the workers at every ``recompute_stats``. herlab's one normalizer sees all N
    workers' rows, so it adds 1/N of their sums and count: the average of the workers' sums, whatever split of the
    rows among them (the pseudo-observation keeps baselines' weight, 1 against each worker's count)."""

    def __init__(self, size: int, eps: float, clip: float, enabled: bool = True, workers: int = 1) -> None:
        self.eps, self.clip, self.enabled, self.workers = eps, clip, enabled, workers
        self.sum = np.zeros(size)
        self.sumsq = np.zeros(size)
        self.count = 1.0

    @property
    def updated(self) -> bool:
        """Whether any rows have been folded in (the count grows only then)."""
        return self.count > 1.0

    @property
    def mean(self) -> np.ndarray:
        return self.sum / self.count if self.updated else np.zeros_like(self.sum)

    @property
    def std(self) -> np.ndarray:
        if not self.updated:
            return np.ones_like(self.sum)
        return np.sqrt(np.maximum(self.eps**2, self.sumsq / self.count - (self.sum / self.count) ** 2))

    def update(self, x: np.ndarray) -> None:
        if self.enabled:
            rows = x.reshape(-1, self.sum.shape[0]).astype(np.float64)
            self.sum += rows.sum(axis=0) / self.workers
            self.sumsq += np.square(rows).sum(axis=0) / self.workers
            self.count += len(rows) / self.workers

    def __call__(self, x: np.ndarray) -> np.ndarray:
        if not self.enabled:
            return x.astype(np.float32)
        return np.clip((x - self.mean) / self.std, -self.clip, self.clip).astype(np.float32)

    def state_dict(self) -> dict:
        return {"sum": self.sum.copy(), "sumsq": self.sumsq.copy(), "count": self.count}

    def load_state_dict(self, state: dict) -> None:
        self.sum, self.sumsq, self.count = state["sum"].copy(), state["sumsq"].copy(), float(state["count"])


# How the normalizer learns its statistics from a new episode (algo.normalizer_update).
NORMALIZER_UPDATES = ("relabeled", "episode")


class ObsGoalNormalizer:
    """Clips raw observations and goals, normalizes each with its own statistics, and concatenates them.

    ``normalizer_update=relabeled`` (OpenAI baselines' ``_update_normalizer``): after an episode is stored, as many
    transitions as it has are drawn from it with the buffer's own relabeling, and the statistics take their states
    s_t and their goals, so the goal statistics follow k and the strategy the learner will see. ``episode``: the
    episode's states s_0..s_L, and as goals both its desired goals and its achieved ones. ``workers``: see
    :class:`Normalizer`.
    """

    def __init__(self, obs_dim: int, goal_dim: int, cfg: AlgoConfig, workers: int = 1) -> None:
        self.clip_obs = cfg.clip_obs
        self.rule = cfg.normalizer_update
        self.obs = Normalizer(obs_dim, cfg.norm_eps, cfg.norm_clip, cfg.normalize, workers)
        self.goal = Normalizer(goal_dim, cfg.norm_eps, cfg.norm_clip, cfg.normalize, workers)

    def update(self, episode: Episode, replay: ReplayBuffer, slot: int) -> None:
        """Fold in the episode just stored in ``replay``'s ``slot``."""
        if self.rule == "relabeled":
            observation, goal = replay.relabeled_sample(slot, episode.length)
        else:
            observation = episode.observation
            goal = np.concatenate([episode.desired_goal, episode.achieved_goal[1:]])
        self.obs.update(np.clip(observation, -self.clip_obs, self.clip_obs))
        self.goal.update(np.clip(goal, -self.clip_obs, self.clip_obs))

    def __call__(self, observation: np.ndarray, goal: np.ndarray) -> np.ndarray:
        c = self.clip_obs
        return np.concatenate([self.obs(np.clip(observation, -c, c)), self.goal(np.clip(goal, -c, c))], axis=-1)

    def state_dict(self) -> dict:
        return {"obs": self.obs.state_dict(), "goal": self.goal.state_dict()}

    def load_state_dict(self, state: dict) -> None:
        self.obs.load_state_dict(state["obs"])
        self.goal.load_state_dict(state["goal"])
