"""Training throughput: herlab against stable-baselines3 and against the hardware limit, in one command.

    python benchmarks/throughput.py            # FetchPush, paper schedule, 2 epochs x 50 cycles per run
    python benchmarks/throughput.py --quick    # 1 epoch x 10 cycles per run, fewer repeats

Everything runs with one torch thread. Sections:

1. env steps/s of whole training runs (FetchPush, paper schedule: cycles of 2 episodes then 40 batches of 256,
   3x256 nets, 10 test episodes per epoch) for herlab and for plain SB3 DDPG/TD3 + HerReplayBuffer (future, k=4)
   configured the same (SB3 evaluates through EvalCallback at the same points); herlab with per and hgr; herlab
   with n_envs = 1, 2, 4 (4 episodes per cycle, subprocess envs). Runs are interleaved over rounds so machine
   drift cancels; the table shows the median over rounds.
2. The cost of one gradient update (DDPG, batch 256): herlab, SB3, and a minimal PyTorch loop of the same networks
   (the practical limit), and the FLOP-bound time from a matmul benchmark of the same sizes.
3. 4 tiny-budget runs through the joblib launcher with 2 jobs vs one after another.
4. Peak memory of a process holding a full 1e6-transition buffer (her, per, hgr) and training from it.
5. Where a herlab DDPG+HER cycle's time goes (the functions doing each part are timed during one run), and the
   float32 ceiling: env steps/s if the updates cost no more than the minimal PyTorch loop and collection no more
   than the env's own step, as a ratio to SB3.

The last line is ``herlab/sb3 env-steps ratio: X.XX`` (DDPG+HER).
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

import numpy as np
import torch as th

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

ENV_ID = "FetchPush-v4"


def herlab_config(overrides):
    from hydra import compose, initialize_config_dir
    from hydra.core.global_hydra import GlobalHydra

    from herlab.config import register, to_config

    register()
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(REPO / "conf"), version_base="1.3"):
        cfg = to_config(compose(config_name="config", overrides=list(overrides)))
    cfg.torch_threads = 1
    return cfg


def schedule(epochs: int, cycles: int, episodes: int = 2):
    return ["env=fetch_push", "budget=paper", f"budget.epochs={epochs}", f"budget.cycles={cycles}",
            f"budget.episodes_per_cycle={episodes}", "progress=false"]


def herlab_steps_per_s(overrides) -> float:
    from herlab.trainer import train

    cfg = herlab_config(overrides)
    with tempfile.TemporaryDirectory() as folder:
        start = time.perf_counter()
        train(cfg, Path(folder))
        wall = time.perf_counter() - start
    b = cfg.budget
    return b.epochs * b.cycles * b.episodes_per_cycle * 50 / wall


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
    evaluate = EvalCallback(eval_env, n_eval_episodes=10, eval_freq=cycles * 100, verbose=0)
    model.learn(total_timesteps=steps, callback=evaluate)
    return steps / (time.perf_counter() - start)


def update_costs(n: int) -> dict:
    """ms per DDPG gradient update (batch 256): herlab, SB3, minimal PyTorch; and the FLOP-bound time."""
    from herlab.trainer import Trainer

    out = {}
    trainer = Trainer(herlab_config(schedule(1, 1) + ["budget.batches_per_cycle=0"]))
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
                 policy_kwargs=dict(net_arch=[256, 256, 256]), device="cpu", verbose=0)
    model.learn(total_timesteps=400)
    model.train(gradient_steps=5, batch_size=256)
    start = time.perf_counter()
    model.train(gradient_steps=n, batch_size=256)
    out["sb3"] = (time.perf_counter() - start) / n * 1000

    out["pytorch"], flops = minimal_ddpg_update(n)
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


def minimal_ddpg_update(n: int):
    """The same DDPG update written as plainly as PyTorch allows: 3x256 actor and critic, batch 256."""
    obs_dim, act_dim, batch = 25 + 3, 4, 256
    actor, critic = mlp([obs_dim, 256, 256, 256, act_dim], th.nn.Tanh()), mlp([obs_dim + act_dim, 256, 256, 256, 1])
    actor_t, critic_t = mlp([obs_dim, 256, 256, 256, act_dim], th.nn.Tanh()), mlp([obs_dim + act_dim, 256, 256, 256, 1])
    actor_opt = th.optim.Adam(actor.parameters(), 1e-3, fused=True)
    critic_opt = th.optim.Adam(critic.parameters(), 1e-3, fused=True)
    s, s2 = th.randn(batch, obs_dim), th.randn(batch, obs_dim)
    a, r = th.rand(batch, act_dim) * 2 - 1, -th.rand(batch, 1).round()

    def step():
        with th.no_grad():
            y = (r + 0.98 * critic_t(th.cat([s2, actor_t(s2)], 1))).clamp(-50, 0)
        critic_loss = (critic(th.cat([s, a], 1)) - y).pow(2).mean()
        critic_opt.zero_grad()
        critic_loss.backward()
        critic_opt.step()
        critic.requires_grad_(False)
        pi = actor(s)
        actor_loss = -critic(th.cat([s, pi], 1)).mean() + pi.pow(2).mean()
        actor_opt.zero_grad()
        actor_loss.backward()
        actor_opt.step()
        critic.requires_grad_(True)

    for _ in range(5):
        step()
    start = time.perf_counter()
    for _ in range(n):
        step()
    ms = (time.perf_counter() - start) / n * 1000

    def forward_flops(sizes):
        return sum(2 * batch * i * o for i, o in zip(sizes[:-1], sizes[1:]))

    fa, fc = forward_flops([obs_dim, 256, 256, 256, act_dim]), forward_flops([obs_dim + act_dim, 256, 256, 256, 1])
    # target: actor' + critic' forward; critic: forward + backward (2x); actor: actor and critic forward, backward
    # through the actor (2x) and through the critic's inputs only (1x, its weights are frozen).
    flops = (fa + fc) + 3 * fc + 3 * fa + 2 * fc
    return ms, flops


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
from herlab.buffer import Episode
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


def cycle_breakdown(epochs: int, cycles: int) -> dict:
    """ms per cycle spent in each part of one herlab DDPG+HER run (test episodes included in collection)."""
    from gymnasium_robotics.envs.robot_env import BaseRobotEnv, MujocoRobotEnv

    import herlab.algo
    import herlab.buffer
    import herlab.trainer

    targets = {
        "train": (herlab.algo.GoalConditionedTrain, "train"),
        "sample": (herlab.buffer.ReplayBuffer, "sample"),
        "to_tensors": (herlab.algo, "to_tensors"),
        "collect": (herlab.trainer, "collect_episodes"),
        "act": (herlab.algo.GoalAgent, "act"),
        "env_step": (BaseRobotEnv, "step"),
        "physics": (MujocoRobotEnv, "_mujoco_step"),
    }
    cfg = herlab_config(schedule(epochs, cycles))
    with timing(targets) as s, tempfile.TemporaryDirectory() as folder:
        start = time.perf_counter()
        herlab.trainer.train(cfg, Path(folder))
        wall = time.perf_counter() - start
    n = epochs * cycles / 1000  # ms per cycle
    parts = {
        "gradient steps (networks, losses, Adam)": (s["train"] - s["sample"] - s["to_tensors"]) / n,
        "replay sampling and normalization": (s["sample"] + s["to_tensors"]) / n,
        "MuJoCo physics (mj_step)": s["physics"] / n,
        "rest of the env's step (gymnasium-robotics: action, observation, reward)": (s["env_step"] - s["physics"]) / n,
        "policy forward and exploration noise": s["act"] / n,
        "vector env and episode bookkeeping": (s["collect"] - s["act"] - s["env_step"]) / n,
        "everything else (buffer writes, normalizer, start-up, checkpoints)": (wall - s["train"] - s["collect"]) / n,
    }
    return {"parts": parts, "wall_ms": wall / n, "env_step_ms": s["env_step"] / n}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="1 epoch x 10 cycles per run, 1 round")
    parser.add_argument("--rounds", type=int, default=None)
    args = parser.parse_args()
    th.set_num_threads(1)
    epochs, cycles = (1, 10) if args.quick else (2, 50)
    rounds = args.rounds or (1 if args.quick else 2)

    runs = {
        "herlab ddpg+her": lambda: herlab_steps_per_s(schedule(epochs, cycles)),
        "sb3 ddpg+her": lambda: sb3_steps_per_s("ddpg", epochs, cycles),
        "herlab td3+her": lambda: herlab_steps_per_s(schedule(epochs, cycles) + ["algo=td3"]),
        "sb3 td3+her": lambda: sb3_steps_per_s("td3", epochs, cycles),
        "herlab ddpg+her, algo.precision=bfloat16": lambda: herlab_steps_per_s(
            schedule(epochs, cycles) + ["algo.precision=bfloat16"]
        ),
        "herlab ddpg+per": lambda: herlab_steps_per_s(schedule(epochs, cycles) + ["buffer=per"]),
        "herlab ddpg+hgr": lambda: herlab_steps_per_s(schedule(epochs, cycles) + ["buffer=hgr"]),
    }
    for n_envs in (1, 2, 4):
        runs[f"herlab ddpg+her, n_envs={n_envs} (subprocesses), 4 episodes/cycle"] = (
            lambda n=n_envs: herlab_steps_per_s(
                schedule(epochs, cycles, episodes=4) + [f"n_envs={n}", f"vector_env={'async' if n > 1 else 'sync'}"]
            )
        )
    # One short run of each first, so that one-time imports (torch._dynamo comes with the first Adam) and caches
    # are not charged to whichever run comes first.
    herlab_steps_per_s(schedule(1, 1))
    sb3_steps_per_s("ddpg", 1, 1)
    rates = {name: [] for name in runs}
    for r in range(rounds):
        for name, run in runs.items():
            rates[name].append(run())
            print(f"  round {r + 1}/{rounds}: {name}: {rates[name][-1]:.1f} env steps/s", flush=True)
    median = {name: statistics.median(v) for name, v in rates.items()}

    print(f"\n## env steps/s, FetchPush, paper schedule, {epochs} epoch(s) x {cycles} cycles, 1 torch thread, "
          f"median of {rounds} round(s)\n")
    print("| run | env steps/s | ratio to SB3 |")
    print("| --- | ---: | ---: |")
    for name, value in median.items():
        base = median["sb3 td3+her"] if "td3" in name else median["sb3 ddpg+her"]
        # n_envs rows collect 4 episodes per cycle (half the updates per env step): no like-for-like SB3 run
        ratio = "—" if "n_envs" in name else f"{value / base:.2f}x"
        print(f"| {name} | {value:.1f} | {ratio} |")

    costs = update_costs(200 if not args.quick else 50)
    print("\n## one DDPG gradient update, batch 256, 3x256 nets, 1 torch thread\n")
    print("| implementation | ms per update | ratio to herlab |")
    print("| --- | ---: | ---: |")
    for name, label in (("herlab", "herlab"), ("sb3", "SB3"), ("pytorch", "minimal PyTorch loop"),
                        ("flop_bound", "FLOP bound (matmul benchmark)")):
        print(f"| {label} | {costs[name]:.2f} | {costs[name] / costs['herlab']:.2f}x |")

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

    breakdown = cycle_breakdown(epochs, cycles)
    print(f"\n## where a herlab ddpg+her cycle's time goes (one run, {epochs} epoch(s) x {cycles} cycles)\n")
    print("| part | ms per cycle | share |")
    print("| --- | ---: | ---: |")
    for name, ms in breakdown["parts"].items():
        print(f"| {name} | {ms:.1f} | {ms / breakdown['wall_ms']:.0%} |")
    print(f"| whole cycle | {breakdown['wall_ms']:.1f} | 100% |")
    batches = int(herlab_config(schedule(1, 1)).budget.batches_per_cycle)
    ceiling_ms = batches * costs["pytorch"] + breakdown["env_step_ms"]
    ceiling = 100 / (ceiling_ms / 1000)  # 100 training env steps per cycle
    print(f"\nfloat32 ceiling: {batches} minimal-PyTorch updates + the env's own steps = {ceiling_ms:.0f} ms per cycle, "
          f"{ceiling:.0f} env steps/s, {ceiling / median['sb3 ddpg+her']:.2f}x SB3")

    print(f"\nherlab/sb3 env-steps ratio: {median['herlab ddpg+her'] / median['sb3 ddpg+her']:.2f}")


if __name__ == "__main__":
    main()
