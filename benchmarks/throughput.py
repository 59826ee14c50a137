"""Training throughput: herlab against stable-baselines3 and against the hardware limit, in one command.

    python benchmarks/throughput.py            # FetchPush, paper schedule, 2 epochs x 50 cycles per run
    python benchmarks/throughput.py --quick    # 1 epoch x 10 cycles per run, fewer repeats

Everything runs with one torch thread, except the 8-worker rows that say otherwise. Sections:

1. env steps/s of whole training runs (FetchPush, paper schedule: cycles of 2 episodes then 40 batches of 256,
   3x256 nets, 20 test episodes per epoch) for herlab and for plain SB3 DDPG/TD3 + HerReplayBuffer (future, k=4)
   configured the same (SB3 evaluates through EvalCallback at the same points); herlab with per and hgr; herlab
   with n_envs = 1, 2, 4 (4 episodes per cycle, subprocess envs). Each run has a fresh process to itself; runs
   are interleaved over rounds so machine drift cancels; the table shows the median over rounds.
   Then 8 emulated workers (budget.workers=8, the schedule of the Push, Slide and PickAndPlace presets: 16
   episodes per cycle in 16 envs, 40 batches of 2048, 160 test episodes): float32 with torch's own matmuls (MKL,
   herlab's before issue 45), float32 and bfloat16 by oneDNN at 1 torch thread, and at all cores and with the 16
   envs in subprocesses. `--workers` runs only this table (at 1 thread unless `--all-cores`), prints the
   bfloat16/float32 ratio of the whole run and where an 8-worker cycle's time goes in each precision, with the
   most any update precision could give; every table warns of rows that shared the cores with other work or whose
   rounds disagree. `--blas` compares numpy's BLAS on 1 thread, herlab's setting, with all cores.
   `--updates` runs only the cost of one gradient step at batch 256 and 2048 (float32 by torch's matmuls, float32
   and bfloat16 by herlab's oneDNN layers), each in a fresh process.
2. The cost of one gradient update (DDPG, batch 256): herlab, SB3, and a minimal PyTorch loop of the same networks
   (the practical limit), and the FLOP-bound time from a matmul benchmark of the same sizes; the same with 3x8
   nets, where what is measured is each implementation's own cost per step.
3. 4 tiny-budget runs through the joblib launcher with 2 jobs vs one after another.
4. Peak memory of a process holding a full 1e6-transition buffer (her, per, hgr) and training from it.
5. Where a herlab DDPG+HER cycle's time goes (the functions doing each part are timed during one run), and the
   float32 ceiling: how much faster that run would be if its updates cost no more than the minimal PyTorch loop's
   and collection no more than the env's own step, as a ratio to herlab and to SB3.

The last line is ``herlab/sb3 env-steps ratio: X.XX`` (DDPG+HER); ``--ratio`` runs only the two rows it compares.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Optional

# herlab's own setting (herlab/__init__.py), which it can only apply where numpy is not imported yet: this script
# imports numpy first, and the breakdown runs train in this process
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402
import torch as th  # noqa: E402
from omegaconf import OmegaConf  # noqa: E402

from herlab.precision import native_bfloat16  # noqa: E402
from herlab.run_folder import cpu_model  # noqa: E402

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

ENV_ID = "FetchPush-v4"
# the SB3 and minimal runs test as many episodes per epoch as herlab's budget=paper (baselines' 10 x 2)
TEST_EPISODES = int(OmegaConf.load(REPO / "conf" / "budget" / "paper.yaml").eval_episodes)


def herlab_config(overrides, threads: int = 1):
    from hydra import compose, initialize_config_dir
    from hydra.core.global_hydra import GlobalHydra

    from herlab.config import register, to_config
    from herlab.validation import validate

    register()
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(REPO / "conf"), version_base="1.3"):
        cfg = to_config(compose(config_name="config", overrides=list(overrides)))
    validate(cfg)
    cfg.torch_threads = threads
    return cfg


def schedule(epochs: int, cycles: int, episodes: int = 2):
    # n_envs=1: one env, as the SB3 and minimal-loop runs it is compared with (herlab's default steps a cycle's 2
    # episodes together); the n_envs rows vary it.
    return ["env=fetch_push", "budget=paper", f"budget.epochs={epochs}", f"budget.cycles={cycles}",
            f"budget.episodes_per_cycle={episodes}", "n_envs=1", "progress=false"]


def herlab_steps_per_s(overrides, threads: int = 1) -> float:
    from herlab.trainer import train

    cfg = herlab_config(overrides, threads)
    with tempfile.TemporaryDirectory() as folder:
        start = time.perf_counter()
        train(cfg, Path(folder))
        wall = time.perf_counter() - start
    b = cfg.budget
    return b.epochs * b.cycles * b.cycle_episodes * 50 / wall


def sb3_steps_per_s(algo: str, epochs: int, cycles: int) -> float:
    import gymnasium as gym
    import gymnasium_robotics
    from stable_baselines3 import DDPG, TD3, HerReplayBuffer
    from stable_baselines3.common.callbacks import EvalCallback
    from stable_baselines3.common.noise import NormalActionNoise

    gym.register_envs(gymnasium_robotics)
    th.set_num_threads(1)
    start = time.perf_counter()  # like herlab's, SB3's time includes building the envs and the model
    env, eval_env = gym.make(ENV_ID), gym.make(ENV_ID)
    learner = {"ddpg": DDPG, "td3": TD3}[algo]
    model = learner(
        # learning_starts=0: SB3 trains after the first 2 episodes, as herlab does after its first cycle.
        "MultiInputPolicy", env, learning_rate=1e-3, buffer_size=1_000_000, learning_starts=0, batch_size=256,
        tau=0.05, gamma=0.98, train_freq=(2, "episode"), gradient_steps=40,
        action_noise=NormalActionNoise(np.zeros(4), 0.2 * np.ones(4)), replay_buffer_class=HerReplayBuffer,
        replay_buffer_kwargs=dict(n_sampled_goal=4, goal_selection_strategy="future"),
        policy_kwargs=dict(net_arch=[256, 256, 256]), seed=0, device="cpu", verbose=0,
    )
    steps = epochs * cycles * 100
    evaluate = EvalCallback(eval_env, n_eval_episodes=TEST_EPISODES, eval_freq=cycles * 100, verbose=0)
    model.learn(total_timesteps=steps, callback=evaluate)
    return steps / (time.perf_counter() - start)


def update_costs(n: int, width: int = 256) -> dict:
    """ms per DDPG gradient update (batch 256, 3 hidden layers of ``width``): herlab, SB3, minimal PyTorch; and, for
    the paper's width 256, the FLOP-bound time. With narrow layers the matmuls cost next to nothing, so what is
    left is each implementation's own cost per step: Python, op dispatch, autograd, the optimizer's bookkeeping."""
    from herlab.trainer import Trainer

    out = {}
    arch = f"algo.net_arch=[{width},{width},{width}]"
    trainer = Trainer(herlab_config(schedule(1, 1) + ["budget.batches_per_cycle=0", arch]))
    for _ in range(4):
        trainer.run_epoch()
    trainer.agent.train(5, 256)
    start = time.perf_counter()
    trainer.agent.train(n, 256)
    out["herlab"] = (time.perf_counter() - start) / n * 1000

    import gymnasium as gym
    import gymnasium_robotics
    from stable_baselines3 import DDPG, HerReplayBuffer

    gym.register_envs(gymnasium_robotics)
    env = gym.make(ENV_ID)
    model = DDPG("MultiInputPolicy", env, buffer_size=100_000, batch_size=256, learning_starts=0, tau=0.05,
                 gamma=0.98, train_freq=(2, "episode"), gradient_steps=0, replay_buffer_class=HerReplayBuffer,
                 replay_buffer_kwargs=dict(n_sampled_goal=4, goal_selection_strategy="future"),
                 policy_kwargs=dict(net_arch=[width] * 3), device="cpu", verbose=0)
    model.learn(total_timesteps=400)
    model.train(gradient_steps=5, batch_size=256)
    start = time.perf_counter()
    model.train(gradient_steps=n, batch_size=256)
    out["sb3"] = (time.perf_counter() - start) / n * 1000

    out["pytorch"], flops = minimal_ddpg_update(n, width)
    if width == 256:  # the matmul benchmark is of 256-wide layers
        out["flop_bound"] = flops / matmul_flops_per_s() * 1000
    return out


def mlp(sizes, out_act=None):
    layers = []
    for i, (a, b) in enumerate(zip(sizes[:-1], sizes[1:])):
        layers.append(th.nn.Linear(a, b))
        if i < len(sizes) - 2:
            layers.append(th.nn.ReLU())
    if out_act:
        layers.append(out_act)
    return th.nn.Sequential(*layers)


class MinimalDDPG:
    """The DDPG update written as plainly as PyTorch allows: 3x256 actor and critic (3x``width``), fused Adam,
    target clipped to [-50, 0], action L2 1.0, the critic frozen during the actor's backward pass."""

    def __init__(self, obs_dim: int = 25 + 3, act_dim: int = 4, width: int = 256) -> None:
        self.actor, self.critic = self.nets(obs_dim, act_dim, width)
        self.actor_target, self.critic_target = self.nets(obs_dim, act_dim, width)
        self.actor_target.load_state_dict(self.actor.state_dict())
        self.critic_target.load_state_dict(self.critic.state_dict())
        self.actor_opt = th.optim.Adam(self.actor.parameters(), 1e-3, fused=True)
        self.critic_opt = th.optim.Adam(self.critic.parameters(), 1e-3, fused=True)

    @staticmethod
    def nets(obs_dim, act_dim, width):
        hidden = [width] * 3
        return mlp([obs_dim, *hidden, act_dim], th.nn.Tanh()), mlp([obs_dim + act_dim, *hidden, 1])

    def step(self, s, a, r, s2) -> None:
        with th.no_grad():
            y = (r + 0.98 * self.critic_target(th.cat([s2, self.actor_target(s2)], 1))).clamp(-50, 0)
        critic_loss = (self.critic(th.cat([s, a], 1)) - y).pow(2).mean()
        self.critic_opt.zero_grad()
        critic_loss.backward()
        self.critic_opt.step()
        self.critic.requires_grad_(False)
        pi = self.actor(s)
        actor_loss = -self.critic(th.cat([s, pi], 1)).mean() + pi.pow(2).mean()
        self.actor_opt.zero_grad()
        actor_loss.backward()
        self.actor_opt.step()
        self.critic.requires_grad_(True)

    @th.no_grad()
    def update_targets(self, tau: float = 0.05) -> None:
        for net, target in ((self.actor, self.actor_target), (self.critic, self.critic_target)):
            th._foreach_lerp_(list(target.parameters()), list(net.parameters()), tau)


