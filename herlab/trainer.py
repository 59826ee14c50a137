"""The trainer: epochs x cycles x (collect episodes, then gradient steps, then the target update), eval per epoch.

It builds everything from a validated :class:`~herlab.config.Config` and writes the run folder through
:class:`~herlab.run_folder.RunFolder`. It never asks which buffer or algorithm it drives.

After every epoch it writes the metrics row, then a checkpoint (networks, optimizers, normalizer, replay buffer
with priorities, every RNG state, the number of rows written). Started again on the same folder, a run that
completed with the same config is skipped, and an interrupted one continues from its last checkpoint: its
metrics.csv is cut back to the checkpoint's rows, so no row is duplicated, missing or torn, and the continued run
writes the same rows an uninterrupted one would.
"""

from __future__ import annotations

import math
import os
import time
from dataclasses import dataclass
from pathlib import Path
from typing import List, Optional

import gymnasium as gym
import numpy as np
import torch as th
from tqdm import tqdm

from herlab.algo import ALGOS, GoalAgent, TrainStats, build_agent
from herlab.buffer import Episode, build_buffer
from herlab.config import Config, Seeding
from herlab.env import GoalTask, make_task, reset_seeded
from herlab.noise import Exploration
from herlab.run_folder import RunFolder, RunFolderMismatch, config_hash

EVAL_SEED_OFFSET = 1_000_003  # the eval env draws its own episodes, never the training env's
CHECKPOINT = "checkpoint.pt"


@dataclass(frozen=True)
class Seeds:
    env: int
    numpy: int
    torch: int


def derive_seeds(seed: int, seeding: Seeding) -> Seeds:
    """``shared``: one seed everywhere; ``independent``: three distinct seeds spawned from ``seed``."""
    if seeding == Seeding.shared:
        return Seeds(seed, seed, seed)
    env_seed, numpy_seed, torch_seed = (int(s.generate_state(1)[0]) for s in np.random.SeedSequence(seed).spawn(3))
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


def env_rng_state(env: gym.Env) -> list:
    """The RNG states an env draws its episodes from: its own and those of the spaces it samples."""
    unwrapped = env.unwrapped
    generators = [unwrapped.np_random] + [
        space.np_random for space in vars(unwrapped).values() if isinstance(space, gym.spaces.Space)
    ]
    return [g.bit_generator.state for g in generators]


def set_env_rng_state(env: gym.Env, states: list) -> None:
    unwrapped = env.unwrapped
    generators = [unwrapped.np_random] + [
        space.np_random for space in vars(unwrapped).values() if isinstance(space, gym.spaces.Space)
    ]
    for generator, state in zip(generators, states):
        generator.bit_generator.state = state


class NonFiniteLossError(FloatingPointError):
    """A loss or Q value became NaN or infinite: the run is marked failed instead of training on garbage."""


def check_finite(stats: TrainStats, epoch: int, cycle: int) -> None:
    for name in ("critic_loss", "actor_loss", "q_mean"):
        value = getattr(stats, name)
        if value is not None and not math.isfinite(value):
            raise NonFiniteLossError(f"{name} is {value} at epoch {epoch}, cycle {cycle}")


@dataclass
class RunResult:
    final_success_rate: float
    run_dir: Path
    epochs: int
    skipped: bool = False  # completed before, with the same config


