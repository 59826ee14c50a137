"""DDPG, TD3 and DQN train steps: SB3 classes, normalization, target clipping, action L2, IS weights, |TD| out."""

from __future__ import annotations

import numpy as np
import pytest
import torch as th
from stable_baselines3 import DDPG, DQN, TD3

import herlab.algo
import herlab.config
import herlab.precision
from herlab.algo import ALGOS, HerlabDDPG, HerlabDQN, HerlabTD3, Normalizer, build_agent
from herlab.replay import ReplayBuffer
from herlab.config import AlgoConfig, NoNoiseConfig
from herlab.env import make_task
from herlab.noise import Exploration

from conftest import REPO, typed_cfg
from helpers import line_episode, line_task


class RecordingBuffer(ReplayBuffer):
    """A HER buffer that can force IS weights and records the priority updates it receives."""

    forced_weight = None
    prioritized = True  # so that the learners send it |TD| and sample it batch by batch

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.updates = []

    def draw(self, n):
        d = super().draw(n)
        if self.forced_weight is not None:
            d.weight = self.forced_weight[:n]
        return d

    def update_priorities(self, batch, td_error):
        self.updates.append((batch, td_error))


def agent_for(algo: str, task=None, **algo_overrides):
    base = typed_cfg([f"algo={algo}"] + (["env=bit_flip"] if algo == "dqn" else []))
    cfg = base.algo
    for key, value in algo_overrides.items():
        setattr(cfg, key, value)
    if task is None:
        task = make_task(base.env, discrete=ALGOS[algo].discrete) if algo == "dqn" else line_task(5)
    buffer = RecordingBuffer(task, 1000, "future", 0.8, np.random.default_rng(0))
    episodes = []
    for n in range(4):
        if algo == "dqn":
            episode = line_episode(5, offset=0.0)
            bits = (np.arange(6)[:, None] >> np.arange(task.obs_dim)) & 1
            episode.observation = bits.astype(np.float32)
            episode.achieved_goal = bits.astype(np.float32)
            episode.desired_goal = np.ones((5, task.goal_dim), np.float32)
            episode.action = np.arange(5, dtype=np.float32)[:, None] % task.action_space.n
        else:
            episode = line_episode(5, offset=float(n))
        episodes.append((episode, buffer.add_episode(episode)))
    action_dim = int(task.action_space.n) if task.discrete else task.action_dim
    exploration = Exploration(NoNoiseConfig(random_eps=0.0), action_dim, task.discrete, np.random.default_rng(0))
    agent = build_agent(cfg, task, buffer, exploration, seed=0)
    if algo != "dqn":
        for episode, slot in episodes:
            agent.normalizer.update(episode, buffer, slot)
    return agent, buffer


@pytest.mark.parametrize("algo", ["ddpg", "td3", "dqn"])
@pytest.mark.parametrize("rows_per_pass", [64, 1 << 14])
def test_a_cycle_of_targets_in_one_pass_trains_as_batch_by_batch(algo, rows_per_pass, monkeypatch):
    """Non-prioritized buffers get the cycle's batches drawn first and their TD targets in one pass (or passes of
    ``rows_per_pass``); the networks must end where batch-by-batch sampling and targets take them."""
    monkeypatch.setattr(herlab.algo, "TARGET_PASS_ROWS", rows_per_pass)
    params, rng_states, stats = {}, {}, {}
    for prioritized in (False, True):
        agent, buffer = agent_for(algo)
        buffer.prioritized = prioritized  # True: one batch, one target pass at a time
        th.manual_seed(0)  # TD3's target smoothing noise
        stats[prioritized] = agent.train(n_batches=6, batch_size=32)
        params[prioritized] = [p.detach().clone() for p in agent.model.policy.parameters()]
        rng_states[prioritized] = buffer.rng.bit_generator.state
        assert len(buffer.updates) == (6 if prioritized else 0)
    assert rng_states[False] == rng_states[True]  # the same draws
    for a, b in zip(params[False], params[True]):
        th.testing.assert_close(a, b, rtol=1e-5, atol=1e-6)
    assert stats[False].critic_loss == pytest.approx(stats[True].critic_loss, rel=1e-5)


def test_learners_are_sb3_classes():
    assert issubclass(HerlabDDPG, DDPG) and issubclass(HerlabTD3, TD3) and issubclass(HerlabDQN, DQN)
    ddpg, _ = agent_for("ddpg")
    td3, _ = agent_for("td3")
    assert len(ddpg.model.critic.q_networks) == 1 and ddpg.model.policy_delay == 1
    assert len(td3.model.critic.q_networks) == 2 and td3.model.policy_delay == 2
    assert td3.model.target_policy_noise == 0.2
    widths = [m.out_features for m in ddpg.model.actor.mu if isinstance(m, th.nn.Linear)]
    assert widths == [256, 256, 256, 1]
    assert ddpg.model.tau == pytest.approx(0.05)