def minimal_ddpg_update(n: int, width: int = 256):
    """ms per update of :class:`MinimalDDPG` on a fixed batch of 256, and the update's matmul FLOPs."""
    obs_dim, act_dim, batch = 25 + 3, 4, 256
    learner = MinimalDDPG(obs_dim, act_dim, width)
    s, s2 = th.randn(batch, obs_dim), th.randn(batch, obs_dim)
    a, r = th.rand(batch, act_dim) * 2 - 1, -th.rand(batch, 1).round()
    for _ in range(5):
        learner.step(s, a, r, s2)
    start = time.perf_counter()
    for _ in range(n):
        learner.step(s, a, r, s2)
    ms = (time.perf_counter() - start) / n * 1000

    def forward_flops(sizes):
        return sum(2 * batch * i * o for i, o in zip(sizes[:-1], sizes[1:]))

    hidden = [width] * 3
    fa, fc = forward_flops([obs_dim, *hidden, act_dim]), forward_flops([obs_dim + act_dim, *hidden, 1])
    # target: actor' + critic' forward; critic: forward + backward (2x); actor: actor and critic forward, backward
    # through the actor (2x) and through the critic's inputs only (1x, its weights are frozen).
    flops = (fa + fc) + 3 * fc + 3 * fa + 2 * fc
    return ms, flops


