"""The ``strategy`` config group: which achieved goal a relabeled transition gets (HER paper, seed 000, §4.5).

An episode of length L visits states s_0 ... s_L; transition t goes from s_t to s_{t+1}. A strategy picks, for each
relabeled transition (episode ``ep``, step ``t``), the state whose achieved goal m(s) becomes the new goal:

- ``final``:   s_L, the episode's last state;
- ``future``:  s_i with t+1 <= i <= L, uniformly. This *includes* s_{t+1}, the transition's own next state (whose
  relabeled reward is then always 0), exactly as OpenAI baselines' ``future_t = t + 1 + U[0, T - t)`` over the
  achieved goals of states and as SB3's ``HerReplayBuffer``;
- ``episode``: s_i with 1 <= i <= L, uniformly: any state the episode's transitions reached;
- ``random``:  the next state of a transition drawn uniformly from the whole buffer.

Each function is vectorized over the batch and returns ``(goal_episode, goal_state)`` index arrays.
"""

from __future__ import annotations

from typing import Callable, Dict, Tuple

import numpy as np

from herlab.config import StrategyConfig, require

IndexPair = Tuple[np.ndarray, np.ndarray]
# sample_transitions(n) -> (episode, t): n transitions drawn uniformly from the whole buffer
TransitionSampler = Callable[[int], IndexPair]


def final(ep: np.ndarray, t: np.ndarray, lengths: np.ndarray, rng: np.random.Generator, _: TransitionSampler):
    return ep, lengths[ep]


def future(ep: np.ndarray, t: np.ndarray, lengths: np.ndarray, rng: np.random.Generator, _: TransitionSampler):
    remaining = lengths[ep] - t  # states t+1 .. L: L - t choices, at least 1
    return ep, t + 1 + (rng.random(len(ep)) * remaining).astype(np.int64)


def episode(ep: np.ndarray, t: np.ndarray, lengths: np.ndarray, rng: np.random.Generator, _: TransitionSampler):
    return ep, 1 + (rng.random(len(ep)) * lengths[ep]).astype(np.int64)


def random(ep: np.ndarray, t: np.ndarray, lengths: np.ndarray, rng: np.random.Generator, sample: TransitionSampler):
    goal_ep, goal_t = sample(len(ep))
    return goal_ep, goal_t + 1


GoalStrategy = Callable[[np.ndarray, np.ndarray, np.ndarray, np.random.Generator, TransitionSampler], IndexPair]

STRATEGIES: Dict[str, GoalStrategy] = {"final": final, "future": future, "episode": episode, "random": random}


def check_strategy_config(cfg: StrategyConfig) -> None:
    require(cfg.name in STRATEGIES, "strategy.name", cfg.name, f"one of {sorted(STRATEGIES)}")