@pytest.mark.parametrize("algo", ["ddpg", "td3", "dqn"])
def test_train_step_updates_networks_and_reports_td_errors(algo):
    agent, buffer = agent_for(algo)
    before = [p.detach().clone() for p in agent.model.policy.parameters()]
    stats = agent.train(n_batches=4, batch_size=32)
    assert agent.n_updates == 4
    assert np.isfinite(stats.critic_loss) and np.isfinite(stats.q_mean)
    assert (stats.actor_loss is None) == (algo == "dqn")
    after = list(agent.model.policy.parameters())
    assert any(not th.equal(a, b) for a, b in zip(before, after))
    assert len(buffer.updates) == 4
    for batch, td_error in buffer.updates:
        assert td_error.shape == (32,) and (td_error >= 0).all()


@pytest.mark.parametrize("algo", ["ddpg", "td3", "dqn"])
def test_abs_td_errors_are_what_a_step_sends_the_buffer(algo):
    # buffer.new_priority=td gives new transitions these |delta|: the same as a gradient step computes for a batch
    agent, buffer = agent_for(algo)
    rng_state = buffer.rng.bit_generator.state
    batch = buffer.sample(32)
    th.manual_seed(0)  # TD3's target smoothing draws noise
    expected = agent.abs_td_errors(batch)
    buffer.rng.bit_generator.state = rng_state  # the step draws the same batch
    th.manual_seed(0)
    agent.train(n_batches=1, batch_size=32)
    ((sent_batch, sent),) = buffer.updates
    np.testing.assert_array_equal(sent_batch.t, batch.t)
    assert expected.shape == (32,) and (expected > 0).all()
    np.testing.assert_allclose(sent, expected, rtol=1e-6)


@pytest.mark.parametrize("algo", ["ddpg", "td3", "dqn"])
def test_zero_importance_weights_leave_the_critic_unchanged(algo):
    agent, buffer = agent_for(algo)
    buffer.forced_weight = np.zeros(32, dtype=np.float32)
    critic = agent.model.q_net if algo == "dqn" else agent.model.critic
    before = [p.detach().clone() for p in critic.parameters()]
    agent.train(n_batches=1, batch_size=32)
    assert all(th.equal(a, b) for a, b in zip(before, critic.parameters()))


def _td_errors_with_optimistic_target(clip_target: bool) -> np.ndarray:
    agent, buffer = agent_for("ddpg", clip_target=clip_target)
    with th.no_grad():  # a target critic that says Q' = 1e4 everywhere
        for p in agent.model.critic_target.parameters():
            p.fill_(0.0)
        agent.model.critic_target.q_networks[0][-1].bias.fill_(1e4)
    agent.train(n_batches=1, batch_size=32)
    return buffer.updates[-1][1]


def test_td_target_is_clipped_to_the_sparse_reward_range():
    agent, _ = agent_for("ddpg")
    assert agent.model.target_bounds == (pytest.approx(-50.0), 0.0)  # [-1/(1-gamma), 0]
    assert _td_errors_with_optimistic_target(clip_target=True).max() < 10.0  # target clipped to <= 0
    assert _td_errors_with_optimistic_target(clip_target=False).min() > 9000.0  # r + 0.98 * 1e4


def test_action_l2_penalty_enters_the_actor_loss():
    losses = {}
    for weight in (0.0, 1000.0):
        agent, _ = agent_for("ddpg", action_l2=weight)
        losses[weight] = agent.train(n_batches=1, batch_size=64).actor_loss
    assert losses[1000.0] > losses[0.0] + 0.3  # mean(pi(s)^2) is about 1e-3 at the Xavier start


def test_normalizer_matches_running_mean_std_and_clips():
    norm = Normalizer(2, eps=0.01, clip=5.0)
    data = np.random.default_rng(0).normal([3.0, -2.0], [2.0, 0.001], size=(5000, 2))
    norm.update(data)
    out = norm(data)
    assert abs(out[:, 0].mean()) < 0.05 and abs(out[:, 0].std() - 1.0) < 0.05
    # std below eps: divided by eps, not by the tiny std
    assert np.abs(out[:, 1]).max() < 1.0
    assert np.abs(norm(np.array([[1e6, 0.0]]))).max() == 5.0
    raw = Normalizer(2, eps=0.01, clip=5.0, enabled=False)
    raw.update(data)
    np.testing.assert_allclose(raw(data[:3]), data[:3].astype(np.float32))


def test_greedy_actions_are_deterministic_batched_and_in_bounds():
    agent, _ = agent_for("td3")
    obs, goal = np.array([[1.0, 0.0], [2.0, 1.0], [1.0, 0.0]], np.float32), np.array([[3.0], [0.0], [3.0]], np.float32)
    a1, a2 = agent.act(obs, goal, explore=False), agent.act(obs, goal, explore=False)
    np.testing.assert_array_equal(a1, a2)
    assert a1.shape == (3, 1) and np.abs(a1).max() <= 1.0
    # same state and goal, same action (up to BLAS's rounding, which may differ between rows of one batch)
    np.testing.assert_allclose(a1[0], a1[2], rtol=1e-6, atol=1e-7)
    np.testing.assert_allclose(agent.act(obs[1:2], goal[1:2], explore=False), a1[1:2], rtol=1e-6)