def minimal_ddpg_her(epochs: int, cycles: int, env_id: str = ENV_ID) -> tuple:
    """(env steps/s, last test success rate) of the same training run written as plainly as gymnasium, numpy and
    PyTorch allow: one env, future relabeling with k=4, running mean/std normalization, the behaviour policy's
    noise, 20 test episodes per epoch and :class:`MinimalDDPG`. Nothing a framework adds (configs, logging,
    checkpoints, several buffers and strategies): the practical limit of a whole run with these libraries."""
    import gymnasium as gym
    import gymnasium_robotics

    gym.register_envs(gymnasium_robotics)
    start = time.perf_counter()
    env, eval_env = gym.make(env_id), gym.make(env_id)
    T, batch = 50, 256
    spaces = env.observation_space
    obs_dim, goal_dim, act_dim = spaces["observation"].shape[0], spaces["desired_goal"].shape[0], env.action_space.shape[0]
    slots = 1_000_000 // T
    states = np.zeros((slots, T + 1, obs_dim), np.float32)
    achieved = np.zeros((slots, T + 1, goal_dim), np.float32)
    goals, actions = np.zeros((slots, T, goal_dim), np.float32), np.zeros((slots, T, act_dim), np.float32)
    stored = 0
    rng = np.random.default_rng(0)
    sums = {"o": np.zeros(obs_dim), "g": np.zeros(goal_dim)}
    squares = {"o": np.zeros(obs_dim), "g": np.zeros(goal_dim)}
    counts = {"o": 0, "g": 0}
    mean, std = {"o": 0.0, "g": 0.0}, {"o": 1.0, "g": 1.0}
    learner = MinimalDDPG(obs_dim + goal_dim, act_dim)

    def norm(o, g):
        x = np.concatenate([np.clip((o - mean["o"]) / std["o"], -5, 5), np.clip((g - mean["g"]) / std["g"], -5, 5)], -1)
        return th.from_numpy(x.astype(np.float32))

    def episode(environment, explore):
        obs, _ = environment.reset()
        o, ag, g, a = [obs["observation"]], [obs["achieved_goal"]], [], []
        for _ in range(T):
            with th.no_grad():
                action = learner.actor(norm(obs["observation"][None], obs["desired_goal"][None]))[0].numpy()
            if explore:
                action = np.clip(action + 0.2 * rng.standard_normal(act_dim), -1, 1)
                if rng.random() < 0.3:
                    action = rng.uniform(-1, 1, act_dim)
            g.append(obs["desired_goal"])
            obs, _, _, _, info = environment.step(action)
            o.append(obs["observation"]), ag.append(obs["achieved_goal"]), a.append(action)
        return o, ag, g, a, info["is_success"]

    for _ in range(epochs):
        for _ in range(cycles):
            for _ in range(2):
                o, ag, g, a = episode(env, explore=True)[:4]
                slot = stored % slots
                states[slot], achieved[slot], goals[slot], actions[slot] = o, ag, g, a
                stored += 1
                for key, x in (("o", np.asarray(o)), ("g", np.concatenate([g, ag[1:]]))):
                    sums[key] += x.sum(0)
                    squares[key] += (x**2).sum(0)
                    counts[key] += len(x)
                    mean[key] = sums[key] / counts[key]
                    std[key] = np.sqrt(np.maximum(squares[key] / counts[key] - mean[key] ** 2, 1e-4))
            for _ in range(40):
                ep, t = rng.integers(min(stored, slots), size=batch), rng.integers(T, size=batch)
                goal = goals[ep, t].copy()
                relabel = rng.random(batch) < 0.8  # 1 - 1/(1+k), k = 4
                future = rng.integers(t[relabel] + 1, T + 1)
                goal[relabel] = achieved[ep[relabel], future]
                reward = -(np.linalg.norm(achieved[ep, t + 1] - goal, axis=-1) > 0.05).astype(np.float32)
                learner.step(norm(states[ep, t], goal), th.from_numpy(actions[ep, t]),
                             th.from_numpy(reward)[:, None], norm(states[ep, t + 1], goal))
            learner.update_targets()
        success = np.mean([episode(eval_env, explore=False)[4] for _ in range(TEST_EPISODES)])
    return epochs * cycles * 100 / (time.perf_counter() - start), float(success)


def matmul_flops_per_s() -> float:
    """FLOP/s of the update's matmuls (batch 256, width 256) on one thread, best of several repeats."""
    x, w = th.randn(256, 256), th.randn(256, 256)
    for _ in range(20):
        x @ w
    best = float("inf")
    for _ in range(5):
        start = time.perf_counter()
        for _ in range(200):
            x @ w
        best = min(best, (time.perf_counter() - start) / 200)
    return 2 * 256 * 256 * 256 / best


JOBLIB_RUN = ["budget=tiny", "budget.epochs=20", "budget.batches_per_cycle=40", "budget.batch_size=256"]


