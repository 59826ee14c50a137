"""Replay buffers of whole episodes, relabeled at sample time: the storage every option of ``buffer`` shares.

Storage is episode-major: slot n holds one episode's states s_0..s_L, achieved goals, desired goals and actions, so
that a strategy can look up any state of the same episode and a prioritized buffer can keep per-episode data. The
buffer fills its slots in order; once full, a new episode overwrites a slot drawn uniformly at random (``overwrite=
random``, what OpenAI baselines' replay buffer does) or the oldest episode's (``oldest``, a ring).

Every buffer answers the same two calls, so the trainer never asks which buffer it drives:

- :meth:`ReplayBuffer.sample` returns a :class:`GoalBatch` whose ``weight`` holds importance-sampling weights
  (all ones for ``uniform`` and ``her``);
- :meth:`ReplayBuffer.update_priorities` takes the batch and its TD errors after a gradient step (a no-op for
  ``uniform`` and ``her``); learners send them only to buffers with ``prioritized`` set, and draw the batches of
  the others a whole cycle at a time.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import Optional

import numpy as np

from herlab.env import GoalTask
from herlab.strategy import STRATEGIES

OVERWRITES = ("random", "oldest")  # buffer.overwrite


@dataclass
class Episode:
    """One collected episode of length L = ``len(actions)``.

    :param observation: (L+1, obs_dim) s_0 .. s_L
    :param achieved_goal: (L+1, goal_dim) m(s_0) .. m(s_L)
    :param desired_goal: (L, goal_dim) the goal the agent pursued at each step
    :param action: (L, action_dim)
    :param success: ``is_success`` at the last step
    """

    observation: np.ndarray
    achieved_goal: np.ndarray
    desired_goal: np.ndarray
    action: np.ndarray
    success: bool

    @property
    def length(self) -> int:
        return len(self.action)


@dataclass
class GoalBatch:
    """A sampled minibatch, goals already relabeled and rewards recomputed (raw, unnormalized values)."""

    observation: np.ndarray
    next_observation: np.ndarray
    goal: np.ndarray
    action: np.ndarray
    reward: np.ndarray  # (B,) r(m(s_{t+1}), goal)
    done: np.ndarray  # (B,) 1 where the goal is reached in a task that ends on success
    weight: np.ndarray  # (B,) importance-sampling weights; ones without prioritization
    episode: np.ndarray  # (B,) slot of the sampled episode
    t: np.ndarray  # (B,) step of the sampled transition
    goal_state: np.ndarray  # (B,) state index (in ``goal_episode``) whose achieved goal is ``goal``
    goal_episode: np.ndarray  # (B,) differs from ``episode`` only for strategy=random
    relabeled: np.ndarray  # (B,) bool
    pair: Optional[np.ndarray] = None  # (B,) hgr: index of the sampled (transition, goal) pair, -1 if none


@dataclass
class Draw:
    """What a buffer decided to put in a batch, before any data is gathered."""

    episode: np.ndarray
    t: np.ndarray
    relabeled: np.ndarray
    goal_episode: np.ndarray
    goal_state: np.ndarray
    weight: np.ndarray
    pair: Optional[np.ndarray] = None


def drawn_goals(desired_goal, achieved_goal, ep, t, relabeled, goal_episode, goal_state) -> np.ndarray:
    """The goal of each drawn transition: its desired goal, or for a relabeled one the achieved goal of the state
    its strategy chose (arrays episode-major, as the buffer stores them)."""
    goal = desired_goal[ep, t]
    goal[relabeled] = achieved_goal[goal_episode[relabeled], goal_state[relabeled]]
    return goal


def gathered_batch(d: Draw, observation: np.ndarray, achieved_goal: np.ndarray, desired_goal: np.ndarray,
                   action: np.ndarray, task: GoalTask) -> GoalBatch:
    """The transitions ``d`` drew from episode-major arrays (slot, step, ...) with their goals, r(m(s_{t+1}), g)
    recomputed."""
    goal = drawn_goals(desired_goal, achieved_goal, d.episode, d.t, d.relabeled, d.goal_episode, d.goal_state)
    next_achieved = achieved_goal[d.episode, d.t + 1]
    return GoalBatch(
        observation=observation[d.episode, d.t],
        next_observation=observation[d.episode, d.t + 1],
        goal=goal,
        action=action[d.episode, d.t],
        reward=task.compute_reward(next_achieved, goal),
        done=task.is_terminal(next_achieved, goal),
        weight=d.weight,
        episode=d.episode,
        t=d.t,
        goal_state=d.goal_state,
        goal_episode=d.goal_episode,
        relabeled=d.relabeled,
        pair=d.pair,
    )


def collected_batch(episode: Episode, task: GoalTask) -> GoalBatch:
    """The episode's L transitions with the goals it was collected with (no relabeling), rewards recomputed as a
    batch's are; ``episode``, ``t`` and the goal fields index the episode itself, not a buffer slot."""
    L = episode.length
    t, zeros = np.arange(L), np.zeros(L, dtype=np.int64)
    kept = Draw(zeros, t, np.zeros(L, dtype=bool), zeros, t, weight=np.ones(L, dtype=np.float32))
    # the episode as a buffer of one slot, so that its batch is gathered as a sampled one is
    return gathered_batch(kept, episode.observation[None], episode.achieved_goal[None], episode.desired_goal[None],
                          episode.action.reshape(1, L, -1), task)