@pytest.mark.parametrize("algo", ["ddpg", "td3", "dqn"])
def test_bfloat16_train_step_matches_float32_closely(algo):
    losses = {}
    for precision in ("float32", "bfloat16"):
        agent, buffer = agent_for(algo, precision=precision)
        stats = agent.train(n_batches=1, batch_size=64)
        losses[precision] = stats.critic_loss
        assert np.isfinite(stats.critic_loss) and all(p.dtype == th.float32 for p in agent.model.policy.parameters())
    # same seed, same batch, same weights: only the matmul precision differs
    assert losses["bfloat16"] == pytest.approx(losses["float32"], rel=0.05)


def torch_policy(agent, x: np.ndarray) -> np.ndarray:
    """What SB3's own networks output for normalized inputs ``x``: the actor's action, or the DQN's Q-values."""
    model = agent.model
    with th.no_grad():
        net = model.q_net if isinstance(model, HerlabDQN) else model.actor
        return net(th.from_numpy(x)).numpy()


@pytest.mark.parametrize("algo", ["ddpg", "td3", "dqn"])
def test_acting_policy_follows_the_networks_through_updates_loads_and_new_storage(algo):
    agent, _ = agent_for(algo)
    x = np.random.default_rng(1).normal(size=(5, agent.model.observation_space.shape[0])).astype(np.float32)

    def check():
        np.testing.assert_allclose(agent.policy(x), torch_policy(agent, x), rtol=1e-5, atol=1e-6)

    check()
    before = agent.policy(x).copy()
    agent.train(n_batches=3, batch_size=32)  # the optimizer steps the parameters in place
    assert not np.allclose(agent.policy(x), before)
    check()
    other, _ = agent_for(algo)
    other.train(n_batches=5, batch_size=32)
    agent.load_state_dict(other.state_dict())
    check()
    layer = agent.model.acting_network()[0]
    layer.weight.data = layer.weight.data * 2.0  # new storage: the numpy views must be rebuilt
    check()
    layer.bias = th.nn.Parameter(layer.bias.detach() + 1.0)  # a new parameter object
    check()


def test_acting_policy_refuses_layers_it_cannot_run():
    with pytest.raises(TypeError, match="Linear, ReLU and Tanh layers, not ELU"):
        herlab.algo.NumpyMLP(th.nn.Sequential(th.nn.Linear(2, 2), th.nn.ELU()))


def reference_train(model, n_batches: int, batch_size: int) -> None:
    """The seeds' DDPG/TD3/DQN updates written plainly with SB3's own forward calls and ``optimizer.step()``, one
    batch at a time: what herlab's leaner ``train()`` must reproduce exactly."""
    for _ in range(n_batches):
        data = herlab.algo.to_tensors([model.replay_buffer.sample(batch_size)], model.normalizer)
        model._n_updates += 1
        with th.no_grad():
            if isinstance(model, HerlabDQN):
                next_q = model.q_net_target(data.next_observation).max(dim=1, keepdim=True).values
            else:
                next_action = model.actor_target(data.next_observation)
                if model.target_policy_noise > 0:
                    noise = (th.randn_like(next_action) * model.target_policy_noise).clamp(
                        -model.target_noise_clip, model.target_noise_clip)
                    next_action = (next_action + noise).clamp(-1.0, 1.0)
                next_q = th.cat(model.critic_target(data.next_observation, next_action), dim=1)
                next_q = next_q.min(dim=1, keepdim=True).values
            target = (data.reward + (1.0 - data.done) * model.gamma * next_q).clamp(*model.target_bounds)
        if isinstance(model, HerlabDQN):
            current = [model.q_net(data.observation).gather(1, data.action.long())]
        else:
            current = model.critic(data.observation, data.action)
        loss = sum((data.weight * (q - target).pow(2)).mean() for q in current)
        optimizer = model.policy.optimizer if isinstance(model, HerlabDQN) else model.critic.optimizer
        actor_step = not isinstance(model, HerlabDQN) and model._n_updates % model.policy_delay == 0

        def actor_gradient():
            action = model.actor(data.observation)
            actor_loss = -model.critic.q1_forward(data.observation, action).mean()
            actor_loss = actor_loss + model.action_l2 * action.pow(2).mean()
            model.actor.optimizer.zero_grad()
            actor_loss.backward()

        simultaneous = getattr(model, "update_order", None) == "simultaneous"
        if actor_step and simultaneous:  # baselines: the actor's gradient through the critic before its step
            actor_gradient()
        optimizer.zero_grad()  # also drops what the actor's backward left in the critic
        loss.backward()
        if isinstance(model, HerlabDQN):
            th.nn.utils.clip_grad_norm_(model.policy.parameters(), model.max_grad_norm)
        optimizer.step()
        if actor_step:
            if not simultaneous:
                actor_gradient()
            model.actor.optimizer.step()