def joblib_speedup() -> dict:
    """4 runs of the tiny schedule with full-size batches, one after another in one process (the basic launcher:
    herlab and torch import once) vs the joblib launcher with 2 jobs (each worker imports them again)."""
    walls = {}
    for label, launcher in (("sequential", []), ("joblib, 2 jobs", ["hydra/launcher=joblib", "hydra.launcher.n_jobs=2"])):
        with tempfile.TemporaryDirectory() as folder:
            command = [sys.executable, "-m", "herlab", "-m", *JOBLIB_RUN, "seed=0,1,2,3",
                       "progress=false", f"hydra.sweep.dir={folder}", *launcher]
            start = time.perf_counter()
            subprocess.run(command, cwd=REPO, check=True, capture_output=True)
            walls[label] = time.perf_counter() - start
    return walls


PEAK_MEMORY_CHILD = """
import sys, json
import numpy as np
sys.path.insert(0, {repo!r})
from benchmarks.throughput import herlab_config
from herlab.replay import Episode
from herlab.trainer import Trainer
cfg = herlab_config({overrides!r})
trainer = Trainer(cfg)
rng = np.random.default_rng(0)
episode = Episode(rng.normal(size=(51, 25)).astype(np.float32), rng.normal(size=(51, 3)).astype(np.float32),
                  rng.normal(size=(50, 3)).astype(np.float32), rng.uniform(-1, 1, (50, 4)).astype(np.float32), False)
for _ in range(trainer.buffer.n_slots):
    trainer.buffer.add_episode(episode)
trainer.run_epoch()
# VmHWM: this process's own peak resident memory (ru_maxrss would include the parent's, inherited at fork).
peak_kb = next(int(line.split()[1]) for line in open("/proc/self/status") if line.startswith("VmHWM"))
print(json.dumps(peak_kb / 1024))
"""


def peak_memory_mb(buffer: str) -> float:
    overrides = schedule(1, 2) + [f"buffer={buffer}", "buffer.size=1000000", "budget.batches_per_cycle=5"]
    code = PEAK_MEMORY_CHILD.format(repo=str(REPO), overrides=overrides)
    out = subprocess.run([sys.executable, "-c", code], cwd=REPO, check=True, capture_output=True, text=True)
    return float(out.stdout.strip().splitlines()[-1])


@contextlib.contextmanager
def timing(targets: dict):
    """Time every call of the functions named in ``targets`` (label -> (owner, attribute)); yields label -> s."""
    totals = {label: 0.0 for label in targets}
    originals = {label: (owner, name, vars(owner)[name]) for label, (owner, name) in targets.items()}

    def timed(label, function):
        def wrapper(*args, **kwargs):
            start = time.perf_counter()
            try:
                return function(*args, **kwargs)
            finally:
                totals[label] += time.perf_counter() - start

        return wrapper

    for label, (owner, name, function) in originals.items():
        setattr(owner, name, timed(label, function))
    try:
        yield totals
    finally:
        for owner, name, function in originals.values():
            setattr(owner, name, function)


GRADIENT_STEPS = "gradient steps (networks, losses, Adam)"


def cycle_breakdown(overrides, cycles: int) -> dict:
    """ms per cycle spent in each part of one herlab run of ``overrides`` (``cycles`` cycles in all), test episodes
    included in the env and acting parts and also timed on their own."""
    from gymnasium_robotics.envs.robot_env import BaseRobotEnv, MujocoRobotEnv

    import herlab.algo
    import herlab.replay
    import herlab.trainer

    targets = {
        "train": (herlab.algo.GoalConditionedTrain, "train"),
        "sample": (herlab.replay.ReplayBuffer, "sample"),
        "to_tensors": (herlab.algo, "to_tensors"),
        "collect": (herlab.trainer, "collect_episodes"),
        "act": (herlab.algo.GoalAgent, "act"),
        "env_step": (BaseRobotEnv, "step"),
        "physics": (MujocoRobotEnv, "_mujoco_step"),
    }
    cfg = herlab_config(overrides)
    tests = {"s": 0.0}
    collect = herlab.trainer.collect_episodes

    def collect_timing_tests(venv, agent, task, n_episodes, explore):
        start = time.perf_counter()
        try:
            return collect(venv, agent, task, n_episodes, explore)
        finally:
            tests["s"] += 0.0 if explore else time.perf_counter() - start

    herlab.trainer.collect_episodes = collect_timing_tests
    try:
        with timing(targets) as s, tempfile.TemporaryDirectory() as folder:
            start = time.perf_counter()
            herlab.trainer.train(cfg, Path(folder))
            wall = time.perf_counter() - start
    finally:
        herlab.trainer.collect_episodes = collect
    n = cycles / 1000  # ms per cycle
    parts = {
        GRADIENT_STEPS: (s["train"] - s["sample"] - s["to_tensors"]) / n,
        "replay sampling and normalization": (s["sample"] + s["to_tensors"]) / n,
        "MuJoCo physics (mj_step)": s["physics"] / n,
        "rest of the env's step (gymnasium-robotics: action, observation, reward)": (s["env_step"] - s["physics"]) / n,
        "policy forward and exploration noise": s["act"] / n,
        "vector env and episode bookkeeping": (s["collect"] - s["act"] - s["env_step"]) / n,
        "everything else (buffer writes, normalizer, start-up, checkpoints)": (wall - s["train"] - s["collect"]) / n,
    }
    return {"parts": parts, "wall_ms": wall / n, "env_step_ms": s["env_step"] / n, "tests_ms": tests["s"] / n}


