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

from herlab.config import GaussianNoiseConfig, NoiseConfig, OUNoiseConfig, require, require_finite

class StationaryOUNoise(OrnsteinUhlenbeckActionNoise):
    """SB3's Ornstein-Uhlenbeck process, scaled so that its std is ``sigma`` at every step of every episode.

    SB3's process is x_{n+1} = a x_n + s sqrt(dt) N(0, 1) with a = 1 - theta dt; started at 0 its std grows as
    s sqrt(dt (1 - a^(2n)) / (1 - a^2)) (with SB3's s = 0.2, theta = 0.15, dt = 0.01: 0.02 at step 1, 0.14 at step
    50). Its stationary std is s sqrt(dt / (1 - a^2)); here s = sigma sqrt((1 - a^2) / dt), so that std is ``sigma``,
    and each episode starts from the stationary law N(0, sigma^2): every step then has std ``sigma`` exactly, like
    the Gaussian noise, and only the correlation between steps (a per step) differs.
    """

    def __init__(self, sigma: float, theta: float, dt: float, dim: int) -> None:
        decay = 1.0 - theta * dt
        diffusion = sigma * np.sqrt((1.0 - decay**2) / dt)
        self.stationary_std = sigma
        super().__init__(np.zeros(dim), diffusion * np.ones(dim), theta=theta, dt=dt)

    def reset(self) -> None:
        # SB3's process draws from numpy's global RNG, seeded per run; the start does too
        self.noise_prev = self.stationary_std * np.random.normal(size=self._mu.shape)


def _ou(cfg: OUNoiseConfig, dim: int) -> ActionNoise:
    if cfg.parameterization == "sb3":
        return OrnsteinUhlenbeckActionNoise(np.zeros(dim), cfg.sigma * np.ones(dim), theta=cfg.theta, dt=cfg.dt)
    return StationaryOUNoise(cfg.sigma, cfg.theta, cfg.dt, dim)


NoiseBuilder = Callable[[NoiseConfig, int], Optional[ActionNoise]]

NOISES: Dict[str, NoiseBuilder] = {
    "gaussian": lambda cfg, dim: NormalActionNoise(np.zeros(dim), cfg.sigma * np.ones(dim)),
    "ou": _ou,
    "none": lambda cfg, dim: None,
}
OU_PARAMETERIZATIONS = ("stationary", "sb3")


def check_noise_config(cfg: NoiseConfig, discrete: bool) -> None:
    """Refuse noise values that no type can; ``discrete``: the algorithm acts in discrete actions (DQN)."""
    require(cfg.name in NOISES, "noise.name", cfg.name, f"one of {sorted(NOISES)}, chosen as the option (noise=NAME)")
    require(0.0 <= cfg.random_eps <= 1.0, "noise.random_eps", cfg.random_eps, "a number in [0, 1]")
    if discrete:
        require(cfg.name == "none", "noise", cfg.name,
                "'none' with algo=dqn (discrete actions take no action noise; noise.random_eps is DQN's epsilon)")
    if isinstance(cfg, (GaussianNoiseConfig, OUNoiseConfig)):
        require_finite(cfg.sigma, "noise.sigma", 0.0)
    if isinstance(cfg, OUNoiseConfig):
        require(cfg.parameterization in OU_PARAMETERIZATIONS, "noise.parameterization", cfg.parameterization,
                f"one of {list(OU_PARAMETERIZATIONS)}")
        require_finite(cfg.dt, "noise.dt", 0.0, inclusive=False)
        require_finite(cfg.theta, "noise.theta", 0.0)
        if cfg.parameterization == "stationary":
            # a stationary law exists only for 0 < 1 - theta dt < 1
            require(0.0 < cfg.theta * cfg.dt < 1.0, "noise.theta", cfg.theta,
                    f"a number with 0 < theta * dt < 1 (dt={cfg.dt}) for parameterization=stationary, or "
                    "noise.parameterization=sb3")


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
        """Called when the envs start new episodes: OU processes restart (SB3's at 0, ``stationary``'s from its law)."""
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
