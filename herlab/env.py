"""The ``env`` config group: goal-conditioned tasks (gymnasium-robotics Fetch, and bit flipping).

A :class:`GoalTask` is everything the rest of herlab needs to know about an env: how to make one, the sizes of
observation, goal and action, the episode length, and the vectorized reward and termination functions that the
replay buffer calls after relabeling a goal.
"""

from __future__ import annotations

import contextlib
import io

from dataclasses import dataclass
from typing import Callable, Optional, Tuple

import gymnasium as gym
import numpy as np
from stable_baselines3.common.envs import BitFlippingEnv

from herlab.config import BitFlipConfig, ConfigError, EnvConfig, FetchConfig, require

BIT_FLIPPING_ID = "BitFlipping"


class RandomGoalBitFlippingEnv(BitFlippingEnv):
    """SB3's bit flipping env, with a uniform random goal drawn at every reset as in the HER paper (seed 000).

    SB3's own env keeps the goal fixed at all ones; ``env.fixed_goal=true`` selects that behaviour.
    """

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        obs, info = super().reset(seed=seed, options=options)
        self.desired_goal = self._obs_space.sample().astype(self.desired_goal.dtype)
        return self._get_obs(), info


class FixedGoalWrapper(gym.Wrapper):
    """A Fetch env whose every episode has the same goal: after each reset the goal the env drew is replaced by
    ``goal`` (the observation, the reward and the rendered target all read ``unwrapped.goal``)."""

    def __init__(self, env: gym.Env, goal: np.ndarray) -> None:
        super().__init__(env)
        self.goal = np.array(goal, dtype=np.float64)

    def reset(self, **kwargs):
        _, info = self.env.reset(**kwargs)
        self.env.unwrapped.goal = self.goal.copy()
        return self.env.unwrapped._get_obs(), info


def fixed_fetch_goal(env_id: str, seed: int) -> np.ndarray:
    """One draw from the task's goal distribution: the goal of a fresh env's first episode after reset(seed)."""
    env = gym.make(env_id)
    try:
        return np.array(env.reset(seed=seed)[0]["desired_goal"], dtype=np.float64)
    finally:
        env.close()


@dataclass
class GoalTask:
    """A goal-conditioned task as herlab's buffers and trainer see it.

    :param make: builds a fresh env; ``make(render_mode="rgb_array")`` one whose ``render()`` returns frames
    :param obs_dim: size of ``observation``
    :param goal_dim: size of ``achieved_goal`` / ``desired_goal``
    :param action_space: the env's action space (Box for ddpg/td3, Discrete for dqn)
    :param max_steps: the longest an episode can be
    :param compute_reward: vectorized ``r(achieved_goal, desired_goal)`` over a leading batch axis
    :param terminates_on_success: whether reaching the goal ends the episode (bit flipping) or not (Fetch)
    :param reward_range: (lowest, highest) reward of one step, from which the TD target's clip range follows
    """

    make: Callable[..., gym.Env]
    obs_dim: int
    goal_dim: int
    action_space: gym.spaces.Space
    max_steps: int
    compute_reward: Callable[[np.ndarray, np.ndarray], np.ndarray]
    terminates_on_success: bool
    reward_range: Tuple[float, float] = (-1.0, 0.0)

    def return_range(self, gamma: float) -> Tuple[float, float]:
        """The range of a discounted return sum_t gamma^t r_t over an unbounded horizon: [lo, hi] / (1 - gamma)
        (lo and hi at most 0 and at least 0: a return can always be 0 when the episode ends at once)."""
        low, high = self.reward_range
        return min(low, 0.0) / (1.0 - gamma), max(high, 0.0) / (1.0 - gamma)

    @property
    def discrete(self) -> bool:
        return isinstance(self.action_space, gym.spaces.Discrete)

    @property
    def action_dim(self) -> int:
        return 1 if self.discrete else int(np.prod(self.action_space.shape))

    def is_terminal(self, achieved_goal: np.ndarray, desired_goal: np.ndarray) -> np.ndarray:
        """Vectorized done flag after relabeling: only tasks that end on success have terminal transitions."""
        if not self.terminates_on_success:
            return np.zeros(len(achieved_goal), dtype=np.float32)
        return (self.compute_reward(achieved_goal, desired_goal) == 0).astype(np.float32)


