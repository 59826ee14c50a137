"""Exploration: Gaussian and OU noise around the policy, uniform random actions with probability random_eps."""

from __future__ import annotations

import numpy as np
import pytest

from herlab.config import NoiseConfig
from herlab.noise import NOISES, Exploration


def explore(name: str, random_eps: float, n: int = 5000, action=None, discrete=False, dim=4, **kwargs):
    np.random.seed(0)  # SB3's noise processes use numpy's global RNG
    exploration = Exploration(NoiseConfig(name=name, random_eps=random_eps, **kwargs), dim, discrete,
                              np.random.default_rng(0))
    exploration.reset()
    action = np.zeros(dim, np.float32) if action is None else action
    return np.array([exploration(np.asarray(action)[None].copy())[0] for _ in range(n)])


def test_registry():
    assert set(NOISES) == {"gaussian", "ou", "none"}


def test_gaussian_noise_has_sigma_and_stays_in_bounds():
    actions = explore("gaussian", random_eps=0.0, sigma=0.2)
    assert abs(actions.std() - 0.2) < 0.01 and abs(actions.mean()) < 0.01
    clipped = explore("gaussian", random_eps=0.0, sigma=0.2, action=np.ones(4, np.float32))
    assert clipped.max() <= 1.0 and (clipped == 1.0).mean() > 0.4


def test_ou_noise_is_correlated_in_time():
    actions = explore("ou", random_eps=0.0, sigma=0.2, theta=0.15, dt=0.01)
    lag1 = np.corrcoef(actions[:-1, 0], actions[1:, 0])[0, 1]
    gaussian = explore("gaussian", random_eps=0.0, sigma=0.2)
    assert lag1 > 0.9 and abs(np.corrcoef(gaussian[:-1, 0], gaussian[1:, 0])[0, 1]) < 0.05


def test_random_eps_mixes_in_uniform_actions():
    actions = explore("none", random_eps=0.3, action=np.full(4, 0.5, np.float32))
    random = (actions != 0.5).all(axis=1)
    assert abs(random.mean() - 0.3) < 0.03
    assert actions[random].min() >= -1.0 and actions[random].min() < -0.9
    assert (explore("none", random_eps=0.0, action=np.full(4, 0.5, np.float32)) == 0.5).all()


def test_epsilon_greedy_for_discrete_actions():
    actions = explore("none", random_eps=0.2, discrete=True, dim=10, action=np.asarray(3))
    assert abs((actions != 3).mean() - 0.2 * 0.9) < 0.03
    assert set(actions.tolist()) == set(range(10))


@pytest.mark.parametrize("name", ["gaussian", "ou"])
def test_reset_restarts_the_process(name):
    exploration = Exploration(NoiseConfig(name=name, random_eps=0.0), 2, False, np.random.default_rng(0))
    np.random.seed(1)
    first = [exploration(np.zeros((1, 2), np.float32)) for _ in range(3)]
    exploration.reset()
    np.random.seed(1)
    again = [exploration(np.zeros((1, 2), np.float32)) for _ in range(3)]
    np.testing.assert_array_equal(first, again)


def test_each_env_gets_its_own_noise_and_random_draws():
    np.random.seed(0)
    exploration = Exploration(NoiseConfig(name="ou", random_eps=0.3), 3, False, np.random.default_rng(0), n_envs=4)
    exploration.reset()
    actions = np.array([exploration(np.zeros((4, 3), np.float32)) for _ in range(2000)])  # (steps, envs, dim)
    assert actions.shape == (2000, 4, 3)
    assert abs(np.corrcoef(actions[:, 0, 0], actions[:, 1, 0])[0, 1]) < 0.1  # independent processes per env
    random = (np.abs(actions) > 0).all(axis=2) & (np.abs(actions - np.roll(actions, 1, axis=0)) > 0.3).all(axis=2)
    assert random.mean() > 0.1
