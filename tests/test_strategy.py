"""Goal strategies on a hand-built episode: which states' achieved goals each can draw."""

from __future__ import annotations

import numpy as np
import pytest

from herlab.replay import ReplayBuffer
from herlab.strategy import STRATEGIES

from helpers import line_episode, line_task

L = 5
N = 20_000


def her_buffer(strategy: str, episodes=((L, 0.0),)) -> ReplayBuffer:
    buffer = ReplayBuffer(line_task(L), capacity=100, strategy=strategy, relabel_probability=1.0,
                          rng=np.random.default_rng(0))
    for length, offset in episodes:
        buffer.add_episode(line_episode(length, offset))
    return buffer


def drawn_states(strategy: str):
    """For each step t of one episode, the set of goal states drawn, and the goal equals that state's m(s)."""
    batch = her_buffer(strategy).sample(N)
    assert batch.relabeled.all()
    np.testing.assert_array_equal(batch.goal[:, 0], batch.goal_state.astype(np.float32))  # m(s_i) = i
    return {t: set(batch.goal_state[batch.t == t].tolist()) for t in range(L)}


def test_final_draws_the_last_state_only():
    assert drawn_states("final") == {t: {L} for t in range(L)}


def test_future_draws_every_later_state_including_the_own_next_state():
    # Documented choice: states t+1 .. L, as OpenAI baselines and SB3 do.
    assert drawn_states("future") == {t: set(range(t + 1, L + 1)) for t in range(L)}


def test_future_is_uniform_over_later_states():
    batch = her_buffer("future").sample(N)
    t0 = batch.goal_state[batch.t == 0]
    counts = np.bincount(t0, minlength=L + 1)[1:]
    assert counts.min() > 0.8 * len(t0) / L and counts.max() < 1.2 * len(t0) / L


def test_episode_draws_any_reached_state_of_the_episode():
    assert drawn_states("episode") == {t: set(range(1, L + 1)) for t in range(L)}


def test_random_draws_next_states_from_anywhere_in_the_buffer():
    buffer = her_buffer("random", episodes=((L, 0.0), (3, 100.0)))
    batch = buffer.sample(N)
    goals = set(batch.goal[:, 0].tolist())
    expected = {float(i) for i in range(1, L + 1)} | {100.0 + i for i in range(1, 4)}
    assert goals == expected
    assert (batch.goal_episode != batch.episode).any()


@pytest.mark.parametrize("strategy", sorted(STRATEGIES))
def test_goals_stay_inside_short_episodes(strategy):
    buffer = her_buffer(strategy, episodes=((2, 0.0), (L, 10.0)))
    batch = buffer.sample(N)
    same = batch.goal_episode == batch.episode
    assert (batch.goal_state[same] <= buffer.lengths[batch.episode[same]]).all()
    assert (batch.goal_state >= 1).all()