def _register_robotics() -> None:
    # gymnasium-robotics prints a notice about its Adroit envs on import; herlab uses only Fetch, so keep it out of
    # every run's output.
    with contextlib.redirect_stderr(io.StringIO()):
        import gymnasium_robotics

    gym.register_envs(gymnasium_robotics)


# Dense Fetch rewards are minus the distance to the goal, in metres. herlab clips their returns at minus this distance
# per step, as OpenAI baselines clips every Fetch return to [-1/(1-gamma), 0]: both reward arms of a comparison are
# clipped alike. Fetch's goals lie within 0.45 m of the gripper's or object's start; only an object pushed off the
# table gets farther.
DENSE_DISTANCE_BOUND = 1.0  # and so 1 m^2 for the squared distance
DENSE_REWARDS = ("distance", "squared_distance")


def check_env_config(cfg: EnvConfig, discrete_algo: bool) -> None:
    """Refuse an env config that cannot be built, before any work starts."""
    if isinstance(cfg, BitFlipConfig):
        require(cfg.id == BIT_FLIPPING_ID, "env.id", cfg.id, f"{BIT_FLIPPING_ID!r} for a bit flipping env")
        # the observation and goal are n_bits long and an episode n_bits steps: the buffer and networks grow as
        # n_bits^2 and n_bits, and the memory check refuses what cannot fit
        require(cfg.n_bits >= 1, "env.n_bits", cfg.n_bits, "an integer >= 1")
        require(cfg.max_steps is None or cfg.max_steps >= 1, "env.max_steps", cfg.max_steps,
                "an integer >= 1, or null (n_bits)")
        if cfg.continuous is not None and cfg.continuous == discrete_algo:
            kind = "continuous" if cfg.continuous else "discrete"
            raise ConfigError(
                f"env.continuous={cfg.continuous!r} is not allowed with this algo: it gives a {kind}-action env; "
                f"use {'algo=dqn' if cfg.continuous is False else 'algo=ddpg or algo=td3'} or env.continuous=null"
            )
        return
    require(isinstance(cfg, FetchConfig), "env", cfg.name, "an option of conf/env")
    require(cfg.id != BIT_FLIPPING_ID, "env.id", cfg.id, "a gymnasium id; bit flipping is env=bit_flip")
    require(0 <= cfg.fixed_goal_seed < 2**32, "env.fixed_goal_seed", cfg.fixed_goal_seed, "an integer in [0, 2^32)")
    require(cfg.fixed_goal or cfg.fixed_goal_seed == 0, "env.fixed_goal_seed", cfg.fixed_goal_seed,
            "0 (its default) without env.fixed_goal=true: it picks the fixed goal and is not used otherwise")
    _register_robotics()
    try:
        spec = gym.spec(cfg.id)
    except gym.error.Error as err:
        raise ConfigError(
            f"env.id={cfg.id!r} is not allowed: gymnasium does not know it ({err}); use a Fetch id such as "
            f"'FetchReach-v4' or env=bit_flip"
        ) from None
    dense_id = "Dense" in spec.id
    require(cfg.sparse != dense_id, "env.sparse", cfg.sparse,
            f"{not dense_id} for env.id={spec.id!r}: the reward is set by the env id "
            f"({'...Dense-v4 ids are dense' if dense_id else 'choose a ...Dense-v4 env for the dense reward'})")
    require(cfg.dense_reward in DENSE_REWARDS, "env.dense_reward", cfg.dense_reward, f"one of {list(DENSE_REWARDS)}")
    require(dense_id or cfg.dense_reward == "distance", "env.dense_reward", cfg.dense_reward,
            f"'distance' (the default) for the sparse env.id={spec.id!r}: the dense reward applies to ...Dense-v4 ids")
    if discrete_algo:
        raise ConfigError(
            f"env={cfg.name} ({spec.id}) has continuous actions, which algo=dqn cannot act in: "
            "use algo=ddpg or algo=td3, or env=bit_flip"
        )