def herlab_and_reference_ends(algo: str, prioritized: bool, monkeypatch) -> dict:
    """label -> (parameters, optimizer states, buffer RNG state) after 5 steps of herlab's train() ('herlab') and of
    :func:`reference_train` ('reference') from the same start (IS weights random when prioritized)."""
    monkeypatch.setattr(herlab.algo, "TARGET_PASS_ROWS", 32)  # one target pass per batch, as the reference does
    ends = {}
    for label in ("herlab", "reference"):
        agent, buffer = agent_for(algo)
        buffer.prioritized = prioritized
        if prioritized:
            buffer.forced_weight = np.random.default_rng(3).uniform(0.1, 1.0, 32).astype(np.float32)
        th.manual_seed(0)  # TD3's target smoothing noise
        if label == "herlab":
            agent.train(n_batches=5, batch_size=32)
        else:
            reference_train(agent.model, 5, 32)
        optimizers = agent._optimizers()
        ends[label] = (
            [p.detach().clone() for p in agent.model.policy.parameters()],
            [s for name in sorted(optimizers) for s in optimizers[name].state_dict()["state"].values()],
            buffer.rng.bit_generator.state,
        )
    return ends


@pytest.mark.parametrize("algo", ["ddpg", "td3", "dqn"])
@pytest.mark.parametrize("prioritized", [False, True])
def test_train_is_the_plain_update_through_sb3s_networks_exactly(algo, prioritized, monkeypatch):
    """herlab's train() skips SB3's feature extractors and Optimizer.step's bookkeeping; with torch's own matmuls
    (herlab.precision.ONEDNN off) the parameters, Adam state and draws must be bit for bit the plain update's."""
    monkeypatch.setattr(herlab.precision, "ONEDNN", False)
    ends = herlab_and_reference_ends(algo, prioritized, monkeypatch)
    (params, states, rng), (ref_params, ref_states, ref_rng) = ends["herlab"], ends["reference"]
    assert rng == ref_rng
    assert all(th.equal(a, b) for a, b in zip(params, ref_params))
    assert len(states) == len(ref_states) > 0
    for state, ref in zip(states, ref_states):
        assert state.keys() == ref.keys() and all(th.equal(state[k], ref[k]) for k in state)


@pytest.mark.parametrize("algo", ["ddpg", "td3", "dqn"])
@pytest.mark.parametrize("prioritized", [False, True])
def test_train_through_onednn_is_the_plain_update_to_float32_rounding(algo, prioritized, monkeypatch):
    """herlab's CPU path sends every Linear to oneDNN, whose sums round in another order than torch's MKL calls:
    after 5 steps the parameters may differ in float32's last digits, not more (a wrong gradient moves them by
    about the learning rate, 1e-3, in the first step)."""
    assert herlab.precision.ONEDNN  # torch's x86 and aarch64 CPU wheels have oneDNN
    ends = herlab_and_reference_ends(algo, prioritized, monkeypatch)
    (params, _, rng), (ref_params, _, ref_rng) = ends["herlab"], ends["reference"]
    assert rng == ref_rng
    for a, b in zip(params, ref_params):
        th.testing.assert_close(a, b, rtol=1e-4, atol=2e-5)


@pytest.mark.parametrize(
    "optimizer_class, options",
    [
        (th.optim.Adam, dict(fused=True)),
        (th.optim.Adam, dict(foreach=True, amsgrad=True, weight_decay=0.01)),
        (th.optim.Adam, dict(foreach=False, maximize=True)),
        (th.optim.AdamW, dict(weight_decay=0.1)),
    ],
)
def test_adam_step_is_optimizer_step(optimizer_class, options):
    """adam_step() must leave parameters and optimizer state exactly where optimizer.step() does, from the first
    step (which creates the state) on, for two parameter groups and a parameter without a gradient."""
    runs = []
    for use_adam_step in (False, True):
        th.manual_seed(0)
        net = th.nn.Sequential(th.nn.Linear(4, 8), th.nn.ReLU(), th.nn.Linear(8, 2))
        idle = th.nn.Parameter(th.ones(3))
        groups = [{"params": net[0].parameters()}, {"params": [*net[2].parameters(), idle], "lr": 0.01}]
        optimizer = optimizer_class(groups, lr=1e-3, **options)
        for step in range(4):
            optimizer.zero_grad()
            net(th.randn(16, 4)).pow(2).mean().backward()
            herlab.algo.adam_step(optimizer) if use_adam_step else optimizer.step()
        runs.append(([p.detach().clone() for p in [*net.parameters(), idle]], optimizer.state_dict()["state"]))
    (params, state), (ref_params, ref_state) = runs
    assert all(th.equal(a, b) for a, b in zip(params, ref_params))
    assert state.keys() == ref_state.keys() and len(state) == 4  # idle never stepped, so it has no state
    for key in state:
        assert all(th.equal(state[key][k], ref_state[key][k]) for k in state[key])


def test_dense_and_sparse_rewards_are_clipped_alike():
    """The shaped preset's arms differ only in the reward: baselines clips both to [-1/(1-gamma), 0]."""
    bounds = {}
    for env in ("fetch_push", "fetch_push_dense"):
        cfg = typed_cfg([f"env={env}"])
        task = make_task(cfg.env, discrete=False)
        buffer = ReplayBuffer(task, 1000, "future", 0.8, np.random.default_rng(0))
        exploration = Exploration(NoNoiseConfig(random_eps=0.0), task.action_dim, False, np.random.default_rng(0))
        bounds[env] = build_agent(cfg.algo, task, buffer, exploration, seed=0).model.target_bounds
    assert bounds["fetch_push"] == bounds["fetch_push_dense"] == (pytest.approx(-50.0), 0.0)