def print_breakdown(breakdown: dict, title: str) -> None:
    print(f"\n## {title}\n")
    print("| part | ms per cycle | share |")
    print("| --- | ---: | ---: |")
    for name, ms in breakdown["parts"].items():
        print(f"| {name} | {ms:.1f} | {ms / breakdown['wall_ms']:.0%} |")
    print(f"| whole cycle | {breakdown['wall_ms']:.1f} | 100% |")
    print(f"| of which the epoch's test episodes, per cycle | {breakdown['tests_ms']:.1f} | "
          f"{breakdown['tests_ms'] / breakdown['wall_ms']:.0%} |")


def whole_runs(epochs: int, cycles: int) -> dict:
    """The whole training runs of section 1: table row -> function returning env steps/s."""
    runs = {
        "herlab ddpg+her": lambda: herlab_steps_per_s(schedule(epochs, cycles)),
        "sb3 ddpg+her": lambda: sb3_steps_per_s("ddpg", epochs, cycles),
        "minimal ddpg+her loop (gymnasium + numpy + PyTorch)": lambda: minimal_ddpg_her(epochs, cycles)[0],
        "herlab td3+her": lambda: herlab_steps_per_s(schedule(epochs, cycles) + ["algo=td3"]),
        "sb3 td3+her": lambda: sb3_steps_per_s("td3", epochs, cycles),
        "herlab ddpg+per": lambda: herlab_steps_per_s(schedule(epochs, cycles) + ["buffer=per"]),
        "herlab ddpg+hgr": lambda: herlab_steps_per_s(schedule(epochs, cycles) + ["buffer=hgr"]),
    }
    if native_bfloat16():  # elsewhere herlab refuses bfloat16: it runs 12-36x slower than float32
        runs["herlab ddpg+her, algo.precision=bfloat16"] = lambda: herlab_steps_per_s(
            schedule(epochs, cycles) + ["algo.precision=bfloat16"]
        )
    for n_envs in (1, 2, 4):
        runs[f"herlab ddpg+her, n_envs={n_envs} (subprocesses), 4 episodes/cycle"] = (
            lambda n=n_envs: herlab_steps_per_s(
                schedule(epochs, cycles, episodes=4) + [f"n_envs={n}", f"vector_env={'async' if n > 1 else 'sync'}"]
            )
        )
    return runs


WORKERS = ["env=fetch_push", "budget=paper", "budget.workers=8", "budget.epochs=1", "progress=false"]
# The 8-worker rows' names: what each runs (herlab's CPU matmuls by oneDNN, or torch's own, MKL for float32).
TORCH_MATMULS = "float32, torch's matmuls (MKL; herlab before issue 45), 1 thread(s)"


def torch_matmuls(run):
    """``run`` with herlab's matmuls left to torch (herlab.precision.ONEDNN off), as herlab computed them before
    it sent them to oneDNN: the float32 baseline that the oneDNN rows are measured against."""
    def without_onednn():
        import herlab.precision

        herlab.precision.ONEDNN = False
        return run()

    return without_onednn


def worker_runs(cycles: int, all_cores: bool = False) -> dict:
    """8 emulated workers on FetchPush (16 episodes per cycle in 16 envs, 40 gradient steps on 2048 transitions, 160
    test episodes): the schedule of the 8-worker presets, at 1 torch thread (a campaign lane's setting): float32
    with torch's own matmuls, float32 and bfloat16 (where the CPU has it natively); with ``all_cores`` also at
    all cores and with the 16 envs in subprocesses. Table row -> function returning env steps/s."""
    cores = len(os.sched_getaffinity(0))
    base = WORKERS + [f"budget.cycles={cycles}"]
    precisions = ("float32", "bfloat16") if native_bfloat16() else ("float32",)
    runs = {TORCH_MATMULS: torch_matmuls(lambda: herlab_steps_per_s(base + ["algo.precision=float32"], threads=1))}
    for precision in precisions:
        for threads in sorted({1, cores} if all_cores else {1}):
            runs[f"{precision}, {threads} thread(s)"] = (
                lambda p=precision, t=threads: herlab_steps_per_s(base + [f"algo.precision={p}"], threads=t)
            )
    if all_cores:
        runs[f"{precisions[-1]}, {cores} thread(s), vector_env=async"] = lambda: herlab_steps_per_s(
            base + [f"algo.precision={precisions[-1]}", "vector_env=async"], threads=cores
        )
    return runs


def all_runs(epochs: int, cycles: int) -> dict:
    workers = worker_runs(cycles, all_cores=True)
    return {**whole_runs(epochs, cycles), **{f"workers=8: {k}": v for k, v in workers.items()}}


def run_alone(name: str, epochs: int, cycles: int) -> None:
    """Child process of :func:`isolated`: one short run of the same kind first, so that one-time imports
    (torch._dynamo comes with the first Adam) and caches are not charged to the timed run; then the timed run."""
    th.set_num_threads(1)
    all_runs(1, 1)[name]()
    print(json.dumps(all_runs(epochs, cycles)[name]()))


# Row -> for each of its timed runs, the mean number of other processes running beside it (from CoreSharing).
SHARED: dict = {}


class CoreSharing:
    """Samples /proc/stat's count of running processes twice a second while a timed run goes on, to tell whether
    other work shared the cores with it: what is left after the timed run's own process and this sampler is what
    others ran (Linux only; elsewhere it reports nothing)."""

    def __init__(self) -> None:
        import threading

        self.samples: list = []
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._sample, daemon=True)

    @staticmethod
    def running() -> Optional[int]:
        try:
            with open("/proc/stat") as f:
                return next(int(line.split()[1]) for line in f if line.startswith("procs_running"))
        except (OSError, StopIteration, ValueError):
            return None

    def _sample(self) -> None:
        while not self._stop.wait(0.5):
            count = self.running()
            if count is not None:
                self.samples.append(max(0, count - 2))

    def __enter__(self) -> "CoreSharing":
        self._thread.start()
        return self

    def __exit__(self, *exc) -> None:
        self._stop.set()
        self._thread.join()

    @property
    def others(self) -> Optional[float]:
        return statistics.mean(self.samples) if self.samples else None


