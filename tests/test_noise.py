"""Exploration: Gaussian and OU noise around the policy, uniform random actions with probability random_eps."""

from __future__ import annotations

import numpy as np
import pytest

from herlab.config import SCHEMAS
from herlab.noise import NOISES, Exploration


def explore(name: str, random_eps: float, n: int = 5000, action=None, discrete=False, dim=4, **kwargs):
    np.random.seed(0)  # SB3's noise processes use numpy's global RNG
    exploration = Exploration(SCHEMAS["noise"][name](random_eps=random_eps, **kwargs), dim, discrete,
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
    exploration = Exploration(SCHEMAS["noise"][name](random_eps=0.0), 2, False, np.random.default_rng(0))
    np.random.seed(1)
    exploration.reset()
    first = [exploration(np.zeros((1, 2), np.float32)) for _ in range(3)]
    np.random.seed(1)
    exploration.reset()
    again = [exploration(np.zeros((1, 2), np.float32)) for _ in range(3)]
    np.testing.assert_array_equal(first, again)


def test_each_env_gets_its_own_noise_and_random_draws():
    np.random.seed(0)
    exploration = Exploration(SCHEMAS["noise"]["ou"](random_eps=0.3), 3, False, np.random.default_rng(0), n_envs=4)
    exploration.reset()
    actions = np.array([exploration(np.zeros((4, 3), np.float32)) for _ in range(2000)])  # (steps, envs, dim)
    assert actions.shape == (2000, 4, 3)
    assert abs(np.corrcoef(actions[:, 0, 0], actions[:, 1, 0])[0, 1]) < 0.1  # independent processes per env
    random = (np.abs(actions) > 0).all(axis=2) & (np.abs(actions - np.roll(actions, 1, axis=0)) > 0.3).all(axis=2)
    assert random.mean() > 0.1


def per_step_std(cfg, steps=50, components=20000):
    """The std of the noise at each step of an episode, over many independent components (one reset)."""
    np.random.seed(0)
    process = NOISES[cfg.name](cfg, components)
    process.reset()
    return np.array([process().std() for _ in range(steps)])


@pytest.mark.parametrize("sigma", [0.2, 0.05])
def test_ou_and_gaussian_have_the_same_std_at_every_step_of_an_episode(sigma):
    """noise_algo compares temporal correlation, not noise size: by default OU's std is sigma at step 1 and at
    step 50, as the Gaussian's is."""
    gaussian = per_step_std(SCHEMAS["noise"]["gaussian"](sigma=sigma))
    ou = per_step_std(SCHEMAS["noise"]["ou"](sigma=sigma, theta=0.15, dt=0.01))
    np.testing.assert_allclose(gaussian, sigma, rtol=0.03)
    np.testing.assert_allclose(ou, sigma, rtol=0.03)
    np.testing.assert_allclose(ou.mean(), gaussian.mean(), rtol=0.02)


def test_ou_with_sb3s_raw_parameters_starts_at_zero_and_grows():
    """noise.parameterization=sb3 is SB3's process as it is: std s sqrt(dt (1 - a^(2n)) / (1 - a^2)), a = 1 - theta dt:
    0.02 at step 1 and 0.14 at step 50 for s = 0.2, theta = 0.15, dt = 0.01."""
    std = per_step_std(SCHEMAS["noise"]["ou"](sigma=0.2, theta=0.15, dt=0.01, parameterization="sb3"))
    a, n = 1 - 0.15 * 0.01, np.arange(1, 51)
    expected = 0.2 * np.sqrt(0.01 * (1 - a ** (2 * n)) / (1 - a**2))
    np.testing.assert_allclose(std, expected, rtol=0.03)
    assert abs(std[0] - 0.02) < 0.001 and abs(std[-1] - 0.136) < 0.005


def test_stationary_ou_keeps_its_correlation_between_steps():
    np.random.seed(0)
    process = NOISES["ou"](SCHEMAS["noise"]["ou"](sigma=0.2, theta=0.15, dt=0.01), 20000)
    process.reset()
    first, second = process(), process()
    assert np.corrcoef(first, second)[0, 1] > 0.99  # a = 1 - theta dt = 0.9985 per step