@pytest.mark.parametrize("relabel_probability", [0.0, 0.8])
def test_normalizer_learns_from_relabeled_transitions_by_default(relabel_probability):
    """baselines' rule: the goal statistics are those of the goals the learner is trained on, so they follow k;
    the state statistics are those of s_0 .. s_{L-1}. Desired goals are -100, achieved goals 0 .. 50."""
    cfg = typed_cfg([]).algo
    assert cfg.normalizer_update == "relabeled"
    task = line_task(50)
    buffer = ReplayBuffer(task, 100_000, "future", relabel_probability, np.random.default_rng(0))
    normalizer = herlab.algo.ObsGoalNormalizer(task.obs_dim, task.goal_dim, cfg)
    for n in range(200):
        episode = line_episode(50)
        normalizer.update(episode, buffer, buffer.add_episode(episode))
    # a future goal of t ~ U{0..49} is s_i, i ~ U{t+1..50}: E[i] = (51 + 24.5) / 2 = 37.75
    relabeled_share = (normalizer.goal.mean[0] + 100.0) / (100.0 + 37.75)
    assert abs(relabeled_share - relabel_probability) < 0.02
    assert abs(normalizer.obs.mean[0] - 24.5) < 0.5  # s_0 .. s_49, never s_50


def test_normalizer_starts_as_baselines_with_a_count_of_one():
    """baselines' Normalizer: sums of x and x^2 and a count that starts at 1 (SB3's RunningMeanStd starts at a
    count of 1e-4 with var 1); its mean and std variables are 0 and 1 until the first recompute_stats, so before
    any data it only clips; after x = 3 its mean is 3 / 2, its variance 9 / 2 - 9 / 4."""
    norm = Normalizer(1, eps=0.01, clip=5.0)
    assert norm(np.array([[1.0], [-2.5], [7.0]]))[:, 0].tolist() == [1.0, -2.5, 5.0]  # (x - 0) / 1, clipped
    assert norm.mean[0] == 0.0 and norm.std[0] == 1.0
    norm.update(np.array([[3.0]]))
    assert norm.mean[0] == pytest.approx(1.5) and norm.std[0] == pytest.approx(np.sqrt(4.5 - 2.25))
    restored = Normalizer(1, eps=0.01, clip=1e9)
    restored.load_state_dict(norm.state_dict())
    assert restored.mean[0] == norm.mean[0] and restored.std[0] == norm.std[0]
    fresh = Normalizer(1, eps=0.01, clip=1e9)
    fresh.load_state_dict(Normalizer(1, eps=0.01, clip=1e9).state_dict())
    assert fresh.std[0] == 1.0  # a checkpoint of a normalizer without data restores one without data


def test_normalizer_averages_the_workers_statistics_as_baselines_mpi_does():
    """N baselines workers each sum their own rows and average sum, sumsq and count over the workers (count 1 +
    mean rows per worker); herlab's one normalizer of all rows must end with the same mean and std, which differ
    from pooling all rows with a count of 1 + all rows (the pseudo-observation at 0 weighs N times more)."""
    rng = np.random.default_rng(3)
    per_worker = [rng.normal(2.0, 0.5, size=(4, 1)) for _ in range(8)]
    averaged = Normalizer(1, eps=0.01, clip=1e9, workers=8)
    averaged.update(np.concatenate(per_worker))
    count = 1 + np.mean([len(x) for x in per_worker])
    mean = np.mean([x.sum() for x in per_worker]) / count
    var = np.mean([np.square(x).sum() for x in per_worker]) / count - mean**2
    assert averaged.mean[0] == pytest.approx(mean, rel=1e-12) and averaged.std[0] == pytest.approx(np.sqrt(var))
    pooled = Normalizer(1, eps=0.01, clip=1e9)
    pooled.update(np.concatenate(per_worker))
    assert abs(pooled.mean[0] - averaged.mean[0]) > 0.1  # 32/33 against 4/5 of the rows' mean, about 2


def test_normalizer_episode_rule_folds_in_the_raw_episode():
    cfg = typed_cfg(["algo.normalizer_update=episode"]).algo
    task = line_task(50)
    buffer = ReplayBuffer(task, 10_000, "future", 0.8, np.random.default_rng(0))
    normalizer = herlab.algo.ObsGoalNormalizer(task.obs_dim, task.goal_dim, cfg)
    episode = line_episode(50)
    normalizer.update(episode, buffer, buffer.add_episode(episode))
    # baselines' count starts at 1, a pseudo-observation at 0: mean = sum / (n + 1)
    assert normalizer.obs.mean[0] == pytest.approx(sum(range(51)) / 52, abs=1e-9)  # s_0 .. s_50
    assert normalizer.goal.mean[0] == pytest.approx((-100.0 * 50 + sum(range(1, 51))) / 101, abs=1e-9)


