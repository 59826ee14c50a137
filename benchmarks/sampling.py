"""Replay sampling speed and memory: herlab's uniform, her, per and hgr buffers against SB3's HerReplayBuffer.

    python benchmarks/sampling.py                      # 1e6 FetchPush-shaped transitions (20,000 episodes)
    python benchmarks/sampling.py --transitions 100000 --rounds 3

Every buffer holds the same random FetchPush-shaped data (observation 25, goal 3, action 4, 50-step episodes) and
uses strategy future with k = 4. One "batch" is 256 transitions, relabeled and rewarded, turned into torch tensors
(what a learner receives; SB3's sample() does the same). Rounds interleave the buffers so machine drift cancels;
the table shows the median over rounds and each rate's ratio to SB3's, all from one run.
"""

from __future__ import annotations

import argparse
import statistics
import time

import gymnasium as gym
import numpy as np
import torch as th
from stable_baselines3 import HerReplayBuffer
from stable_baselines3.common.vec_env import DummyVecEnv

from herlab.buffer import build_buffer
from herlab.replay import Episode, GoalBatch
from herlab.config import SCHEMAS, FetchConfig
from herlab.env import make_task

BATCH = 256
T = 50


def as_tensors(batch: GoalBatch) -> dict:
    return {
        "observation": th.from_numpy(np.concatenate([batch.observation, batch.goal], axis=1)),
        "next_observation": th.from_numpy(np.concatenate([batch.next_observation, batch.goal], axis=1)),
        "action": th.from_numpy(batch.action),
        "reward": th.from_numpy(batch.reward),
        "done": th.from_numpy(batch.done),
        "weight": th.from_numpy(batch.weight),
    }


def random_episodes(n_episodes: int, rng: np.random.Generator):
    for _ in range(n_episodes):
        yield Episode(
            observation=rng.normal(size=(T + 1, 25)).astype(np.float32),
            achieved_goal=(1.3 + 0.1 * rng.normal(size=(T + 1, 3))).astype(np.float32),
            desired_goal=np.repeat((1.3 + 0.1 * rng.normal(size=(1, 3))).astype(np.float32), T, axis=0),
            action=rng.uniform(-1, 1, size=(T, 4)).astype(np.float32),
            success=False,
        )


def herlab_buffers(n_transitions: int, batches_per_round: int):
    task = make_task(FetchConfig(name="fetch_push", id="FetchPush-v4"), discrete=False)
    buffers = {}
    for name in ("uniform", "her", "per", "hgr"):
        cfg = SCHEMAS["buffer"][name](size=n_transitions)
        buffers[name] = build_buffer(cfg, task, "future", 4, np.random.default_rng(0), total_batches=10**6)
    rng = np.random.default_rng(1)
    for episode in random_episodes(n_transitions // T, rng):
        for buffer in buffers.values():
            buffer.add_episode(episode)
    return buffers


def sb3_buffer(n_transitions: int, herlab_buffer) -> HerReplayBuffer:
    """SB3's HerReplayBuffer holding the same episodes (written into its arrays, as add() would leave them)."""
    env = DummyVecEnv([lambda: gym.make("FetchPush-v4")])
    buffer = HerReplayBuffer(
        n_transitions, env.observation_space, env.action_space, env=env, n_sampled_goal=4,
        goal_selection_strategy="future", device="cpu",
    )
    n_ep = n_transitions // T
    src = herlab_buffer
    buffer.observations["observation"][:, 0] = src.observation[:n_ep, :T].reshape(-1, 25)
    buffer.observations["achieved_goal"][:, 0] = src.achieved_goal[:n_ep, :T].reshape(-1, 3)
    buffer.observations["desired_goal"][:, 0] = src.desired_goal[:n_ep].reshape(-1, 3)
    buffer.next_observations["observation"][:, 0] = src.observation[:n_ep, 1:].reshape(-1, 25)
    buffer.next_observations["achieved_goal"][:, 0] = src.achieved_goal[:n_ep, 1:].reshape(-1, 3)
    buffer.next_observations["desired_goal"][:, 0] = src.desired_goal[:n_ep].reshape(-1, 3)
    buffer.actions[:, 0] = src.action[:n_ep].reshape(-1, 4)
    buffer.timeouts[:, 0] = np.tile(np.arange(T) == T - 1, n_ep)
    buffer.dones[:, 0] = buffer.timeouts[:, 0]
    buffer.ep_start[:, 0] = np.repeat(np.arange(n_ep) * T, T)
    buffer.ep_length[:, 0] = T
    buffer.pos, buffer.full = 0, True
    return buffer


def sb3_memory(buffer: HerReplayBuffer) -> int:
    arrays = [*buffer.observations.values(), *buffer.next_observations.values(), buffer.actions, buffer.rewards,
              buffer.dones, buffer.timeouts, buffer.ep_start, buffer.ep_length]
    return sum(a.nbytes for a in arrays)


def time_batches(fn, n: int) -> float:
    start = time.perf_counter()
    for _ in range(n):
        fn()
    return n / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--transitions", type=int, default=1_000_000)
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--batches", type=int, default=100, help="batches per buffer per round")
    args = parser.parse_args()
    th.set_num_threads(1)

    print(f"filling buffers with {args.transitions:,} FetchPush-shaped transitions ...", flush=True)
    buffers = herlab_buffers(args.transitions, args.batches)
    sb3 = sb3_buffer(args.transitions, buffers["her"])
    td_rng = np.random.default_rng(2)
    batch_for_update = {name: b.sample(BATCH) for name, b in buffers.items()}

    samplers = {"sb3 HerReplayBuffer": lambda: sb3.sample(BATCH)}
    samplers.update({name: (lambda b=b: as_tensors(b.sample(BATCH))) for name, b in buffers.items()})
    updaters = {
        name: (lambda b=b, batch=batch_for_update[name]: b.update_priorities(batch, td_rng.random(BATCH)))
        for name, b in buffers.items()
    }
    sample_rates = {name: [] for name in samplers}
    update_rates = {name: [] for name in updaters}
    for _ in range(args.rounds):
        for name, fn in samplers.items():
            sample_rates[name].append(time_batches(fn, args.batches))
        for name, fn in updaters.items():
            update_rates[name].append(time_batches(fn, args.batches))

    base = statistics.median(sample_rates["sb3 HerReplayBuffer"])
    memory = {"sb3 HerReplayBuffer": sb3_memory(sb3), **{n: b.memory_bytes for n, b in buffers.items()}}
    print(f"\n{args.transitions:,} transitions, batches of {BATCH}, median of {args.rounds} rounds "
          f"x {args.batches} batches, 1 torch thread\n")
    print("| buffer | sample batches/s | ms per batch | ratio to SB3 | priority updates/s | memory MB |")
    print("| --- | ---: | ---: | ---: | ---: | ---: |")
    for name in samplers:
        rate = statistics.median(sample_rates[name])
        update = f"{statistics.median(update_rates[name]):,.0f}" if name in update_rates else "—"
        print(f"| {name} | {rate:,.0f} | {1000 / rate:.2f} | {rate / base:.2f}x | {update} | "
              f"{memory[name] / 2**20:,.0f} |")


if __name__ == "__main__":
    main()
