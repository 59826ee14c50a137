"""Hand-built tasks and episodes whose achieved goal names the state it came from."""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

from herlab.replay import Episode
from herlab.env import GoalTask


def line_task(max_steps: int = 5, terminates_on_success: bool = False) -> GoalTask:
    """1-D task: the achieved goal is a number, reward 0 when it equals the goal (within 0.5), else -1."""

    def compute_reward(achieved_goal, desired_goal):
        return -(np.abs(achieved_goal - desired_goal).sum(axis=-1) > 0.5).astype(np.float32)

    return GoalTask(
        make=None,
        obs_dim=2,
        goal_dim=1,
        action_space=spaces.Box(-1.0, 1.0, (1,), dtype=np.float32),
        max_steps=max_steps,
        compute_reward=compute_reward,
        terminates_on_success=terminates_on_success,
    )


def line_episode(length: int, offset: float = 0.0, goal: float = -100.0) -> Episode:
    """States s_i have achieved goal ``offset + i`` and observation ``[offset + i, 0]``."""
    states = offset + np.arange(length + 1, dtype=np.float32)
    return Episode(
        observation=np.stack([states, np.zeros_like(states)], axis=1),
        achieved_goal=states[:, None].copy(),
        desired_goal=np.full((length, 1), goal, dtype=np.float32),
        action=np.linspace(-1, 1, length, dtype=np.float32)[:, None],
        success=False,
    )