@pytest.mark.parametrize("algo", ["ddpg", "dqn"])
def test_the_acting_copy_equals_the_trained_network_after_every_cycle(algo):
    """The GPU path's acting copy, exercised on the CPU: after each cycle's gradient steps (and each load) the CPU
    copy holds the trained policy network's parameters and acts exactly as that network does."""
    from herlab.trainer import Trainer

    env = ["env=bit_flip", "env.n_bits=6"] if algo == "dqn" else ["env=fetch_reach"]
    trainer = Trainer(typed_cfg([f"algo={algo}", *env, "budget=tiny", "budget.cycles=3", "budget.batches_per_cycle=8",
                                 "budget.batch_size=64", "progress=false"]))
    agent = trainer.agent
    agent.use_acting_copy()
    trained = agent.model.acting_network()
    assert agent.acting_copy is not trained
    assert all(c.data_ptr() != t.data_ptr() for c, t in zip(agent.acting_copy.parameters(), trained.parameters()))
    rng = np.random.default_rng(0)
    states = rng.normal(size=(5, agent.task.obs_dim)).astype(np.float32)
    goals = rng.normal(size=(5, agent.task.goal_dim)).astype(np.float32)
    checked, before = [], [p.detach().clone() for p in agent.acting_copy.parameters()]
    train = agent.train

    def train_and_compare(n_batches, batch_size):
        stats = train(n_batches, batch_size)
        for copied, original in zip(agent.acting_copy.parameters(), trained.parameters()):
            assert th.equal(copied, original.detach().cpu())
        with th.no_grad():
            expected = trained(th.from_numpy(agent.normalizer(states, goals))).numpy()
        if agent.task.discrete:
            expected = expected.argmax(axis=1)
        np.testing.assert_allclose(agent.act(states, goals, explore=False), expected, rtol=1e-5, atol=1e-6)
        checked.append(True)
        return stats

    agent.train = train_and_compare
    for _ in range(2):
        trainer.run_epoch()
    assert len(checked) == 2 * 3  # every cycle of both epochs
    assert any(not th.equal(b, a) for b, a in zip(before, agent.acting_copy.parameters()))  # it did follow training
    state = agent.state_dict()
    with th.no_grad():
        for p in trained.parameters():
            p.add_(1.0)  # the trained network moves on; a load must bring the copy back with it
    agent.load_state_dict(state)
    assert all(th.equal(c, t) for c, t in zip(agent.acting_copy.parameters(), trained.parameters()))
    trainer.close()


def test_devices_are_checked_before_any_work():
    from herlab.config import ConfigError

    with pytest.raises(ConfigError, match="device='tpu' is not allowed: .*auto, cpu, cuda or cuda:N"):
        typed_cfg(["device=tpu"])
    if th.cuda.is_available():  # a GPU machine: cuda is taken, and auto picks it
        assert typed_cfg(["device=cuda"]).device == "cuda"
        assert herlab.algo.resolve_device("auto").type == "cuda"
    else:  # these machines: cuda is refused with the reason, and auto is the CPU
        with pytest.raises(ConfigError, match="device='cuda' is not allowed: .*no CUDA device"):
            typed_cfg(["device=cuda"])
        assert herlab.algo.resolve_device(typed_cfg().device) == th.device("cpu")


# -- precision ---------------------------------------------------------------------------------------------------


def critic_at(q_value: float, width: int = 256) -> th.nn.Sequential:
    """A 3 x ``width`` ReLU critic whose output sits near ``q_value`` (its head's bias), as a trained critic of a
    task with returns of -1/(1-gamma) does."""
    th.manual_seed(0)
    net = th.nn.Sequential(th.nn.Linear(32, width), th.nn.ReLU(), th.nn.Linear(width, width), th.nn.ReLU(),
                           th.nn.Linear(width, 1))
    with th.no_grad():
        net[-1].weight.mul_(0.1)
        net[-1].bias.fill_(q_value)
    return net


def test_bfloat16_keeps_q_values_targets_and_td_errors_at_float32_resolution():
    """At Q = -20 bfloat16 can only say -20, -19.875, ...: a bfloat16 head gave a batch of 256 two distinct Q
    values. herlab keeps each network's output layer in float32, so Q, y and delta keep float32's resolution."""
    net = critic_at(-20.0)
    x = th.randn(256, 32, generator=th.Generator().manual_seed(1))
    with th.no_grad():
        exact = net(x)
        mixed = herlab.algo.forward(net, x, "bfloat16")
        with th.autocast("cpu", dtype=th.bfloat16):  # the whole network autocast, as herlab once did
            whole = net(x).float()
    assert mixed.dtype == th.float32
    assert len(th.unique(whole)) <= 8  # the rounding this test is about: steps of 0.125
    assert len(th.unique(mixed)) > 200
    assert (mixed - exact).abs().max() < 0.05  # hidden-layer rounding only, well under a bfloat16 step at -20
    reward, gamma = -th.ones(256, 1), 0.98
    target, target_exact = reward + gamma * mixed, reward + gamma * exact
    assert len(th.unique(target)) > 200 and (target - target_exact).abs().max() < 0.05
    td_error = mixed.flip(0) - target  # another row's Q against this row's target
    assert len(th.unique(td_error)) > 200