class ReplayBuffer:
    """Uniform replay over stored transitions, with hindsight relabeling of a fraction of each batch.

    :param task: the env's sizes and vectorized reward
    :param capacity: transitions; rounded down to whole episodes of ``task.max_steps``
    :param strategy: name of the goal strategy (:mod:`herlab.strategy`)
    :param relabel_probability: fraction of sampled transitions whose goal is replaced; 1 - 1/(1+k) for HER,
        0 for plain replay
    :param rng: the run's numpy generator
    :param overwrite: which slot a new episode takes once the buffer is full: ``random`` or ``oldest``
    """

    # Whether a batch's draw depends on the priorities sent back after earlier updates (PER, HGR).
    prioritized = False
    # Whether the trainer gives each new episode's transitions their own |delta| (PER's buffer.new_priority=td).
    new_priority_from_td = False

    def __init__(
        self,
        task: GoalTask,
        capacity: int,
        strategy: str,
        relabel_probability: float,
        rng: np.random.Generator,
        overwrite: str = "oldest",
    ) -> None:
        if not 0.0 <= relabel_probability <= 1.0:
            raise ValueError(f"relabel_probability must be in [0, 1], got {relabel_probability}")
        if overwrite not in OVERWRITES:
            raise ValueError(f"overwrite must be one of {OVERWRITES}, got {overwrite!r}")
        self.overwrite = overwrite
        self.task = task
        self.max_steps = task.max_steps
        self.n_slots = max(1, capacity // task.max_steps)
        self.strategy_name = strategy
        self.strategy = STRATEGIES[strategy]
        self.relabel_probability = relabel_probability
        self.rng = rng
        T = task.max_steps
        self.observation = np.zeros((self.n_slots, T + 1, task.obs_dim), dtype=np.float32)
        self.achieved_goal = np.zeros((self.n_slots, T + 1, task.goal_dim), dtype=np.float32)
        self.desired_goal = np.zeros((self.n_slots, T, task.goal_dim), dtype=np.float32)
        self.action = np.zeros((self.n_slots, T, task.action_dim), dtype=np.float32)
        self.lengths = np.zeros(self.n_slots, dtype=np.int64)
        self.next_slot = 0
        self.n_episodes = 0  # stored (<= n_slots)
        self.n_transitions = 0  # stored
        self._ends: Optional[np.ndarray] = None  # cumsum(lengths), kept until lengths change

    # -- storing -----------------------------------------------------------------------------------------------

    def add_episode(self, episode: Episode) -> int:
        """Store a whole episode; returns its slot. When full, overwrites a random or the oldest episode."""
        L = episode.length
        if not 1 <= L <= self.max_steps:
            raise ValueError(f"episode length {L} is outside [1, {self.max_steps}]")
        full = self.n_episodes == self.n_slots
        slot = int(self.rng.integers(self.n_slots)) if full and self.overwrite == "random" else self.next_slot
        self.n_transitions += L - self.lengths[slot]
        self.observation[slot, : L + 1] = episode.observation
        self.achieved_goal[slot, : L + 1] = episode.achieved_goal
        self.desired_goal[slot, :L] = episode.desired_goal
        self.action[slot, :L] = episode.action.reshape(L, -1)
        self.lengths[slot] = L
        self._ends = None
        self.next_slot = (slot + 1) % self.n_slots
        self.n_episodes = min(self.n_episodes + 1, self.n_slots)
        self._on_episode_added(slot)
        return slot

    def _on_episode_added(self, slot: int) -> None:
        """Hook for prioritized buffers: the slot was (over)written."""

    # -- sampling ----------------------------------------------------------------------------------------------

    def require_transitions(self) -> None:
        if self.n_transitions == 0:
            raise RuntimeError("cannot sample from an empty replay buffer: collect an episode first")

    def sample_transitions(self, n: int):
        """``n`` transitions drawn uniformly from all stored ones: (episode slot, step) arrays."""
        self.require_transitions()
        flat = self.rng.integers(0, self.n_transitions, size=n)
        if self._ends is None:  # a sum over every slot: once per change of the stored episodes, not per draw
            self._ends = np.cumsum(self.lengths)  # empty slots have length 0 and are never drawn
        ends = self._ends
        ep = np.searchsorted(ends, flat, side="right")
        t = flat - (ends[ep] - self.lengths[ep])
        return ep, t

    def relabel(self, ep: np.ndarray, t: np.ndarray):
        """Pick which transitions get a hindsight goal, and from which state: (relabeled, goal_episode, goal_state).
        Transitions keeping their goal carry their own (episode, t) as placeholders."""
        relabeled = self.rng.random(len(ep)) < self.relabel_probability
        goal_episode, goal_state = ep.copy(), t.copy()
        if relabeled.any():
            her_ep, her_state = self.strategy(ep[relabeled], t[relabeled], self.lengths, self.rng, self.sample_transitions)
            goal_episode[relabeled], goal_state[relabeled] = her_ep, her_state
        return relabeled, goal_episode, goal_state

    def draw(self, n: int) -> Draw:
        """Which transitions and goals a batch holds, with their IS weights; prioritized buffers override this."""
        ep, t = self.sample_transitions(n)
        relabeled, goal_episode, goal_state = self.relabel(ep, t)
        return Draw(ep, t, relabeled, goal_episode, goal_state, weight=np.ones(n, dtype=np.float32))

    def sample(self, batch_size: int) -> GoalBatch:
        """A minibatch of ``batch_size`` transitions, goals relabeled and rewards recomputed."""
        return gathered_batch(self.draw(batch_size), self.observation, self.achieved_goal, self.desired_goal,
                              self.action, self.task)

    def relabeled_sample(self, slot: int, n: int):
        """``n`` transitions of the episode in ``slot``, drawn uniformly with replacement and relabeled as a batch
        would be: (states s_t, goals). What baselines feeds its normalizer after storing an episode."""
        ep = np.full(n, slot, dtype=np.int64)
        t = self.rng.integers(0, self.lengths[slot], size=n)
        relabeled, goal_episode, goal_state = self.relabel(ep, t)
        goal = drawn_goals(self.desired_goal, self.achieved_goal, ep, t, relabeled, goal_episode, goal_state)
        return self.observation[ep, t], goal

    def update_priorities(self, batch: GoalBatch, td_error: np.ndarray) -> None:
        """Receive |TD error| of a sampled batch after a gradient step; uniform replay ignores it."""

    @property
    def memory_bytes(self) -> int:
        return sum(a.nbytes for a in (self.observation, self.achieved_goal, self.desired_goal, self.action))

    # Arrays with one row per episode slot, saved up to the last slot in use; prioritized buffers add theirs.
    slot_arrays = ("observation", "achieved_goal", "desired_goal", "action", "lengths")
    # Other state (counters, trees) saved whole.
    state_fields = ("next_slot", "n_episodes", "n_transitions")

    def state_dict(self) -> dict:
        """Everything needed to continue sampling exactly where this buffer is (the shared RNG is saved apart)."""
        used = self.n_episodes
        state = {name: getattr(self, name)[:used].copy() for name in self.slot_arrays}
        state.update({name: copy.deepcopy(getattr(self, name)) for name in self.state_fields})
        return state

    def load_state_dict(self, state: dict) -> None:
        used = state["n_episodes"]
        for name in self.slot_arrays:
            getattr(self, name)[:used] = state[name]
        for name in self.state_fields:
            setattr(self, name, copy.deepcopy(state[name]))
        self._ends = None