def sharing_warnings(rates: dict) -> list:
    """Lines that say which rows shared the cores with other work, or whose rounds disagree by more than 10%:
    their numbers are not a quiet machine's speed."""
    cores = len(os.sched_getaffinity(0))
    lines = []
    for row, values in rates.items():
        others = [o for o in SHARED.get(row, []) if o is not None]
        if others and max(others) > 0.25:
            lines.append(f"WARNING: {row}: other processes ran beside it (on average {max(others):.1f} of {cores} "
                         "cores' worth in its most crowded round): a crowded machine's speed, not a quiet one's")
        if len(values) > 1 and max(values) > 1.1 * min(values):
            lines.append(f"WARNING: {row}: its rounds disagree by {max(values) / min(values) - 1:.0%} "
                         f"({', '.join(f'{v:.1f}' for v in values)}): the machine's speed drifted")
    return lines


def isolated(name: str, epochs: int, cycles: int, blas_threads: int = 1) -> float:
    """env steps/s of one whole run in a fresh process. When all runs shared one long process, SB3's runs there
    were slower than alone (112-123 against 130-137 env steps/s) and herlab's less so, which flattered herlab; a
    process per run shares nothing. ``blas_threads``: numpy's OpenBLAS threads in that process (1 is what
    ``python -m herlab`` sets; this script imports numpy before herlab, so it passes the value in the environment)."""
    command = [sys.executable, __file__, "--run", name, "--epochs", str(epochs), "--cycles", str(cycles)]
    env = dict(os.environ, OPENBLAS_NUM_THREADS=str(blas_threads))
    with CoreSharing() as sharing:
        out = subprocess.run(command, cwd=REPO, check=True, capture_output=True, text=True, env=env)
    SHARED.setdefault(name, []).append(sharing.others)
    return float(out.stdout.strip().splitlines()[-1])


def interleaved_rates(runs: dict, rounds: int) -> dict:
    """Row -> env steps/s of each of ``rounds`` rounds, each round timing every row once in turn (``runs``: row -> a
    function timing one run), so that machine drift falls on all rows alike."""
    rates = {row: [] for row in runs}
    for r in range(rounds):
        for row, timed in runs.items():
            rates[row].append(timed())
            print(f"  round {r + 1}/{rounds}: {row}: {rates[row][-1]:.1f} env steps/s", flush=True)
    return rates


def medians(rates: dict) -> dict:
    """Row -> the median of its rounds' env steps/s (``rates``: :func:`interleaved_rates`)."""
    return {row: statistics.median(v) for row, v in rates.items()}


def interleaved_medians(runs: dict, rounds: int) -> dict:
    """Row -> median env steps/s over the rounds of :func:`interleaved_rates`."""
    return medians(interleaved_rates(runs, rounds))


def sb3_ratio(rates: dict) -> None:
    """The closing lines: herlab's DDPG+HER env steps/s over SB3's, per round and as the ratio of the medians."""
    herlab, sb3 = rates["herlab ddpg+her"], rates["sb3 ddpg+her"]
    print(f"\nherlab/sb3 ddpg+her per round: {', '.join(f'{h / b:.2f}' for h, b in zip(herlab, sb3))}")
    print(f"\nherlab/sb3 env-steps ratio: {statistics.median(herlab) / statistics.median(sb3):.2f}")


def worker_table(cycles: int, rounds: int, all_cores: bool = False, breakdown: bool = True) -> None:
    """The 8-emulated-workers table: env steps/s of each :func:`worker_runs` row, as a ratio to torch's float32
    matmuls on 1 thread; the bfloat16/float32 ratio; then, with ``breakdown``, where a cycle's time goes in float32
    and in bfloat16, and the most any bfloat16 update could give."""
    names = [f"workers=8: {k}" for k in worker_runs(cycles, all_cores)]
    rates = interleaved_rates({name: lambda n=name: isolated(n, 1, cycles) for name in names}, rounds)
    median = medians(rates)
    base = median[names[0]]
    print(f"\n## 8 emulated workers, FetchPush: 1 epoch x {cycles} cycles x (16 episodes, 40 batches of 2048), 160 "
          f"test episodes, 16 envs, median of {rounds} round(s); {cpu_model()}, torch capability "
          f"{th.backends.cpu.get_cpu_capability()}\n")
    print("| run | env steps/s | ratio to torch's float32 matmuls | rounds |")
    print("| --- | ---: | ---: | --- |")
    for name, value in median.items():
        print(f"| {name.removeprefix('workers=8: ')} | {value:.1f} | {value / base:.2f}x | "
              f"{', '.join(f'{v:.1f}' for v in rates[name])} |")
    float32, bfloat16 = median.get("workers=8: float32, 1 thread(s)"), median.get("workers=8: bfloat16, 1 thread(s)")
    print(f"\nfloat32 (oneDNN) / float32 (torch's matmuls), 1 thread: {float32 / base:.2f}x")
    if bfloat16 is not None:
        print(f"bfloat16/float32, whole 8-worker run, 1 thread: {bfloat16 / float32:.2f}x "
              f"({bfloat16 / base:.2f}x torch's float32 matmuls)")
    for line in sharing_warnings(rates):
        print(line)
    if not breakdown:
        return
    parts = {}
    for precision in ("float32", "bfloat16") if bfloat16 is not None else ("float32",):
        overrides = WORKERS + [f"budget.cycles={cycles}", f"algo.precision={precision}"]
        parts[precision] = cycle_breakdown(overrides, cycles)
        print_breakdown(parts[precision], f"where an 8-worker cycle's time goes, {precision}, 1 thread (one run, "
                                          f"1 epoch x {cycles} cycles, in this process)")
    wall, updates = parts["float32"]["wall_ms"], parts["float32"]["parts"][GRADIENT_STEPS]
    print(f"\nceiling: with gradient steps that cost nothing, a float32 cycle would take {wall - updates:.0f} of "
          f"{wall:.0f} ms: no precision of the updates can make this run more than {wall / (wall - updates):.2f}x "
          "float32; the rest (env steps, acting, sampling, test episodes) is what a larger ratio would have to cut")
    if "bfloat16" in parts:
        bf_updates = parts["bfloat16"]["parts"][GRADIENT_STEPS]
        print(f"gradient steps per cycle: float32 {updates:.0f} ms, bfloat16 {bf_updates:.0f} ms "
              f"({updates / bf_updates:.2f}x)")