def test_onednn_linear_without_a_bias():
    x = th.randn(64, 40, requires_grad=True)
    weight = th.randn(24, 40, requires_grad=True)
    herlab.precision.OneDNNLinear.apply(x, weight, None, True).square().sum().backward()
    ref_x, ref_w = x.detach().requires_grad_(True), weight.detach().requires_grad_(True)
    th.relu(th.nn.functional.linear(ref_x, ref_w)).square().sum().backward()
    th.testing.assert_close(x.grad, ref_x.grad, rtol=1e-5, atol=1e-4)
    th.testing.assert_close(weight.grad, ref_w.grad, rtol=1e-5, atol=1e-4)


TRAINED_CRITIC = REPO / "tests" / "data" / "fetch_push_critic.pt"


def trained_critic_q_and_td(precision: str, q_shift: float = 0.0):
    """Q(s, a), y and delta of the committed batch under the committed FetchPush critic (tests/data, with the
    command that made it in make_trained_critic.py), with ``q_shift`` added to the critic's and the target critic's
    head bias: their hidden layers as trained, their outputs moved to another range of Q."""
    saved = th.load(TRAINED_CRITIC, weights_only=False)
    nets = {}
    for name, width_in, width_out in (("critic", 32, 1), ("critic_target", 32, 1), ("actor_target", 28, 4)):
        layers = [th.nn.Linear(width_in, 256), th.nn.ReLU(), th.nn.Linear(256, 256), th.nn.ReLU(),
                  th.nn.Linear(256, 256), th.nn.ReLU(), th.nn.Linear(256, width_out)]
        net = th.nn.Sequential(*layers, *([th.nn.Tanh()] if name == "actor_target" else []))
        net.load_state_dict(saved[name])
        if name != "actor_target":
            with th.no_grad():
                net[-1].bias += q_shift
        nets[name] = net
    batch = saved["batch"]
    with th.no_grad():
        q = herlab.algo.forward(nets["critic"], th.cat([batch["observation"], batch["action"]], 1), precision)
        next_action = herlab.algo.forward(nets["actor_target"], batch["next_observation"], precision)
        next_q = herlab.algo.forward(nets["critic_target"], th.cat([batch["next_observation"], next_action], 1),
                                     precision)
        low, high = saved["target_bounds"]
        y = (batch["reward"] + saved["gamma"] * next_q).clamp(low + q_shift, high + q_shift)
    return q, y, q - y


@pytest.mark.parametrize("q_shift", [0.0, -18.0])
def test_bfloat16_q_and_td_errors_of_a_trained_critic_stay_within_a_bound(q_shift):
    """Issue 45's check on a trained critic: on the same 1,024 transitions of a FetchPush run (8 workers, float32,
    the registered test's seed 0 after 15 epochs, test success 0.88), Q, y and delta in bfloat16 (hidden layers)
    against float32, as trained (Q about -2) and with its heads moved to Q about -20. The output layers are
    float32, so the differences are the hidden layers' rounding alone and the same at -20 as at -2 (a bfloat16 head
    would round Q = -20 to steps of 0.125)."""
    q32, y32, delta32 = trained_critic_q_and_td("float32", q_shift)
    q16, y16, delta16 = trained_critic_q_and_td("bfloat16", q_shift)
    centre = float(q32.mean())
    assert abs(centre - (-2.0 + q_shift)) < 1.5  # the range of Q the case is about
    assert len(th.unique(q16)) > 1000  # no bfloat16 steps in Q
    # measured on the committed file (seed 0 after its 15 epochs, Q from -24.7 to 0.2 as trained): largest
    # differences 0.18 (Q), 0.20 (y), 0.16 (delta), means 0.005-0.008, the same at both ranges; bounds near 3x
    for exact, mixed in ((q32, q16), (y32, y16), (delta32, delta16)):
        difference = (mixed - exact).abs()
        assert float(difference.max()) < 0.5 and float(difference.mean()) < 0.025
    # what bfloat16 changes in the TD errors is a small part of them (measured 7% at -2, 4% at -20)
    assert float((delta16 - delta32).abs().mean()) < 0.3 * float(delta32.abs().mean())


def test_float32_forward_is_the_network_itself(monkeypatch):
    net = critic_at(-5.0)
    x = th.randn(64, 32)
    th.testing.assert_close(herlab.algo.forward(net, x, "float32"), net(x), rtol=1e-5, atol=1e-5)  # oneDNN
    monkeypatch.setattr(herlab.precision, "ONEDNN", False)
    assert th.equal(herlab.algo.forward(net, x, "float32"), net(x))  # torch's own layers


