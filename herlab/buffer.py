"""The ``buffer`` config group: which replay buffer a run uses, its validation and its memory.

The storage itself is :mod:`herlab.replay` (``uniform`` and ``her``), :mod:`herlab.per` and :mod:`herlab.hgr`.
"""

from __future__ import annotations

from typing import Callable, Dict

import numpy as np

from herlab.config import (
    DEFAULT_K,
    DEFAULT_STRATEGY,
    SCHEMAS,
    BufferConfig,
    HGRConfig,
    PERConfig,
    PrioritizedConfig,
    UniformConfig,
    require,
    require_finite,
)
from herlab.env import GoalTask
from herlab.hgr import HGR_ORIGINAL_GOAL, HGR_WEIGHT_NORMS, HindsightGoalRankingBuffer, pairs_per_episode
from herlab.per import NEW_PRIORITIES, PrioritizedReplayBuffer
from herlab.replay import OVERWRITES, ReplayBuffer

# The largest priority exponent: p^alpha of TD errors up to ~50 stays finite in float64 far beyond it, and past it
# sampling is all but greedy already (seed 001 and 002 use 0.6-0.8).
MAX_ALPHA = 10.0
ALPHA_RANGE = f"a number in [0, {MAX_ALPHA:g}] (0: uniform; PER and HGR use 0.6-0.8)"
# The largest k: 1 - 1/(1+k) is already 1 - 1e-6, and larger k only round the relabel probability towards 1.
MAX_K = 1_000_000


def relabel_probability(k: int) -> float:
    """HER's fraction of relabeled samples for k relabeled goals per real one (seed 002: p = 1 - 1/(1+k))."""
    return 1.0 - 1.0 / (1.0 + k)


BufferBuilder = Callable[..., ReplayBuffer]


def _uniform(cfg: BufferConfig, task: GoalTask, capacity: int, strategy: str, k: int, rng,
             total_batches: int) -> ReplayBuffer:
    return ReplayBuffer(task, capacity, strategy, 0.0, rng, cfg.overwrite)


def _her(cfg: BufferConfig, task: GoalTask, capacity: int, strategy: str, k: int, rng,
         total_batches: int) -> ReplayBuffer:
    return ReplayBuffer(task, capacity, strategy, relabel_probability(k), rng, cfg.overwrite)


def _per(cfg: BufferConfig, task: GoalTask, capacity: int, strategy: str, k: int, rng,
         total_batches: int) -> ReplayBuffer:
    return PrioritizedReplayBuffer(task, capacity, strategy, relabel_probability(k), rng, cfg, total_batches)


def _hgr(cfg: BufferConfig, task: GoalTask, capacity: int, strategy: str, k: int, rng,
         total_batches: int) -> ReplayBuffer:
    return HindsightGoalRankingBuffer(task, capacity, strategy, relabel_probability(k), rng, cfg, total_batches)


BUFFERS: Dict[str, BufferBuilder] = {"uniform": _uniform, "her": _her, "per": _per, "hgr": _hgr}


def build_buffer(
    cfg: BufferConfig, task: GoalTask, strategy: str, k: int, rng: np.random.Generator, total_batches: int = 1,
    workers: int = 1,
) -> ReplayBuffer:
    """Build the buffer named by ``cfg.name`` with room for ``workers`` x ``cfg.size`` transitions (each emulated
    baselines worker keeps a replay of its own); ``total_batches`` (the run's gradient steps) sets the length of the
    importance-sampling schedules of prioritized buffers."""
    return BUFFERS[cfg.name](cfg, task, cfg.size * workers, strategy, k, rng, max(1, total_batches))


