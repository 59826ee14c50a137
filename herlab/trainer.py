"""The trainer: epochs x cycles x (collect episodes, then gradient steps, then the target update), eval per epoch.

It builds everything from a validated :class:`~herlab.config.Config` and writes the run folder through
:class:`~herlab.run_folder.RunFolder`. It never asks which buffer or algorithm it drives.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import List, Optional

import gymnasium as gym
import numpy as np
import torch as th
from tqdm import tqdm

from herlab.algo import ALGOS, GoalAgent, build_agent
from herlab.buffer import Episode, build_buffer
from herlab.config import Config, Seeding
from herlab.env import GoalTask, make_task, reset_seeded
from herlab.noise import Exploration
from herlab.run_folder import RunFolder

EVAL_SEED_OFFSET = 1_000_003  # eval env draws its own episodes, never the training env's


@dataclass(frozen=True)
class Seeds:
    env: int
    numpy: int
    torch: int


def derive_seeds(seed: int, seeding: Seeding) -> Seeds:
    """``shared``: one seed everywhere; ``independent``: three distinct seeds spawned from ``seed``."""
    if seeding == Seeding.shared:
        return Seeds(seed, seed, seed)
    env_seed, numpy_seed, torch_seed = (
        int(s.generate_state(1)[0]) for s in np.random.SeedSequence(seed).spawn(3)
    )
    return Seeds(env_seed, numpy_seed, torch_seed)


def rollout(env: gym.Env, agent: GoalAgent, task: GoalTask, explore: bool) -> Episode:
    """Run one episode to its end (termination or the time limit)."""
    obs, _ = env.reset()
    agent.exploration.reset()
    observations = [obs["observation"]]
    achieved = [obs["achieved_goal"]]
    desired, actions = [], []
    success = False
    for _ in range(task.max_steps):
        goal = np.asarray(obs["desired_goal"], dtype=np.float32)
        action = agent.act(np.asarray(obs["observation"], dtype=np.float32), goal, explore)
        obs, _, terminated, truncated, info = env.step(action)
        observations.append(obs["observation"])
        achieved.append(obs["achieved_goal"])
        desired.append(goal)
        actions.append(action)
        success = bool(info.get("is_success", False))
        if terminated or truncated:
            break
    return Episode(
        observation=np.asarray(observations, dtype=np.float32),
        achieved_goal=np.asarray(achieved, dtype=np.float32),
        desired_goal=np.asarray(desired, dtype=np.float32),
        action=np.asarray(actions, dtype=np.float32).reshape(len(actions), -1),
        success=success,
    )


@dataclass
class RunResult:
    final_success_rate: float
    run_dir: Path
    epochs: int


def train(cfg: Config, run_dir: Path) -> RunResult:
    """Train one run described by ``cfg`` and write its run folder at ``run_dir``."""
    folder = RunFolder(run_dir)
    folder.start(cfg)
    try:
        result = _train(cfg, folder)
    except BaseException as err:
        folder.fail(err)
        raise
    folder.complete(result.final_success_rate, result.epochs)
    return result


def _train(cfg: Config, folder: RunFolder) -> RunResult:
    th.set_num_threads(cfg.torch_threads)
    seeds = derive_seeds(cfg.seed, cfg.seeding)
    discrete = ALGOS[cfg.algo.name].discrete
    task = make_task(cfg.env, discrete=discrete)
    rng = np.random.default_rng(seeds.numpy)
    total_batches = cfg.budget.epochs * cfg.budget.cycles * cfg.budget.batches_per_cycle
    buffer = build_buffer(cfg.buffer, task, cfg.strategy.name, cfg.k, rng, total_batches)
    action_dim = int(task.action_space.n) if discrete else task.action_dim
    exploration = Exploration(cfg.noise, action_dim, discrete, rng)
    agent = build_agent(cfg.algo, task, buffer, exploration, seed=seeds.torch)
    np.random.seed(seeds.numpy % 2**32)  # SB3's noise processes draw from numpy's global RNG
    train_env, eval_env = task.make(), task.make()
    reset_seeded(train_env, seeds.env)
    reset_seeded(eval_env, seeds.env + EVAL_SEED_OFFSET)

    budget = cfg.budget
    env_steps = 0
    success_rate = float("nan")
    start = time.perf_counter()
    bar = tqdm(
        total=budget.epochs * budget.cycles,
        disable=not cfg.progress,
        desc=f"{cfg.algo.name}+{cfg.buffer.name} {cfg.env.name} seed={cfg.seed}",
        unit="cycle",
    )
    for epoch in range(budget.epochs):
        train_successes: List[bool] = []
        stats = []
        for _ in range(budget.cycles):
            for _ in range(budget.episodes_per_cycle):
                episode = rollout(train_env, agent, task, explore=True)
                buffer.add_episode(episode)
                agent.normalizer.update(episode)
                env_steps += episode.length
                train_successes.append(episode.success)
            if budget.batches_per_cycle > 0:
                stats.append(agent.train(budget.batches_per_cycle, budget.batch_size))
                agent.update_targets()
            bar.update(1)
        eval_successes = [rollout(eval_env, agent, task, explore=False).success for _ in range(budget.eval_episodes)]
        success_rate = float(np.mean(eval_successes))
        actor_losses = [s.actor_loss for s in stats if s.actor_loss is not None]
        folder.append_metrics(
            epoch=epoch,
            env_steps=env_steps,
            episodes=(epoch + 1) * budget.cycles * budget.episodes_per_cycle,
            updates=agent.n_updates,
            success_rate=success_rate,
            train_success_rate=float(np.mean(train_successes)),
            critic_loss=_mean([s.critic_loss for s in stats]),
            actor_loss=_mean(actor_losses) if actor_losses else None,
            q_mean=_mean([s.q_mean for s in stats]),
            wall_s=round(time.perf_counter() - start, 3),
        )
        bar.set_postfix(success=f"{success_rate:.2f}")
    bar.close()
    train_env.close()
    eval_env.close()
    return RunResult(final_success_rate=success_rate, run_dir=folder.path, epochs=budget.epochs)


def _mean(values: List[float]) -> Optional[float]:
    return float(np.mean(values)) if values else None