UPDATE_CHILD = """
import json, sys, time
sys.path.insert(0, {repo!r})
import torch as th
import herlab.precision
from benchmarks.throughput import herlab_config
from herlab.trainer import Trainer
herlab.precision.ONEDNN = {onednn!r}
trainer = Trainer(herlab_config({overrides!r}))
trainer.run_epoch()  # one cycle's episodes in the buffer, and the normalizer's statistics
batch = trainer.cfg.budget.update_batch_size
trainer.agent.train(5, batch)
times = []
for _ in range(3):
    start = time.perf_counter()
    trainer.agent.train({n}, batch)
    times.append((time.perf_counter() - start) / {n} * 1000)
print(json.dumps(times))
"""


def update_ms(precision: str, workers: int, onednn: bool) -> list:
    """ms per DDPG+HER gradient step on FetchPush (3 x 40 steps after one warm-up cycle, in a fresh process, one
    torch thread) at ``workers`` x 256 rows, with herlab's oneDNN layers or torch's own."""
    overrides = ["env=fetch_push", "budget=paper", f"budget.workers={workers}", "budget.epochs=1", "budget.cycles=1",
                 "progress=false", f"algo.precision={precision}"]
    code = UPDATE_CHILD.format(repo=str(REPO), onednn=onednn, overrides=overrides, n=40 if workers > 1 else 200)
    with CoreSharing() as sharing:
        out = subprocess.run([sys.executable, "-c", code], cwd=REPO, check=True, capture_output=True, text=True,
                             env=dict(os.environ, OPENBLAS_NUM_THREADS="1"))
    SHARED.setdefault(f"{precision}, oneDNN {onednn}, {workers} worker(s)", []).append(sharing.others)
    return json.loads(out.stdout.strip().splitlines()[-1])


def update_table() -> None:
    """ms per gradient step at batch 256 (1 worker) and 2048 (8 workers): float32 with torch's matmuls (MKL on the
    CPU), float32 and bfloat16 through herlab's oneDNN layers, as ratios to the first."""
    rows = [("float32, torch's matmuls", "float32", False), ("float32 (oneDNN)", "float32", True)]
    if native_bfloat16():
        rows.append(("bfloat16 (oneDNN)", "bfloat16", True))
    print(f"\n## one DDPG+HER gradient step on FetchPush, 1 torch thread; {cpu_model()}, torch capability "
          f"{th.backends.cpu.get_cpu_capability()}\n")
    print("| run | ms at batch 256 | ratio | ms at batch 2048 | ratio |")
    print("| --- | ---: | ---: | ---: | ---: |")
    base, times = {}, {}
    for label, precision, onednn in rows:
        cells = []
        for workers in (1, 8):
            times[f"{precision}, oneDNN {onednn}, {workers} worker(s)"] = steps = update_ms(precision, workers, onednn)
            ms = statistics.median(steps)
            base.setdefault(workers, ms)
            cells += [f"{ms:.2f}", f"{base[workers] / ms:.2f}x"]
        print(f"| {label} | {' | '.join(cells)} |")
    for line in sharing_warnings(times):
        print(line)


