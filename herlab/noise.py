"""The ``noise`` config group: exploration around a deterministic policy.

The behaviour policy of the HER paper's code: with probability ``random_eps`` take a uniform random action,
otherwise the policy's action plus noise, clipped to the action bounds. The noise processes are SB3's
(``NormalActionNoise``, ``OrnsteinUhlenbeckActionNoise``); ``none`` adds nothing. For DQN only ``none`` applies and
``random_eps`` is epsilon of epsilon-greedy.
"""

from __future__ import annotations

from typing import Callable, Dict, Optional

import numpy as np
from stable_baselines3.common.noise import ActionNoise, NormalActionNoise, OrnsteinUhlenbeckActionNoise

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
    """Turns the policy's action into the behaviour policy's action.

    :param cfg: the noise config
    :param action_dim: size of a continuous action, or the number of discrete actions
    :param discrete: discrete actions (epsilon-greedy) or a Box in [-1, 1]
    :param rng: the run's numpy generator (SB3's noise processes draw from numpy's global RNG, seeded per run)
    """

    def __init__(self, cfg: NoiseConfig, action_dim: int, discrete: bool, rng: np.random.Generator) -> None:
        self.random_eps = cfg.random_eps
        self.action_dim = action_dim
        self.discrete = discrete
        self.rng = rng
        self.noise = NOISES[cfg.name](cfg, action_dim)

    def reset(self) -> None:
        """Called at every episode start (the OU process restarts from its mean)."""
        if self.noise is not None:
            self.noise.reset()

    def __call__(self, action: np.ndarray) -> np.ndarray:
        if self.discrete:
            if self.rng.random() < self.random_eps:
                return np.asarray(self.rng.integers(self.action_dim))
            return action
        if self.noise is not None:
            action = np.clip(action + self.noise(), -1.0, 1.0)
        if self.rng.random() < self.random_eps:
            action = self.rng.uniform(-1.0, 1.0, size=self.action_dim)
        return action.astype(np.float32)