def check_buffer_config(cfg: BufferConfig, k: int, strategy: str) -> None:
    """Refuse buffer values no type can, and ``k`` or ``strategy`` given to a buffer that relabels nothing."""
    require(cfg.name in BUFFERS and type(cfg) is SCHEMAS["buffer"][cfg.name], "buffer.name", cfg.name,
            f"one of {sorted(BUFFERS)}, chosen as the option (buffer=NAME), not set as a value")
    require(cfg.size >= 1, "buffer.size", cfg.size, "an integer >= 1 (transitions)")
    require(cfg.overwrite in OVERWRITES, "buffer.overwrite", cfg.overwrite, f"one of {list(OVERWRITES)}")
    require(k <= MAX_K, "k", k, f"an integer in [0, {MAX_K}] (relabeled goals per real one)")
    if cfg.name == "her":
        require(k >= 1, "k", k, "an integer >= 1: with k=0 buffer=her relabels no goal; use buffer=uniform for "
                "plain replay")
    if cfg.name == "per" and k == 0:
        require(strategy == DEFAULT_STRATEGY, "strategy", strategy, f"{DEFAULT_STRATEGY!r} (its default): with "
                "k=0 buffer=per relabels no goal, so the strategy is not used")
    if isinstance(cfg, UniformConfig):
        # uniform replay relabels no goal: a sweep over k or strategy would run identical jobs under other names
        why = "buffer=uniform relabels no goal, so it does not use it: leave it at its default"
        require(k == DEFAULT_K, "k", k, f"{DEFAULT_K} ({why}; use buffer=her to relabel)")
        require(strategy == DEFAULT_STRATEGY, "strategy", strategy, f"{DEFAULT_STRATEGY!r} ({why})")
    if isinstance(cfg, PrioritizedConfig):
        require(0.0 <= cfg.alpha <= MAX_ALPHA, "buffer.alpha", cfg.alpha, ALPHA_RANGE)
        require(0.0 <= cfg.beta0 <= 1.0, "buffer.beta0", cfg.beta0, "a number in [0, 1]")
        require_finite(cfg.eps, "buffer.eps", 0.0, inclusive=False)
        default = type(cfg)()
        level = "transitions" if isinstance(cfg, PERConfig) else "episodes"
        require(cfg.alpha != 0 or cfg.beta0 == default.beta0, "buffer.beta0", cfg.beta0,
                f"{default.beta0} (its default) with buffer.alpha=0: {level} are then drawn uniformly and their IS "
                "weights are 1 whatever beta0 is")
    if isinstance(cfg, PERConfig):
        require(cfg.new_priority in NEW_PRIORITIES, "buffer.new_priority", cfg.new_priority,
                f"one of {list(NEW_PRIORITIES)}")
        require(cfg.alpha != 0 or cfg.new_priority == "max", "buffer.new_priority", cfg.new_priority,
                "'max' (its default) with buffer.alpha=0: every priority is then 1, whatever a new one starts at")
        require(cfg.alpha != 0 or cfg.eps == default.eps, "buffer.eps", cfg.eps,
                f"{default.eps} (its default) with buffer.alpha=0: every priority p^0 is then 1, whatever eps adds")
    if isinstance(cfg, HGRConfig):
        require(0.0 <= cfg.alpha_pair <= MAX_ALPHA, "buffer.alpha_pair", cfg.alpha_pair, ALPHA_RANGE)
        require(0.0 <= cfg.beta0_pair <= 1.0, "buffer.beta0_pair", cfg.beta0_pair, "a number in [0, 1]")
        require(cfg.alpha != 0 or cfg.alpha_pair != 0 or cfg.eps == default.eps, "buffer.eps", cfg.eps,
                f"{default.eps} (its default) with buffer.alpha=0 and buffer.alpha_pair=0: no priority is then used")
        # k=0 keeps every sample's original goal; with original_goal=uniform those draw their transition uniformly
        # and update no priority, so nothing is ever ranked: the run is buffer=uniform's, whatever the strategy,
        # alpha, beta0, alpha_pair and beta0_pair say
        require(k != 0 or cfg.original_goal != "uniform", "buffer.original_goal", cfg.original_goal,
                "'pairs' (its default) with k=0: every sample then keeps its original goal, and with 'uniform' none "
                "is ranked or updates a priority (that run is buffer=uniform's)")
        require(strategy != "random" or cfg.alpha_pair == default.alpha_pair, "buffer.alpha_pair", cfg.alpha_pair,
                f"{default.alpha_pair} (its default) with strategy=random: random goals come from the whole buffer, "
                "so no (transition, goal) pair is ranked")
        require(strategy != "random" or cfg.beta0_pair == default.beta0_pair, "buffer.beta0_pair",
                cfg.beta0_pair, f"{default.beta0_pair} (its default) with strategy=random, which ranks no pair")
        require(cfg.alpha_pair != 0 or cfg.beta0_pair == default.beta0_pair, "buffer.beta0_pair", cfg.beta0_pair,
                f"{default.beta0_pair} (its default) with buffer.alpha_pair=0: pairs are then drawn uniformly and "
                "their IS term is 1 whatever beta0_pair is")
        require(cfg.original_goal in HGR_ORIGINAL_GOAL, "buffer.original_goal", cfg.original_goal,
                f"one of {list(HGR_ORIGINAL_GOAL)}")
        require(cfg.weight_norm in HGR_WEIGHT_NORMS, "buffer.weight_norm", cfg.weight_norm,
                f"one of {list(HGR_WEIGHT_NORMS)}")


def memory_bytes(cfg: BufferConfig, task: GoalTask, strategy: str, workers: int = 1) -> int:
    """What the buffer of ``cfg`` allocates for ``task`` and ``workers``, computed without allocating it."""
    T = task.max_steps
    slots = max(1, cfg.size * workers // T)
    per_slot = 4 * ((T + 1) * (task.obs_dim + task.goal_dim) + T * (task.goal_dim + task.action_dim)) + 8
    total = slots * per_slot
    if isinstance(cfg, PERConfig):  # sum and min trees over every transition slot, float64, padded to 2^n
        total += 2 * 8 * 2 * (1 << max(0, (slots * T - 1).bit_length()))
    if isinstance(cfg, HGRConfig):  # one float32 per candidate pair, and two per-slot sums
        total += slots * (4 * pairs_per_episode(strategy, T) + 16)
    return total
