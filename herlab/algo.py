"""The ``algo`` config group: DDPG, TD3 and DQN, built on stable-baselines3's classes and policies.

herlab uses SB3's networks, optimizers and target networks as they are and overrides only ``train()``, for what SB3
lacks and the HER paper's code does:

- running mean/std normalization of observation and goal (clipped to +-5), after clipping raw values to +-200;
- the TD target clipped to the task's return range ([-1/(1-gamma), 0] for -1/0 rewards);
- the action L2 penalty in the actor loss;
- importance-sampling weights on the TD loss and |TD error| sent back to the buffer (prioritized replay).

Targets are updated once per cycle by :meth:`GoalAgent.update_targets`, after the cycle's gradient steps, as in
OpenAI baselines. The learner sees one flat input per transition: ``[norm(obs), norm(goal)]``.

Normalization lives in :mod:`herlab.normalizer`, the precision of the train step in :mod:`herlab.precision`, the
speed helpers (numpy acting, Adam's step, scalar read-out) in :mod:`herlab.speed`: this module is the learners.

Because the target networks and the normalizer change only between cycles, a buffer whose draws do not depend on
the updates (uniform, her) has its whole cycle of batches drawn first and their TD targets computed in passes of
``TARGET_PASS_ROWS`` rows; prioritized buffers are sampled batch by batch (see :meth:`ReplayTargets.replay_batches`).
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, fields
from typing import Callable, Dict, Iterator, List, Optional, Sequence, Tuple

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3 import DDPG, DQN, TD3
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from stable_baselines3.common.utils import polyak_update

from herlab.config import ActorCriticConfig, AlgoConfig, DDPGConfig, DQNConfig, TD3Config, require, require_finite
from herlab.device import CPU, DEVICES, check_device, resolve_device  # noqa: F401 (part of herlab.algo's API)
from herlab.env import GoalTask
from herlab.noise import Exploration
from herlab.normalizer import NORMALIZER_UPDATES, Normalizer, ObsGoalNormalizer  # noqa: F401
from herlab.precision import PRECISIONS, check_precision, forward  # noqa: F401
from herlab.replay import GoalBatch, ReplayBuffer
from herlab.speed import NumpyMLP, adam_step, mean_of  # noqa: F401


# algo.update_order: simultaneous, the actor's and the critic's gradients both from the networks before the step
# (OpenAI baselines' DDPG); critic_first, the critic stepped first and the actor's gradient taken through it (TD3's).
UPDATE_ORDERS = ("simultaneous", "critic_first")
# algo.init: xavier, Glorot-uniform weights and zero biases (baselines' tf.contrib xavier_initializer); torch, the
# default of torch.nn.Linear (SB3's networks as SB3 builds them).
INITS = ("xavier", "torch")


def xavier_init(networks: Sequence[th.nn.Module]) -> None:
    """Glorot-uniform weights and zero biases in every ``Linear`` of ``networks``."""
    for network in networks:
        for layer in network.modules():
            if isinstance(layer, th.nn.Linear):
                th.nn.init.xavier_uniform_(layer.weight)
                th.nn.init.zeros_(layer.bias)


@dataclass
class TrainStats:
    """Means over one call of ``train()``; ``actor_loss`` is None for DQN or when no actor step ran."""

    critic_loss: float
    actor_loss: Optional[float]
    q_mean: float


@dataclass
class LearnerBatch:
    """The rows of one or more :class:`GoalBatch` objects, in order, as tensors the networks take."""

    observation: th.Tensor
    next_observation: th.Tensor
    action: th.Tensor
    reward: th.Tensor  # (B, 1)
    done: th.Tensor  # (B, 1)
    weight: th.Tensor  # (B, 1)

    def rows(self, index: slice) -> "LearnerBatch":
        return LearnerBatch(*(getattr(self, f.name)[index] for f in fields(self)))


def to_tensors(batches: Sequence[GoalBatch], normalize: ObsGoalNormalizer, device: th.device = CPU) -> LearnerBatch:
    """The batches' rows as the learner's tensors, on ``device`` (sampling and normalizing stay in numpy)."""
    field = lambda name: np.concatenate([getattr(b, name) for b in batches])  # noqa: E731
    tensor = lambda array: th.from_numpy(array).to(device, non_blocking=True)  # noqa: E731
    column = lambda name: tensor(field(name).astype(np.float32)).reshape(-1, 1)  # noqa: E731
    goal = field("goal")
    return LearnerBatch(
        observation=tensor(normalize(field("observation"), goal)),
        next_observation=tensor(normalize(field("next_observation"), goal)),
        action=tensor(field("action")),
        reward=column("reward"),
        done=column("done"),
        weight=column("weight"),
    )


# Rows per target pass. Measured on one thread (3x256 nets, per 256 rows): 2.0 ms in passes of 256 rows, 1.6 ms in
# passes of 1024, 2.1 ms in one pass of 10240, where each layer's activations (10 MB) no longer fit in L2 cache.
TARGET_PASS_ROWS = 1024


def mean_abs_td(current_q: Sequence[th.Tensor], target_q: th.Tensor) -> th.Tensor:
    """(B,) mean over the critics of |Q_i(s, a) - y|."""
    return th.stack([(q - target_q).abs() for q in current_q]).mean(dim=0).squeeze(1)


class ReplayTargets:
    """Replay batches paired with their TD targets, for every learner; each defines :meth:`td_target`."""

    replay_buffer: ReplayBuffer
    normalizer: ObsGoalNormalizer
    target_bounds: Optional[tuple]
    precision: str

    def td_target(self, data: LearnerBatch) -> th.Tensor:
        raise NotImplementedError

    def current_q(self, data: LearnerBatch) -> List[th.Tensor]:
        """Q(s, a) of the batch's actions, (B, 1) for each critic (one for DDPG and DQN, two for TD3)."""
        raise NotImplementedError

    def abs_td_errors(self, batch: GoalBatch) -> np.ndarray:
        """|delta| = |Q(s, a) - y| of each transition of ``batch`` under the networks as they are (the mean over the
        critics, what a prioritized buffer gets after a step), without a gradient step."""
        data = to_tensors([batch], self.normalizer, self.device)
        with th.no_grad():
            return mean_abs_td(self.current_q(data), self.td_target(data)).cpu().numpy()

    def clip_target(self, target_q: th.Tensor) -> th.Tensor:
        return target_q if self.target_bounds is None else target_q.clamp(*self.target_bounds)

    def replay_batches(self, n: int, batch_size: int) -> Iterator[Tuple[GoalBatch, LearnerBatch, th.Tensor]]:
        """The cycle's ``n`` batches, each with its TD targets y (B, 1).

        A prioritized buffer's next batch depends on the priorities the last update sent back, so it is drawn one
        batch at a time. Any other buffer's draws do not depend on the updates, and the target networks and the
        normalizer change only between cycles, so all ``n`` batches are drawn first (the same draws, in the same
        order) and their targets computed ``TARGET_PASS_ROWS`` rows per forward pass: the same y, in fewer and
        larger matmuls.
        """
        per_pass = 1 if self.replay_buffer.prioritized else max(1, TARGET_PASS_ROWS // batch_size)
        for first in range(0, n, per_pass):
            batches = [self.replay_buffer.sample(batch_size) for _ in range(min(per_pass, n - first))]
            data = to_tensors(batches, self.normalizer, self.device)
            target_q = self.td_target(data)
            for j, batch in enumerate(batches):
                rows = slice(j * batch_size, (j + 1) * batch_size)
                yield batch, data.rows(rows), target_q[rows]


class GoalConditionedTrain(ReplayTargets):
    """``train()`` shared by DDPG and TD3 (SB3's DDPG is a TD3 with one critic, no smoothing, no delay).

    herlab's input is already one flat vector, so the networks inside SB3's actor and critic are called directly
    (``actor.mu``, ``critic.q_networks``), without the Flatten feature extractor SB3 runs around them: the same
    numbers, fewer ops per step.
    """

    action_l2: float
    update_order: str
    smooths_target = False  # TD3's target policy smoothing; DDPG has none

    def q_values(self, q_networks: Sequence[th.nn.Module], observation: th.Tensor, action: th.Tensor) -> List[th.Tensor]:
        """Q_i(s, a) of each of ``q_networks`` (a critic's: one for DDPG, two for TD3), each (B, 1)."""
        state_action = th.cat([observation, action], dim=1)
        return [forward(q_network, state_action, self.precision) for q_network in q_networks]

    def current_q(self, data: LearnerBatch) -> List[th.Tensor]:
        return self.q_values(self.critic.q_networks, data.observation, data.action)

    def td_target(self, data: LearnerBatch) -> th.Tensor:
        with th.no_grad():
            next_action = forward(self.actor_target.mu, data.next_observation, self.precision)
            if self.smooths_target and self.target_policy_noise > 0:
                smoothing = th.randn_like(next_action) * self.target_policy_noise
                smoothing = smoothing.clamp(-self.target_noise_clip, self.target_noise_clip)
                next_action = (next_action + smoothing).clamp(-1.0, 1.0)
            next_q = th.cat(self.q_values(self.critic_target.q_networks, data.next_observation, next_action), dim=1)
            next_q = next_q.min(dim=1, keepdim=True).values  # one critic (DDPG) or clipped double Q (TD3)
            # Seed 001 eq. (1): y = r + gamma * Q'(s', mu'(s')), cut at terminal transitions.
            return self.clip_target(data.reward + (1.0 - data.done) * self.gamma * next_q)

    def train(self, gradient_steps: int, batch_size: int = 256) -> TrainStats:  # type: ignore[override]
        self.policy.set_training_mode(True)
        critic_weights = list(self.critic.parameters())
        prioritized = self.replay_buffer.prioritized
        critic_losses, actor_losses, q_means = [], [], []
        for batch, data, target_q in self.replay_batches(gradient_steps, batch_size):
            self._n_updates += 1
            current_q = self.current_q(data)
            td_errors = [q - target_q for q in current_q]
            # Seed 001 eq. (1)-(2): the IS-weighted squared TD error, summed over the critics (without prioritization
            # every weight is 1).
            squared = [delta.pow(2) for delta in td_errors]
            if prioritized:
                squared = [data.weight * s for s in squared]
            per_critic = [s.mean() for s in squared]
            critic_loss = sum(per_critic[1:], per_critic[0])
            self.critic.optimizer.zero_grad()
            critic_loss.backward()
            if self.update_order == "critic_first":  # TD3's order: the actor's gradient through the stepped critic
                adam_step(self.critic.optimizer)
            if prioritized:  # they get the mean |delta| over the critics
                abs_td = mean_abs_td([q.detach() for q in current_q], target_q)
                self.replay_buffer.update_priorities(batch, abs_td.cpu().numpy())
            critic_losses.append(critic_loss.detach())
            q_means.append(current_q[0].detach().mean())

            if self._n_updates % self.policy_delay == 0:
                # The actor's gradient flows through the critic, but the critic's own weights need none: freezing
                # them spares the weight-gradient matmuls of that backward pass, and with update_order=simultaneous
                # keeps the critic's gradient, taken above, as it is until both networks step.
                for weight in critic_weights:
                    weight.requires_grad_(False)
                policy_action = forward(self.actor.mu, data.observation, self.precision)
                # Seed 001 eq. (2): maximize Q(s, mu(s)); baselines adds an L2 penalty on the action.
                (q1,) = self.q_values(self.critic.q_networks[:1], data.observation, policy_action)  # Q_1 only
                actor_loss = -q1.mean() + self.action_l2 * policy_action.pow(2).mean()
                self.actor.optimizer.zero_grad()
                actor_loss.backward()
                for weight in critic_weights:
                    weight.requires_grad_(True)
                adam_step(self.actor.optimizer)
                actor_losses.append(actor_loss.detach())
            if self.update_order == "simultaneous":  # baselines: both gradients from the networks before the step
                adam_step(self.critic.optimizer)
        return TrainStats(
            critic_loss=mean_of(critic_losses),
            actor_loss=mean_of(actor_losses) if actor_losses else None,
            q_mean=mean_of(q_means),
        )

    def update_targets(self) -> None:
        polyak_update(self.critic.parameters(), self.critic_target.parameters(), self.tau)
        polyak_update(self.actor.parameters(), self.actor_target.parameters(), self.tau)

    def acting_network(self) -> th.nn.Sequential:
        """The deterministic policy mu(s) (SB3's actor without its identity feature extractor)."""
        return self.actor.mu


class HerlabDDPG(GoalConditionedTrain, DDPG):
    """SB3's DDPG with herlab's goal-conditioned ``train()``: no target smoothing, whatever SB3's defaults say."""


class HerlabTD3(GoalConditionedTrain, TD3):
    """SB3's TD3 with herlab's goal-conditioned ``train()``."""

    smooths_target = True


class HerlabDQN(ReplayTargets, DQN):
    """SB3's DQN with herlab's goal-conditioned ``train()`` (used for bit flipping)."""

    def td_target(self, data: LearnerBatch) -> th.Tensor:
        with th.no_grad():
            next_q = forward(self.q_net_target.q_net, data.next_observation, self.precision).max(dim=1, keepdim=True).values
            return self.clip_target(data.reward + (1.0 - data.done) * self.gamma * next_q)

    def train(self, gradient_steps: int, batch_size: int = 256) -> TrainStats:  # type: ignore[override]
        self.policy.set_training_mode(True)
        prioritized = self.replay_buffer.prioritized
        losses, q_means = [], []
        for batch, data, target_q in self.replay_batches(gradient_steps, batch_size):
            self._n_updates += 1
            (current_q,) = self.current_q(data)
            delta = current_q - target_q
            squared = data.weight * delta.pow(2) if prioritized else delta.pow(2)
            loss = squared.mean()
            self.policy.optimizer.zero_grad()
            loss.backward()
            th.nn.utils.clip_grad_norm_(self.policy.parameters(), self.max_grad_norm)
            adam_step(self.policy.optimizer)
            if prioritized:
                self.replay_buffer.update_priorities(batch, delta.detach().abs().squeeze(1).cpu().numpy())
            losses.append(loss.detach())
            q_means.append(current_q.detach().mean())
        return TrainStats(critic_loss=mean_of(losses), actor_loss=None, q_mean=mean_of(q_means))

    def current_q(self, data: LearnerBatch) -> List[th.Tensor]:
        # SB3's Q-network without its Flatten feature extractor
        return [forward(self.q_net.q_net, data.observation, self.precision).gather(1, data.action.long())]

    def update_targets(self) -> None:
        polyak_update(self.q_net.parameters(), self.q_net_target.parameters(), self.tau)

    def acting_network(self) -> th.nn.Sequential:
        """Q(s, .) over the discrete actions (SB3's Q-network without its identity feature extractor)."""
        return self.q_net.q_net


@dataclass
class AlgoSpec:
    """How to build one algorithm: its SB3-based class, whether it acts in discrete actions, its own kwargs."""

    learner_class: type
    schema: type  # the option's config schema (herlab.config)
    discrete: bool
    kwargs: Callable[[AlgoConfig], dict]


ALGOS: Dict[str, AlgoSpec] = {
    "ddpg": AlgoSpec(HerlabDDPG, DDPGConfig, discrete=False, kwargs=lambda cfg: {}),
    "td3": AlgoSpec(
        HerlabTD3,
        TD3Config,
        discrete=False,
        kwargs=lambda cfg: dict(
            policy_delay=cfg.policy_delay,
            target_policy_noise=cfg.target_policy_noise,
            target_noise_clip=cfg.target_noise_clip,
        ),
    ),
    "dqn": AlgoSpec(HerlabDQN, DQNConfig, discrete=True, kwargs=lambda cfg: dict(max_grad_norm=cfg.max_grad_norm)),
}


def check_algo_config(cfg: AlgoConfig) -> AlgoSpec:
    """Refuse values of the chosen algorithm's schema that no type can (each option has only its own keys);
    returns its :class:`AlgoSpec`."""
    spec = ALGOS.get(cfg.name)
    require(spec is not None and isinstance(cfg, spec.schema), "algo.name", cfg.name,
            f"one of {sorted(ALGOS)}, chosen as the option (algo=NAME), not set as a value")
    require_finite(cfg.learning_rate, "algo.learning_rate", 0.0, inclusive=False)
    require(0.0 <= cfg.gamma < 1.0, "algo.gamma", cfg.gamma, "a number in [0, 1)")
    require(0.0 <= cfg.polyak <= 1.0, "algo.polyak", cfg.polyak, "a number in [0, 1]")
    require(len(cfg.net_arch) >= 1 and all(n >= 1 for n in cfg.net_arch), "algo.net_arch", cfg.net_arch,
            "a non-empty list of positive layer widths")
    require_finite(cfg.clip_obs, "algo.clip_obs", 0.0, inclusive=False)
    require_finite(cfg.norm_clip, "algo.norm_clip", 0.0, inclusive=False)
    require_finite(cfg.norm_eps, "algo.norm_eps", 0.0, inclusive=False)
    require(cfg.normalizer_update in NORMALIZER_UPDATES, "algo.normalizer_update", cfg.normalizer_update,
            f"one of {list(NORMALIZER_UPDATES)}")
    if isinstance(cfg, ActorCriticConfig):
        require_finite(cfg.action_l2, "algo.action_l2", 0.0)
        require(cfg.update_order in UPDATE_ORDERS, "algo.update_order", cfg.update_order, f"one of {list(UPDATE_ORDERS)}")
        require(cfg.init in INITS, "algo.init", cfg.init, f"one of {list(INITS)}")
    if isinstance(cfg, TD3Config):
        require(cfg.policy_delay >= 1, "algo.policy_delay", cfg.policy_delay, "an integer >= 1")
        require_finite(cfg.target_policy_noise, "algo.target_policy_noise", 0.0)
        require_finite(cfg.target_noise_clip, "algo.target_noise_clip", 0.0)
        require(cfg.target_policy_noise == 0 or cfg.target_noise_clip > 0, "algo.target_noise_clip",
                cfg.target_noise_clip, f"a number > 0 with algo.target_policy_noise={cfg.target_policy_noise}: a clip "
                "of 0 cuts every smoothing draw to 0 (for no smoothing, set algo.target_policy_noise=0)")
        default_clip = TD3Config().target_noise_clip
        require(cfg.target_policy_noise > 0 or cfg.target_noise_clip == default_clip, "algo.target_noise_clip",
                cfg.target_noise_clip, f"{default_clip} (its default) with algo.target_policy_noise=0: no smoothing "
                "noise is drawn, so there is nothing to clip")
    if not cfg.normalize:
        default = type(cfg)()
        for key in ("norm_clip", "norm_eps", "normalizer_update"):
            require(getattr(cfg, key) == getattr(default, key), f"algo.{key}", getattr(cfg, key),
                    f"{getattr(default, key)!r} (its default) with algo.normalize=false, which normalizes nothing")
    if isinstance(cfg, DQNConfig):
        require_finite(cfg.max_grad_norm, "algo.max_grad_norm", 0.0, inclusive=False)
    return spec


def _layer_sizes(cfg: AlgoConfig, task: GoalTask) -> List[List[int]]:
    """Widths of every network the learner keeps (online and target): [input, hidden..., output] each."""
    state = task.obs_dim + task.goal_dim
    hidden = list(cfg.net_arch)
    if ALGOS[cfg.name].discrete:
        q_net = [state, *hidden, int(task.action_space.n)]
        return [q_net, q_net]
    critics = 2 if cfg.name == "td3" else 1
    actor = [state, *hidden, task.action_dim]
    critic = [state + task.action_dim, *hidden, 1]
    return [actor, actor] + [critic] * (2 * critics)


def network_bytes(cfg: AlgoConfig, task: GoalTask) -> int:
    """Parameters of every network, with gradients and Adam's two moments for the online ones, in float32."""
    sizes = _layer_sizes(cfg, task)
    params = [sum(a * b + b for a, b in zip(s[:-1], s[1:])) for s in sizes]
    online, target = params[0::2], params[1::2]
    return 4 * (4 * sum(online) + sum(target))


def batch_bytes(cfg: AlgoConfig, task: GoalTask, batch_size: int) -> int:
    """A conservative bound on what one gradient step holds: the sampled rows (a cycle's target pass at least
    ``TARGET_PASS_ROWS``) and every network's activations and their gradients, in float32."""
    rows = max(batch_size, TARGET_PASS_ROWS)
    row = 2 * (task.obs_dim + task.goal_dim) + task.action_dim + 4
    activations = sum(sum(s[1:]) for s in _layer_sizes(cfg, task))
    return 4 * rows * (row + 2 * activations)


class GoalAgent:
    """A goal-conditioned learner: an SB3 algorithm, the normalizer in front of it, and its exploration.

    :param model: a :class:`HerlabDDPG`, :class:`HerlabTD3` or :class:`HerlabDQN`, its ``replay_buffer`` set
    :param normalizer: observation/goal normalizer shared by acting and training
    :param exploration: behaviour-policy noise
    :param task: the env's action space
    """

    def __init__(self, model: OffPolicyAlgorithm, normalizer: ObsGoalNormalizer, exploration: Exploration, task: GoalTask):
        self.model = model
        self.normalizer = normalizer
        self.exploration = exploration
        self.task = task
        self.acting_copy: Optional[th.nn.Sequential] = None
        self.policy = NumpyMLP(model.acting_network())
        if model.device.type != "cpu":
            self.use_acting_copy()

    def use_acting_copy(self) -> None:
        """Act through a CPU copy of the policy network, refreshed after every cycle's gradient steps and every
        load, instead of through the trained network itself: how a learner on a GPU keeps acting's numpy path.
        The policy changes only during updates, so acting from the copy acts as the trained network would."""
        self.acting_copy = copy.deepcopy(self.model.acting_network()).to(CPU)
        self.acting_copy.requires_grad_(False)
        self.policy = NumpyMLP(self.acting_copy)

    def refresh_acting_copy(self) -> None:
        if self.acting_copy is not None:
            with th.no_grad():  # in place: NumpyMLP's views of the copy's parameters stay valid
                for mine, trained in zip(self.acting_copy.parameters(), self.model.acting_network().parameters()):
                    mine.copy_(trained)

    def act(self, observation: np.ndarray, goal: np.ndarray, explore: bool) -> np.ndarray:
        """Env actions for a batch of states (one per env); with ``explore`` the behaviour policy's, else the
        greedy policy's. One forward pass for the whole batch."""
        output = self.policy(self.normalizer(observation, goal))
        action = output.argmax(axis=1) if self.task.discrete else output
        if explore:
            action = self.exploration(action)
        return action

    def abs_td_errors(self, batch: GoalBatch) -> np.ndarray:
        """|delta| of each transition of ``batch`` under the learner's networks as they are (no step)."""
        return self.model.abs_td_errors(batch)

    def train(self, n_batches: int, batch_size: int) -> TrainStats:
        stats = self.model.train(gradient_steps=n_batches, batch_size=batch_size)
        self.refresh_acting_copy()
        return stats

    def update_targets(self) -> None:
        self.model.update_targets()

    @property
    def n_updates(self) -> int:
        return int(self.model._n_updates)

    def _optimizers(self) -> Dict[str, th.optim.Optimizer]:
        policy = self.model.policy
        holders = {"policy": policy, "actor": getattr(policy, "actor", None), "critic": getattr(policy, "critic", None)}
        return {name: m.optimizer for name, m in holders.items() if m is not None and hasattr(m, "optimizer")}

    def state_dict(self) -> dict:
        """Networks (online and target), optimizers, update count, normalizer and exploration noise state."""
        return {
            "policy": self.model.policy.state_dict(),
            "optimizers": {name: opt.state_dict() for name, opt in self._optimizers().items()},
            "n_updates": self.model._n_updates,
            "normalizer": self.normalizer.state_dict(),
            "noise": self.exploration.noise,
        }

    def load_state_dict(self, state: dict) -> None:
        self.model.policy.load_state_dict(state["policy"])
        for name, optimizer in self._optimizers().items():
            optimizer.load_state_dict(state["optimizers"][name])
        self.model._n_updates = state["n_updates"]
        self.normalizer.load_state_dict(state["normalizer"])
        self.exploration.noise = state["noise"]
        self.refresh_acting_copy()


def build_agent(cfg: AlgoConfig, task: GoalTask, buffer: ReplayBuffer, exploration: Exploration, seed: int,
                device: str = "cpu", workers: int = 1) -> GoalAgent:
    """Build the SB3 learner for ``task`` around ``buffer`` (herlab drives collection, so SB3 gets no env); its
    networks, optimizers and batches on ``device`` (``auto``: CUDA when torch sees one); its normalizer averages
    the statistics of ``workers`` emulated workers (:class:`~herlab.normalizer.Normalizer`)."""
    spec = ALGOS[cfg.name]
    model = spec.learner_class(
        "MlpPolicy",
        env=None,
        learning_rate=cfg.learning_rate,
        buffer_size=1,  # unused: herlab's buffer replaces SB3's
        tau=1.0 - cfg.polyak,
        gamma=cfg.gamma,
        # Adam's fused kernel updates all of a network's tensors in one call instead of a Python loop over them.
        policy_kwargs=dict(net_arch=list(cfg.net_arch), optimizer_kwargs=dict(fused=True)),
        seed=seed,
        device=resolve_device(device),
        _init_setup_model=False,
        **spec.kwargs(cfg),
    )
    model.observation_space = spaces.Box(-np.inf, np.inf, shape=(task.obs_dim + task.goal_dim,), dtype=np.float32)
    model.action_space = task.action_space
    model.n_envs = 1
    model.replay_buffer = buffer
    model._setup_model()
    if getattr(cfg, "init", "torch") == "xavier":
        with th.no_grad():
            xavier_init([model.actor, model.critic])
        # the targets start as copies of the online networks (baselines' init_target_net_op)
        model.actor_target.load_state_dict(model.actor.state_dict())
        model.critic_target.load_state_dict(model.critic.state_dict())
    normalizer = ObsGoalNormalizer(task.obs_dim, task.goal_dim, cfg, workers)
    model.normalizer = normalizer
    model.action_l2 = getattr(cfg, "action_l2", 0.0)  # dqn has no actor
    model.update_order = getattr(cfg, "update_order", None)
    model.precision = cfg.precision
    model.target_bounds = task.return_range(cfg.gamma) if cfg.clip_target else None
    return GoalAgent(model, normalizer, exploration, task)