def make_task(cfg: EnvConfig, discrete: bool) -> GoalTask:
    """Build the :class:`GoalTask` of an env config (checked by :func:`check_env_config` first)."""
    check_env_config(cfg, discrete_algo=discrete)
    if isinstance(cfg, BitFlipConfig):
        return _bit_flipping_task(cfg, discrete)
    return _gymnasium_task(cfg)


def _bit_flipping_task(cfg: EnvConfig, discrete: bool) -> GoalTask:
    max_steps = cfg.max_steps if cfg.max_steps is not None else cfg.n_bits
    env_class = BitFlippingEnv if cfg.fixed_goal else RandomGoalBitFlippingEnv

    def make(render_mode: Optional[str] = None, **render_size) -> gym.Env:
        # SB3's rgb_array render is the state vector (render_size does not apply); herlab.play draws frames from it
        return env_class(n_bits=cfg.n_bits, continuous=not discrete, max_steps=max_steps,
                         render_mode=render_mode or "human")

    probe = make()

    def compute_reward(achieved_goal: np.ndarray, desired_goal: np.ndarray) -> np.ndarray:
        return -(np.abs(achieved_goal - desired_goal).sum(axis=-1) > 0).astype(np.float32)

    return GoalTask(
        make=make,
        obs_dim=cfg.n_bits,
        goal_dim=cfg.n_bits,
        action_space=probe.action_space,
        max_steps=max_steps,
        compute_reward=compute_reward,
        terminates_on_success=True,
        reward_range=(-1.0, 0.0),
    )


def _gymnasium_task(cfg: EnvConfig) -> GoalTask:
    _register_robotics()
    probe = gym.make(cfg.id)
    space = probe.observation_space
    if not (isinstance(space, gym.spaces.Dict) and {"observation", "achieved_goal", "desired_goal"} <= set(space)):
        raise ConfigError(
            f"env.id={cfg.id!r} is not allowed: herlab needs a goal-conditioned env whose observation is a Dict "
            "with observation, achieved_goal and desired_goal"
        )
    if not isinstance(probe.action_space, gym.spaces.Box):
        raise ConfigError(f"env.id={cfg.id!r} has action space {probe.action_space}; ddpg and td3 need a Box")
    low, high = probe.action_space.low, probe.action_space.high
    if not (np.all(low == -1.0) and np.all(high == 1.0)):
        raise ConfigError(f"env.id={cfg.id!r} has action bounds [{low}, {high}]; herlab's policies act in [-1, 1]")
    max_steps = probe.spec.max_episode_steps
    if max_steps is None:
        raise ConfigError(f"env.id={cfg.id!r} has no max_episode_steps; herlab stores whole episodes")
    unwrapped = probe.unwrapped

    def env_reward(achieved_goal: np.ndarray, desired_goal: np.ndarray) -> np.ndarray:
        # Fetch's compute_reward is vectorized over a leading batch axis and ignores info.
        return np.asarray(unwrapped.compute_reward(achieved_goal, desired_goal, None), dtype=np.float32)

    def squared_distance_reward(achieved_goal: np.ndarray, desired_goal: np.ndarray) -> np.ndarray:
        # seed 000's shaped reward -|g - s'|^2
        return -np.sum(np.square(achieved_goal - desired_goal), axis=-1, dtype=np.float32)

    # chosen once here, not on every sampled batch
    squared = not cfg.sparse and cfg.dense_reward == "squared_distance"
    compute_reward = squared_distance_reward if squared else env_reward

    if cfg.fixed_goal:
        goal = fixed_fetch_goal(cfg.id, cfg.fixed_goal_seed)

        def make(render_mode: Optional[str] = None, **render_size) -> gym.Env:
            return FixedGoalWrapper(gym.make(cfg.id, render_mode=render_mode, **render_size), goal)
    else:

        def make(render_mode: Optional[str] = None, **render_size) -> gym.Env:
            return gym.make(cfg.id, render_mode=render_mode, **render_size)

    return GoalTask(
        make=make,
        obs_dim=int(space["observation"].shape[0]),
        goal_dim=int(space["desired_goal"].shape[0]),
        action_space=probe.action_space,
        max_steps=int(max_steps),
        compute_reward=compute_reward,
        terminates_on_success=False,
        reward_range=(-1.0, 0.0) if cfg.sparse else (-DENSE_DISTANCE_BOUND, 0.0),
    )