def blas_table(cycles: int, rounds: int) -> None:
    """numpy's OpenBLAS on 1 thread (herlab's setting) against all cores, on the 8-worker run at one torch thread (a
    campaign lane's run; bfloat16 where the CPU has it natively), in interleaved rounds. The difference shows when
    other work shares the cores: run it beside a campaign, or start the same command twice at once."""
    cores = len(os.sched_getaffinity(0))
    precision = "bfloat16" if native_bfloat16() else "float32"
    name = f"workers=8: {precision}, 1 thread(s)"
    rows = {"numpy BLAS on 1 thread (herlab)": 1, f"numpy BLAS on {cores} threads (OpenBLAS's default)": cores}
    median = interleaved_medians({row: lambda t=threads: isolated(name, 1, cycles, blas_threads=t)
                                  for row, threads in rows.items()}, rounds)
    base = median[list(rows)[1]]
    print(f"\n## numpy's BLAS threads, 8 workers on FetchPush, {precision}, 1 torch thread: 1 epoch x {cycles} cycles, "
          f"median of {rounds} round(s)\n")
    print(f"| run | env steps/s | ratio to {cores} BLAS threads |")
    print("| --- | ---: | ---: |")
    for row, value in median.items():
        print(f"| {row} | {value:.1f} | {value / base:.2f}x |")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="1 epoch x 10 cycles per run, 1 round")
    parser.add_argument("--rounds", type=int, default=None)
    parser.add_argument("--workers", action="store_true",
                        help="only the 8-emulated-workers table, its bfloat16/float32 ratio and where its cycles' time "
                             "goes (full schedule: 50 cycles a run; --quick: 5)")
    parser.add_argument("--all-cores", action="store_true",
                        help="with --workers: also the rows at all cores and with the envs in subprocesses")
    parser.add_argument("--blas", action="store_true", help="only numpy's BLAS threads, 1 against all cores")
    parser.add_argument("--updates", action="store_true",
                        help="only the cost of one gradient step at batch 256 and 2048, by matmul path and precision")
    parser.add_argument("--ratio", action="store_true", help="only the herlab and SB3 DDPG+HER runs and their ratio")
    parser.add_argument("--run", help=argparse.SUPPRESS)  # internal: one whole run, in the child of isolated()
    parser.add_argument("--epochs", type=int, help=argparse.SUPPRESS)
    parser.add_argument("--cycles", type=int, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.run:
        return run_alone(args.run, args.epochs, args.cycles)
    th.set_num_threads(1)
    epochs, cycles = (1, 10) if args.quick else (2, 50)
    rounds = args.rounds or (1 if args.quick else 2)
    worker_cycles = 5 if args.quick else 50  # 50: the presets' full schedule, where the epoch's tests weigh least
    if args.workers:
        return worker_table(worker_cycles, rounds, all_cores=args.all_cores)
    if args.blas:
        return blas_table(worker_cycles, args.rounds or 3)
    if args.updates:
        return update_table()

    print(f"CPU: {cpu_model()}, torch capability {th.backends.cpu.get_cpu_capability()}; bfloat16 rows "
          + ("included (native bfloat16)" if native_bfloat16() else "left out: no native bfloat16 on this CPU"))
    names = ["herlab ddpg+her", "sb3 ddpg+her"] if args.ratio else list(whole_runs(epochs, cycles))
    rates = interleaved_rates({name: lambda n=name: isolated(n, epochs, cycles) for name in names}, rounds)
    median = medians(rates)

    print(f"\n## env steps/s, FetchPush, paper schedule, {epochs} epoch(s) x {cycles} cycles, 1 torch thread, "
          f"median of {rounds} round(s)\n")
    print("| run | env steps/s | ratio to SB3 |")
    print("| --- | ---: | ---: |")
    for name, value in median.items():
        base = median["sb3 td3+her"] if "td3" in name else median["sb3 ddpg+her"]
        # n_envs rows collect 4 episodes per cycle (half the updates per env step): no like-for-like SB3 run
        ratio = "—" if "n_envs" in name else f"{value / base:.2f}x"
        print(f"| {name} | {value:.1f} | {ratio} |")
    for line in sharing_warnings(rates):
        print(line)
    if args.ratio:
        return sb3_ratio(rates)

    worker_table(worker_cycles, rounds, all_cores=True, breakdown=False)

    costs = update_costs(200 if not args.quick else 50)
    narrow = update_costs(400 if not args.quick else 100, width=8)
    print("\n## one DDPG gradient update, batch 256, 1 torch thread\n")
    print("3x8 nets: the matmuls cost next to nothing, so this is each implementation's own cost per step (herlab's "
          "includes drawing the batch and its share of the target passes; the minimal loop reuses one batch)\n")
    print("| implementation | ms, 3x256 nets | ratio to herlab | ms, 3x8 nets | ratio to herlab |")
    print("| --- | ---: | ---: | ---: | ---: |")
    for name, label in (("herlab", "herlab"), ("sb3", "SB3"), ("pytorch", "minimal PyTorch loop"),
                        ("flop_bound", "FLOP bound (matmul benchmark)")):
        small = f"{narrow[name]:.2f} | {narrow[name] / narrow['herlab']:.2f}x" if name in narrow else "— | —"
        print(f"| {label} | {costs[name]:.2f} | {costs[name] / costs['herlab']:.2f}x | {small} |")

    walls = joblib_speedup()
    print(f"\n## 4 runs of `{' '.join(JOBLIB_RUN)}`\n")
    print("| launcher | wall s | speedup |")
    print("| --- | ---: | ---: |")
    for name, wall in walls.items():
        print(f"| {name} | {wall:.1f} | {walls['sequential'] / wall:.2f}x |")

    print("\n## peak memory of a process holding a full 1e6-transition buffer (FetchPush) and training from it\n")
    print("| buffer | peak RSS MB |")
    print("| --- | ---: |")
    for buffer in ("uniform", "her", "per", "hgr"):
        print(f"| {buffer} | {peak_memory_mb(buffer):,.0f} |")

    breakdown = cycle_breakdown(schedule(epochs, cycles), epochs * cycles)
    print_breakdown(breakdown, f"where a herlab ddpg+her cycle's time goes (one run, {epochs} epoch(s) x {cycles} cycles)")
    # The breakdown run's gradient steps at the minimal loop's cost per update (the two costs measured back to back
    # above, so that machine drift between sections cancels), plus the env's own steps in that run.
    gradient_ms = breakdown["parts"][GRADIENT_STEPS] * costs["pytorch"] / costs["herlab"]
    ceiling_ms = gradient_ms + breakdown["env_step_ms"]
    speedup = breakdown["wall_ms"] / ceiling_ms  # against the breakdown run
    print(f"\nfloat32 ceiling: gradient steps at the minimal loop's cost + the env's own steps = {ceiling_ms:.0f} of "
          f"{breakdown['wall_ms']:.0f} ms per cycle: {speedup:.2f}x herlab, "
          f"{speedup * median['herlab ddpg+her'] / median['sb3 ddpg+her']:.2f}x SB3")

    sb3_ratio(rates)


if __name__ == "__main__":
    main()