@pytest.mark.parametrize("relu", [False, True])
@pytest.mark.parametrize("dtype", [th.float32, th.bfloat16])
def test_onednn_linear_has_torchs_values_and_gradients(relu, dtype):
    """OneDNNLinear against torch's linear (and ReLU) under autocast, the path it replaces: output, dL/dx, dL/dW
    and dL/db, the weight's gradient in float32 as the optimizer needs it; bfloat16 to its 8-bit mantissa."""
    g = th.Generator().manual_seed(0)
    x = th.randn(300, 40, generator=g)
    weight = th.randn(24, 40, generator=g, requires_grad=True)
    bias = th.randn(24, generator=g, requires_grad=True)
    upstream = th.randn(300, 24, generator=g)
    outputs = {}
    for path in ("onednn", "torch"):
        xi = x.to(dtype).requires_grad_(True)
        weight.grad = bias.grad = None
        if path == "onednn":
            y = herlab.precision.OneDNNLinear.apply(xi, weight, bias, relu)
        else:
            with th.autocast("cpu", dtype=th.bfloat16, enabled=dtype == th.bfloat16):
                y = th.nn.functional.linear(xi, weight, bias)
                y = th.relu(y) if relu else y
        (y.float() * upstream).sum().backward()
        outputs[path] = (y.float(), xi.grad.float(), weight.grad.clone(), bias.grad.clone())
        assert y.dtype == dtype and weight.grad.dtype == th.float32
    tolerance = dict(rtol=1e-5, atol=1e-4) if dtype == th.float32 else dict(rtol=2e-2, atol=0.15)
    for mine, theirs in zip(outputs["onednn"], outputs["torch"]):
        th.testing.assert_close(mine, theirs, **tolerance)
    if relu:
        assert (outputs["onednn"][0] == 0).float().mean() > 0.3  # the ReLU did cut


def test_bfloat16_is_refused_on_a_cpu_without_native_bfloat16(monkeypatch):
    """The capability is faked, so the test runs alike on every machine."""
    monkeypatch.setattr(herlab.precision, "cpu_flags", lambda: {"avx2", "fma"})
    with pytest.raises(herlab.config.ConfigError) as err:
        typed_cfg(["algo.precision=bfloat16", "device=cpu"])
    message = str(err.value)
    assert "algo.precision='bfloat16'" in message and "'float32'" in message
    assert th.backends.cpu.get_cpu_capability() in message  # what this CPU has
    for native in ("amx_bf16", "avx512_bf16"):
        monkeypatch.setattr(herlab.precision, "cpu_flags", lambda native=native: {"avx2", native})
        assert typed_cfg(["algo.precision=bfloat16", "device=cpu"]).algo.precision == "bfloat16"


@pytest.mark.parametrize("preset", ["her_vs_ddpg", "strategies", "k", "shaped", "per_vs_her", "hgr", "noise_algo"])
def test_no_preset_trains_in_bfloat16(preset):
    """Issue 45's registered test did not show bfloat16 learning as float32 does, so every preset trains in
    float32."""
    for env in ("fetch_push", "fetch_slide", "fetch_pick_and_place"):
        assert typed_cfg([f"+sweep={preset}", f"env={env}"]).algo.precision == "float32", env


# -- DDPG as baselines computes it -----------------------------------------------------------------------------


def test_ddpg_takes_both_gradients_from_the_networks_before_the_step():
    """update_order=simultaneous (DDPG's default): the actor's first step is the same whether or not the critic
    steps in between; critic_first (TD3's order) takes the actor's gradient through the stepped critic."""
    def actor_after_one_step(order, critic_lr):
        agent, _ = agent_for("ddpg", update_order=order)
        for group in agent.model.critic.optimizer.param_groups:
            group["lr"] = critic_lr
        agent.train(n_batches=1, batch_size=64)
        return [p.detach().clone() for p in agent.model.actor.parameters()]

    simultaneous = actor_after_one_step("simultaneous", 1e-3)
    assert all(th.equal(a, b) for a, b in zip(simultaneous, actor_after_one_step("simultaneous", 0.5)))
    critic_first = actor_after_one_step("critic_first", 0.5)
    assert not all(th.equal(a, b) for a, b in zip(simultaneous, critic_first))
    assert typed_cfg([]).algo.update_order == "simultaneous"
    assert typed_cfg(["algo=td3"]).algo.update_order == "critic_first"


def test_xavier_initialisation_with_zero_biases_and_targets_equal_to_the_online_networks():
    agent, _ = agent_for("ddpg")
    model = agent.model
    for net in (model.actor, model.critic):
        for layer in (m for m in net.modules() if isinstance(m, th.nn.Linear)):
            fan_in, fan_out = layer.weight.shape[1], layer.weight.shape[0]
            bound = (6.0 / (fan_in + fan_out)) ** 0.5  # Glorot uniform
            assert layer.weight.abs().max() <= bound and layer.weight.abs().max() > 0.9 * bound
            assert th.count_nonzero(layer.bias) == 0
    for online, target in ((model.actor, model.actor_target), (model.critic, model.critic_target)):
        assert all(th.equal(a, b) for a, b in zip(online.parameters(), target.parameters()))
    torch_init, _ = agent_for("ddpg", init="torch")
    assert any(th.count_nonzero(layer.bias) > 0 for layer in torch_init.model.actor.modules()
               if isinstance(layer, th.nn.Linear))


def test_ddpg_never_smooths_its_target_whatever_sb3_sets():
    """SB3's DDPG is a TD3 whose target_policy_noise is 0; herlab's DDPG has no smoothing branch at all, so a change
    of SB3's default could not switch it on."""
    agent, buffer = agent_for("ddpg")
    data = herlab.algo.to_tensors([buffer.sample(64)], agent.normalizer)
    plain = agent.model.td_target(data)
    agent.model.target_policy_noise, agent.model.target_noise_clip = 0.5, 0.5
    state = th.get_rng_state()
    assert th.equal(agent.model.td_target(data), plain)
    assert th.equal(th.get_rng_state(), state)  # no noise drawn