class Trainer:
    """One run's learner, buffer, envs and counters, built from a validated config."""

    def __init__(self, cfg: Config) -> None:
        self.cfg = cfg
        th.set_num_threads(cfg.torch_threads or 1)
        seeds = derive_seeds(cfg.seed, cfg.seeding)
        discrete = ALGOS[cfg.algo.name].discrete
        self.task = make_task(cfg.env, discrete=discrete)
        self.rng = np.random.default_rng(seeds.numpy)
        budget = cfg.budget
        total_batches = budget.epochs * budget.cycles * budget.batches_per_cycle
        self.buffer = build_buffer(cfg.buffer, self.task, cfg.strategy.name, cfg.k, self.rng, total_batches)
        action_dim = int(self.task.action_space.n) if discrete else self.task.action_dim
        exploration = Exploration(cfg.noise, action_dim, discrete, self.rng)
        self.agent = build_agent(cfg.algo, self.task, self.buffer, exploration, seed=seeds.torch)
        np.random.seed(seeds.numpy % 2**32)  # SB3's noise processes draw from numpy's global RNG
        self.train_env, self.eval_env = self.task.make(), self.task.make()
        reset_seeded(self.train_env, seeds.env)
        reset_seeded(self.eval_env, seeds.env + EVAL_SEED_OFFSET)
        self.epoch = 0  # epochs completed
        self.env_steps = 0
        self.wall_s = 0.0  # training time of earlier sessions of this run

    def run_epoch(self, bar: Optional[tqdm] = None) -> dict:
        """Train one epoch, evaluate, and return its metrics row."""
        budget = self.cfg.budget
        start = time.perf_counter()
        train_successes: List[bool] = []
        stats: List[TrainStats] = []
        for cycle in range(budget.cycles):
            for _ in range(budget.episodes_per_cycle):
                episode = rollout(self.train_env, self.agent, self.task, explore=True)
                self.buffer.add_episode(episode)
                self.agent.normalizer.update(episode)
                self.env_steps += episode.length
                train_successes.append(episode.success)
            if budget.batches_per_cycle > 0:
                cycle_stats = self.agent.train(budget.batches_per_cycle, budget.batch_size)
                check_finite(cycle_stats, self.epoch, cycle)
                stats.append(cycle_stats)
                self.agent.update_targets()
            if bar is not None:
                bar.update(1)
        evals = [rollout(self.eval_env, self.agent, self.task, explore=False).success for _ in range(budget.eval_episodes)]
        self.wall_s += time.perf_counter() - start
        actor_losses = [s.actor_loss for s in stats if s.actor_loss is not None]
        row = dict(
            epoch=self.epoch,
            env_steps=self.env_steps,
            episodes=(self.epoch + 1) * budget.cycles * budget.episodes_per_cycle,
            updates=self.agent.n_updates,
            success_rate=float(np.mean(evals)),
            train_success_rate=float(np.mean(train_successes)),
            critic_loss=_mean([s.critic_loss for s in stats]),
            actor_loss=_mean(actor_losses),
            q_mean=_mean([s.q_mean for s in stats]),
            wall_s=round(self.wall_s, 3),
        )
        self.epoch += 1
        return row

    def state_dict(self) -> dict:
        return {
            "epoch": self.epoch,
            "env_steps": self.env_steps,
            "wall_s": self.wall_s,
            "agent": self.agent.state_dict(),
            "buffer": self.buffer.state_dict(),
            "rng": self.rng.bit_generator.state,
            "numpy_global_rng": np.random.get_state(),
            "torch_rng": th.get_rng_state(),
            "train_env_rng": env_rng_state(self.train_env),
            "eval_env_rng": env_rng_state(self.eval_env),
        }

    def load_state_dict(self, state: dict) -> None:
        self.epoch, self.env_steps, self.wall_s = state["epoch"], state["env_steps"], state["wall_s"]
        self.agent.load_state_dict(state["agent"])
        self.buffer.load_state_dict(state["buffer"])
        self.rng.bit_generator.state = state["rng"]
        np.random.set_state(state["numpy_global_rng"])
        th.set_rng_state(state["torch_rng"])
        set_env_rng_state(self.train_env, state["train_env_rng"])
        set_env_rng_state(self.eval_env, state["eval_env_rng"])

    def save_checkpoint(self, path: Path, config_digest: str) -> None:
        tmp = path.with_suffix(".tmp")
        th.save({"config_hash": config_digest, **self.state_dict()}, tmp)
        os.replace(tmp, path)  # a reader sees the old checkpoint or the new one, never half of one

    def close(self) -> None:
        self.train_env.close()
        self.eval_env.close()


def train(cfg: Config, run_dir: Path) -> RunResult:
    """Train (or finish, or skip) the run described by ``cfg`` in the run folder ``run_dir``."""
    folder = RunFolder(run_dir)
    digest = config_hash(cfg)
    info = folder.read_info()
    if info is not None and info.get("config_hash") not in (None, digest):
        raise RunFolderMismatch(
            f"{run_dir} holds a run of another config (hash {info.get('config_hash')}, this one {digest}); "
            "choose another folder (hydra.run.dir / hydra.sweep.dir) instead of overwriting it"
        )
    if info is not None and info.get("status") == "completed":
        return RunResult(info["final_success_rate"], folder.path, info["epochs_completed"], skipped=True)

    trainer = Trainer(cfg)
    checkpoint_path = folder.path / CHECKPOINT
    if cfg.checkpoint and info is not None and checkpoint_path.exists():
        state = th.load(checkpoint_path, weights_only=False)
        trainer.load_state_dict(state)
        folder.resume(cfg, digest, rows=trainer.epoch)
    else:
        folder.start(cfg, digest)
    try:
        result = _fit(trainer, folder, checkpoint_path, digest)
    except BaseException as err:
        folder.fail(err)
        raise
    finally:
        trainer.close()
    folder.complete(result.final_success_rate, result.epochs)
    return result


def _fit(trainer: Trainer, folder: RunFolder, checkpoint_path: Path, digest: str) -> RunResult:
    cfg = trainer.cfg
    budget = cfg.budget
    bar = tqdm(
        total=budget.epochs * budget.cycles,
        initial=trainer.epoch * budget.cycles,
        disable=not cfg.progress,
        desc=f"{cfg.algo.name}+{cfg.buffer.name} {cfg.env.name} seed={cfg.seed}",
        unit="cycle",
    )
    success_rate = float("nan")
    while trainer.epoch < budget.epochs:
        row = trainer.run_epoch(bar)
        success_rate = row["success_rate"]
        folder.append_metrics(**row)
        if cfg.checkpoint:
            trainer.save_checkpoint(checkpoint_path, digest)
        bar.set_postfix(success=f"{success_rate:.2f}")
    bar.close()
    if trainer.epoch > 0 and math.isnan(success_rate):
        success_rate = folder.last_success_rate()
    return RunResult(final_success_rate=success_rate, run_dir=folder.path, epochs=budget.epochs)


def _mean(values: List[float]) -> Optional[float]:
    return float(np.mean(values)) if values else None
