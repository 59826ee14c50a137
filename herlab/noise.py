"""The ``noise`` config group: exploration around a deterministic policy.

The behaviour policy of the HER paper's code: with probability ``random_eps`` take a uniform random action,
otherwise the policy's action plus noise, clipped to the action bounds. The noise processes are SB3's
(``NormalActionNoise``, ``OrnsteinUhlenbeckActionNoise``); ``none`` adds nothing. For DQN only ``none`` applies and
``random_eps`` is epsilon of epsilon-greedy.
"""

from __future__ import annotations

from typing import Callable, Dict, Optional

import numpy as np
from stable_baselines3.common.noise import (
    ActionNoise,
    NormalActionNoise,
    OrnsteinUhlenbeckActionNoise,
    VectorizedActionNoise,
)

from herlab.config import NoiseConfig

NoiseBuilder = Callable[[NoiseConfig, int], Optional[ActionNoise]]

NOISES: Dict[str, NoiseBuilder] = {
    "gaussian": lambda cfg, dim: NormalActionNoise(np.zeros(dim), cfg.sigma * np.ones(dim)),
    "ou": lambda cfg, dim: OrnsteinUhlenbeckActionNoise(
        np.zeros(dim), cfg.sigma * np.ones(dim), theta=cfg.theta, dt=cfg.dt
    ),
    "none": lambda cfg, dim: None,
}


class Exploration:
    """Turns the policy's actions for a batch of envs into the behaviour policy's actions.

    :param cfg: the noise config
    :param action_dim: size of a continuous action, or the number of discrete actions
    :param discrete: discrete actions (epsilon-greedy) or a Box in [-1, 1]
    :param rng: the run's numpy generator (SB3's noise processes draw from numpy's global RNG, seeded per run)
    :param n_envs: envs acting together; each has its own noise process
    """

    def __init__(
        self, cfg: NoiseConfig, action_dim: int, discrete: bool, rng: np.random.Generator, n_envs: int = 1
    ) -> None:
        self.random_eps = cfg.random_eps
        self.action_dim = action_dim
        self.discrete = discrete
        self.rng = rng
        base = NOISES[cfg.name](cfg, action_dim)
        self.noise = None if base is None else VectorizedActionNoise(base, n_envs)

    def reset(self) -> None:
        """Called when the envs start new episodes (the OU processes restart from their mean)."""
        if self.noise is not None:
            self.noise.reset()

    def __call__(self, action: np.ndarray) -> np.ndarray:
        """``action``: (n_envs,) discrete actions or (n_envs, action_dim) continuous ones."""
        n = len(action)
        take_random = self.rng.random(n) < self.random_eps
        if self.discrete:
            return np.where(take_random, self.rng.integers(self.action_dim, size=n), action)
        if self.noise is not None:
            action = np.clip(action + self.noise(), -1.0, 1.0)
        random_action = self.rng.uniform(-1.0, 1.0, size=(n, self.action_dim))
        return np.where(take_random[:, None], random_action, action).astype(np.float32)
