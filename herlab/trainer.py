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
from herlab.env import GoalTask, make_task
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


class RngStateWrapper(gym.Wrapper):
    """Lets a vector env (in-process or in subprocesses) report and restore the RNG states its envs draw episodes
    from: the env's own generator and those of the spaces it samples (bit flipping draws from a space)."""

    def __init__(self, env: gym.Env, index: int) -> None:
        super().__init__(env)
        self.index = index

    def _generators(self) -> list:
        unwrapped = self.env.unwrapped
        spaces = [v for v in vars(unwrapped).values() if isinstance(v, gym.spaces.Space)]
        return [unwrapped.np_random] + [space.np_random for space in spaces]

    def rng_state(self) -> list:
        return [g.bit_generator.state for g in self._generators()]

    def set_rng_state(self, states_of_all_envs: list) -> None:
        for generator, state in zip(self._generators(), states_of_all_envs[self.index]):
            generator.bit_generator.state = state


def make_vector_env(task: GoalTask, n_envs: int, kind: str, seed: int) -> gym.vector.VectorEnv:
    """``n_envs`` copies of the task stepped together, in this process (``sync``) or in subprocesses (``async``).
    Autoreset is off: :func:`collect_episodes` resets envs itself, so every episode starts at a cycle boundary.
    ``copy=False``: the vector env hands out its own observation arrays, which it overwrites at the next step;
    :func:`collect_episodes` copies what it keeps, so the vector env's deep copy of every observation is spared."""
    factories = [lambda i=i: RngStateWrapper(task.make(), i) for i in range(n_envs)]
    vector_class = gym.vector.AsyncVectorEnv if kind == "async" else gym.vector.SyncVectorEnv
    venv = vector_class(factories, copy=False, autoreset_mode=gym.vector.AutoresetMode.DISABLED)
    venv.reset(seed=[seed + i for i in range(n_envs)])
    venv.action_space.seed(seed)
    return venv


def collect_episodes(venv: gym.vector.VectorEnv, agent: GoalAgent, task: GoalTask, n_episodes: int, explore: bool):
    """``n_episodes`` whole episodes, ``venv.num_envs`` at a time with one batched policy forward per step.

    Each env's episode is recorded until it ends (termination or the time limit); an env that ends while others
    still run is reset and stepped on unrecorded, so that the vector env can keep stepping all of them. Every
    env's row is written at every step (one array write for all envs); an episode keeps only its first
    ``length`` steps.
    """
    n_envs, T = venv.num_envs, task.max_steps
    episodes: List[Episode] = []
    while len(episodes) < n_episodes:
        wanted = min(n_envs, n_episodes - len(episodes))
        observation = np.zeros((n_envs, T + 1, task.obs_dim), dtype=np.float32)
        achieved = np.zeros((n_envs, T + 1, task.goal_dim), dtype=np.float32)
        desired = np.zeros((n_envs, T, task.goal_dim), dtype=np.float32)
        actions = np.zeros((n_envs, T, task.action_dim), dtype=np.float32)
        length = np.zeros(n_envs, dtype=np.int64)
        success = np.zeros(n_envs, dtype=bool)
        recording = np.arange(n_envs) < wanted
        obs, _ = venv.reset()
        agent.exploration.reset()
        observation[:, 0], achieved[:, 0] = obs["observation"], obs["achieved_goal"]
        for t in range(T):
            # astype copies: the vector env overwrites its observation arrays at the next step
            state, goal = obs["observation"].astype(np.float32), obs["desired_goal"].astype(np.float32)
            action = agent.act(state, goal, explore)
            desired[:, t], actions[:, t] = goal, action.reshape(n_envs, -1)
            obs, _, terminated, truncated, info = venv.step(action)
            observation[:, t + 1], achieved[:, t + 1] = obs["observation"], obs["achieved_goal"]
            length[recording] = t + 1
            ended = np.logical_or(terminated, truncated)
            finished = recording & ended  # recorded episodes that end at this step
            success[finished] = np.asarray(info["is_success"], dtype=bool)[finished]
            recording &= ~ended
            if not recording.any():
                break
            if ended.any():
                obs, _ = venv.reset(options={"reset_mask": ended})
        for i in range(wanted):
            L = length[i]
            episodes.append(
                Episode(
                    observation=observation[i, : L + 1],
                    achieved_goal=achieved[i, : L + 1],
                    desired_goal=desired[i, :L],
                    action=actions[i, :L],
                    success=bool(success[i]),
                )
            )
    return episodes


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
        exploration = Exploration(cfg.noise, action_dim, discrete, self.rng, n_envs=cfg.n_envs)
        self.agent = build_agent(cfg.algo, self.task, self.buffer, exploration, seed=seeds.torch)
        np.random.seed(seeds.numpy % 2**32)  # SB3's noise processes draw from numpy's global RNG
        self.train_env = make_vector_env(self.task, cfg.n_envs, cfg.vector_env, seeds.env)
        self.eval_env = make_vector_env(self.task, cfg.n_envs, cfg.vector_env, seeds.env + EVAL_SEED_OFFSET)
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
            for episode in collect_episodes(self.train_env, self.agent, self.task, budget.episodes_per_cycle, True):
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
        evals = [e.success for e in collect_episodes(self.eval_env, self.agent, self.task, budget.eval_episodes, False)]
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
            "train_env_rng": list(self.train_env.call("rng_state")),
            "eval_env_rng": list(self.eval_env.call("rng_state")),
        }

    def load_state_dict(self, state: dict) -> None:
        self.epoch, self.env_steps, self.wall_s = state["epoch"], state["env_steps"], state["wall_s"]
        self.agent.load_state_dict(state["agent"])
        self.buffer.load_state_dict(state["buffer"])
        self.rng.bit_generator.state = state["rng"]
        np.random.set_state(state["numpy_global_rng"])
        th.set_rng_state(state["torch_rng"])
        self.train_env.call("set_rng_state", state["train_env_rng"])
        self.eval_env.call("set_rng_state", state["eval_env_rng"])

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
