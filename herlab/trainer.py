"""The trainer: epochs x cycles x (collect episodes, then gradient steps, then the target update), eval per epoch.

It builds everything from a validated :class:`~herlab.config.Config` and writes the run folder through
:class:`~herlab.run_folder.RunFolder`. It never asks which buffer or algorithm it drives.

After every epoch it writes the metrics row, then a checkpoint (networks, optimizers, normalizer, replay buffer
with priorities, every RNG state, the number of rows written, the config's hashes, the gradient steps of the
buffer's beta schedule). Started again on the same folder (``train`` holds the folder's ``run.lock`` throughout, so
a second process on it is refused at once):

- a run that completed with the same config is skipped;
- an interrupted one continues from its last checkpoint: its metrics.csv is cut back to the checkpoint's rows, so no
  row is duplicated, missing or torn, and the continued run writes the same rows an uninterrupted one would;
- a run of the same config but another ``budget.epochs`` is extended from its checkpoint to the new number of epochs
  (run.json records it; PER's and HGR's beta keep the schedule the run started with, so beta stays 1 past its
  original end); fewer epochs than it has trained, or more without a checkpoint, are refused;
- a run of another config is refused, and the folder left as it is;
- a checkpoint that torch cannot read, one of another config, or a metrics.csv with fewer rows than the checkpoint
  is refused with a one-line message, and an unfinished run is marked failed with it.

``restart=true`` discards what the folder holds (metrics.csv, checkpoint.pt, run.json, herlab's config.yaml) and
trains the run from scratch (``restart=failed``: only when its run failed or its run.json cannot be read, so a
sweep retrains just those runs): what the messages of an unfinished run tell the user to type; a completed run whose
extension is refused keeps its status and is told ``restart=true``.
"""

from __future__ import annotations

import math
import os
import time
from dataclasses import dataclass
from pathlib import Path
from typing import List, Optional, Sequence, Tuple

import gymnasium as gym
import numpy as np
import torch as th
from omegaconf import OmegaConf
from tqdm import tqdm

from herlab.algo import ALGOS, GoalAgent, TrainStats, build_agent
from herlab.buffer import build_buffer
from herlab.replay import Episode, collected_batch
from herlab.config import Config, Seeding
from herlab.env import GoalTask, make_task
from herlab.logger import RunLogger, build_logger
from herlab.noise import Exploration
from herlab.per import AnnealedExponent
from herlab.run_folder import (
    COMPLETED_HINT,
    RESTART_HINT,
    RunFolder,
    RunFolderCorrupt,
    RunFolderError,
    RunFolderMismatch,
    config_differences,
    config_hash,
    identity_hash,
    one_line,
)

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


def env_seeds(env_seed: int, n_envs: int) -> Tuple[List[int], List[int]]:
    """The seeds of a run's ``n_envs`` training envs and ``n_envs`` eval envs, all spawned from its env seed.

    Spawned (numpy's ``SeedSequence``), not counted up from it: with ``seed + i`` env 1 of seed 0 and env 0 of
    seed 1 would draw the same goals. Spawned streams of different runs' seeds do not coincide."""
    train, evaluate = np.random.SeedSequence(env_seed).spawn(2)
    return tuple([int(s.generate_state(1)[0]) for s in group.spawn(n_envs)] for group in (train, evaluate))


def make_vector_env(task: GoalTask, n_envs: int, kind: str, seeds: Sequence[int]) -> gym.vector.VectorEnv:
    """``n_envs`` copies of the task stepped together, in this process (``sync``) or in subprocesses (``async``),
    env i seeded with ``seeds[i]``.
    Autoreset is off: :func:`collect_episodes` resets envs itself, so every episode starts at a cycle boundary.
    ``copy=False``: the vector env hands out its own observation arrays, which it overwrites at the next step;
    :func:`collect_episodes` copies what it keeps, so the vector env's deep copy of every observation is spared."""
    factories = [lambda i=i: RngStateWrapper(task.make(), i) for i in range(n_envs)]
    vector_class = gym.vector.AsyncVectorEnv if kind == "async" else gym.vector.SyncVectorEnv
    venv = vector_class(factories, copy=False, autoreset_mode=gym.vector.AutoresetMode.DISABLED)
    venv.reset(seed=list(seeds))
    venv.action_space.seed(seeds[0])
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
    final_test: Optional[dict] = None  # the final policy's test (budget.final_test_episodes), if it ran


def build_learner(cfg: Config, seeds: Seeds):
    """The task, the run's numpy generator, the replay buffer and the agent of a validated config: what a
    :class:`Trainer` trains and what ``herlab.play`` loads a checkpoint into."""
    discrete = ALGOS[cfg.algo.name].discrete
    task = make_task(cfg.env, discrete=discrete)
    rng = np.random.default_rng(seeds.numpy)
    budget = cfg.budget
    total_batches = budget.epochs * budget.cycles * budget.batches_per_cycle
    buffer = build_buffer(cfg.buffer, task, cfg.strategy.name, cfg.k, rng, total_batches, workers=budget.workers)
    action_dim = int(task.action_space.n) if discrete else task.action_dim
    exploration = Exploration(cfg.noise, action_dim, discrete, rng, n_envs=cfg.envs)
    agent = build_agent(cfg.algo, task, buffer, exploration, seed=seeds.torch, device=cfg.device,
                        workers=budget.workers)
    return task, rng, buffer, agent


class Trainer:
    """One run's learner, buffer, envs and counters, built from a validated config."""

    def __init__(self, cfg: Config) -> None:
        self.cfg = cfg
        # Acting runs the actor on a handful of states per step, where extra threads cost more in wake-ups than
        # they save (a batch of 16 took 3-4x longer on 2 threads than on 1 here, cores busy); only the gradient steps'
        # large matmuls get ``torch_threads``.
        self.update_threads = cfg.torch_threads or 1
        th.set_num_threads(1)
        seeds = derive_seeds(cfg.seed, cfg.seeding)
        self.task, self.rng, self.buffer, self.agent = build_learner(cfg, seeds)
        np.random.seed(seeds.numpy % 2**32)  # SB3's noise processes draw from numpy's global RNG
        train_seeds, eval_seeds = env_seeds(seeds.env, cfg.envs)
        self.train_env = make_vector_env(self.task, cfg.envs, cfg.vector_env, train_seeds)
        self.eval_env = make_vector_env(self.task, cfg.envs, cfg.vector_env, eval_seeds)
        self.epoch = 0  # epochs completed
        self.env_steps = 0
        self.wall_s = 0.0  # training time of earlier sessions of this run

    def run_epoch(self, bar: Optional[tqdm] = None, logger: Optional[RunLogger] = None) -> dict:
        """Train one epoch, evaluate, and return its metrics row; ``logger`` hears of every cycle's losses."""
        budget = self.cfg.budget
        start = time.perf_counter()
        train_successes: List[bool] = []
        stats: List[TrainStats] = []
        td_priorities = self.buffer.new_priority_from_td
        for cycle in range(budget.cycles):
            episodes = collect_episodes(self.train_env, self.agent, self.task, budget.cycle_episodes, True)
            # buffer.new_priority=td: each transition's |delta| under the networks and normalizer that collected it
            # (seed 002, section 6.1), so all of the cycle's before the normalizer takes them in
            if td_priorities:
                td_errors = [self.agent.abs_td_errors(collected_batch(e, self.task)) for e in episodes]
            for i, episode in enumerate(episodes):
                slot = self.buffer.add_episode(episode)
                if td_priorities:
                    self.buffer.set_episode_priorities(slot, td_errors[i])
                self.agent.normalizer.update(episode, self.buffer, slot)
                self.env_steps += episode.length
                train_successes.append(episode.success)
            if budget.batches_per_cycle > 0:
                th.set_num_threads(self.update_threads)
                cycle_stats = self.agent.train(budget.batches_per_cycle, budget.update_batch_size)
                th.set_num_threads(1)
                check_finite(cycle_stats, self.epoch, cycle)
                stats.append(cycle_stats)
                if logger is not None:
                    logger.cycle(self.env_steps, cycle_stats.critic_loss, cycle_stats.actor_loss, cycle_stats.q_mean)
                self.agent.update_targets()
            if bar is not None:
                bar.update(1)
        evals = [e.success for e in collect_episodes(self.eval_env, self.agent, self.task, budget.test_episodes, False)]
        self.wall_s += time.perf_counter() - start
        actor_losses = [s.actor_loss for s in stats if s.actor_loss is not None]
        row = dict(
            epoch=self.epoch,
            env_steps=self.env_steps,
            episodes=(self.epoch + 1) * budget.cycles * budget.cycle_episodes,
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

    def final_test(self) -> Optional[dict]:
        """``budget.final_test_episodes`` deterministic test episodes of the final policy (seed 002's Table 1
        measure), on the eval envs after the last epoch's: its success rate and episodes, or None for 0 episodes.
        It runs after the last checkpoint, so a run extended later trains on exactly as if it had not run."""
        n = self.cfg.budget.final_test_episodes
        if n == 0:
            return None
        evals = [e.success for e in collect_episodes(self.eval_env, self.agent, self.task, n, False)]
        return {"episodes": n, "success_rate": float(np.mean(evals)), "after_epochs": self.epoch}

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
            # TD3's target smoothing on a GPU draws from its generators
            "cuda_rng": th.cuda.get_rng_state_all() if th.cuda.is_available() else None,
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
        if state.get("cuda_rng") is not None and th.cuda.is_available():
            th.cuda.set_rng_state_all(state["cuda_rng"])
        self.train_env.call("set_rng_state", state["train_env_rng"])
        self.eval_env.call("set_rng_state", state["eval_env_rng"])

    def save_checkpoint(self, path: Path, config_digest: str, identity_digest: str) -> None:
        """The trainer's state with the hashes that tell which run it belongs to (:func:`load_checkpoint` checks
        them) and the gradient steps of the buffer's beta schedule (PER, HGR), which an extended run keeps."""
        tmp = path.with_suffix(".tmp")
        state = {
            "config_hash": config_digest,
            "identity_hash": identity_digest,
            "total_batches": getattr(self.buffer, "total_batches", None),
            **self.state_dict(),
        }
        th.save(state, tmp)
        os.replace(tmp, path)  # a reader sees the old checkpoint or the new one, never half of one

    def close(self) -> None:
        self.train_env.close()
        self.eval_env.close()


def load_checkpoint(path: Path, identity: str, digest: str) -> dict:
    """The trainer state saved in ``path``; :class:`RunFolderCorrupt` when torch cannot read it (truncated, not a
    checkpoint) or it belongs to another run: its identity hash (:func:`identity_hash`, the config without
    ``budget.epochs``) must be this run's, or, in a checkpoint older than identity hashes, its config hash."""
    try:
        # onto the CPU first: a checkpoint of a GPU run loads anywhere, and load_state_dict moves it to the device
        state = th.load(path, weights_only=False, map_location="cpu")
    except Exception as err:  # torch raises RuntimeError, UnpicklingError, EOFError ... for a damaged file
        raise RunFolderCorrupt(f"{path} is corrupt or truncated ({one_line(err)}); {RESTART_HINT}") from None
    if not isinstance(state, dict) or "epoch" not in state:
        raise RunFolderCorrupt(f"{path} is not a herlab checkpoint; {RESTART_HINT}")
    if "identity_hash" in state:
        theirs, ours = state["identity_hash"], identity
    else:
        theirs, ours = state.get("config_hash"), digest
    if theirs != ours:
        raise RunFolderCorrupt(
            f"{path} belongs to a run of another config (hash {theirs}, this run's {ours}), so it cannot continue "
            f"this run; {RESTART_HINT}"
        )
    return state


def restore_checkpoint(trainer: Trainer, state: dict, path: Path) -> None:
    """Load ``state`` into ``trainer``, keeping the beta schedule the run started with (:func:`keep_schedule`)."""
    try:
        trainer.load_state_dict(state)
    except (KeyError, IndexError, TypeError, ValueError, RuntimeError) as err:
        raise RunFolderCorrupt(
            f"{path} does not fit this run ({one_line(err)}; written by another herlab version?); {RESTART_HINT}"
        ) from None
    if state.get("total_batches") is not None:
        keep_schedule(trainer.buffer, state["total_batches"])


def keep_schedule(buffer, total_batches: int) -> None:
    """PER and HGR anneal beta (and HGR beta') to 1 over the run's gradient steps, which the Trainer counts from
    ``budget.epochs``. A run extended to more epochs keeps the count it started with: beta stays 1 past the
    original end instead of dropping back to re-anneal over the new total. Buffers without a schedule are left."""
    if hasattr(buffer, "total_batches"):
        buffer.total_batches = total_batches
    for name in ("beta", "beta_pair"):
        exponent = getattr(buffer, name, None)
        if isinstance(exponent, AnnealedExponent):
            exponent.total_steps = max(1, total_batches)


def train(cfg: Config, run_dir: Path, dict_config=None) -> RunResult:
    """Train (or continue, extend, or skip) the run described by ``cfg`` in the run folder ``run_dir``.

    ``dict_config`` is the DictConfig the Hydra job received, saved as the folder's ``config.yaml`` when the run
    starts (the typed ``cfg`` is saved without it). Raises a :class:`~herlab.run_folder.RunFolderError` for the
    faults the module docstring lists, with a one-line message that says what to type.
    """
    folder = RunFolder(run_dir)
    with folder.locked():
        return _train_locked(cfg, folder, dict_config)


def _train_locked(cfg: Config, folder: RunFolder, dict_config) -> RunResult:
    digest, identity = config_hash(cfg), identity_hash(cfg)
    checkpoint_path = folder.path / CHECKPOINT
    restart = cfg.restart.lower()
    if restart == "true" or (restart == "failed" and folder.failed()):
        folder.discard()
    info = folder.read_info()
    if info is not None:
        same_config = info.get("config_hash") in (None, digest)
        if not same_config and info.get("identity_hash") != identity:
            raise _mismatch(cfg, folder, info, digest, dict_config)
        if same_config and info.get("status") == "completed":
            return RunResult(info["final_success_rate"], folder.path, info["epochs_completed"], skipped=True)
        if not same_config:
            _check_new_epochs(cfg, folder, info, checkpoint_path)

    state = None
    if info is not None and cfg.checkpoint and checkpoint_path.exists():
        try:
            state = load_checkpoint(checkpoint_path, identity, digest)
            folder.check_rows(state["epoch"])
        except RunFolderCorrupt as err:
            raise _fail_unless_completed(folder, info, err) from None
    trainer = Trainer(cfg)
    try:
        if state is not None:
            restore_checkpoint(trainer, state, checkpoint_path)
            folder.resume(cfg, digest, identity, rows=trainer.epoch)
        else:
            folder.start(cfg, digest, identity)
        folder.write_config(dict_config if dict_config is not None else cfg)
        logger = build_logger(cfg.logger, folder.path, folder.read_config())
        final_success_rate = None  # stays None for a session that ends in an error
        try:
            result = _fit(trainer, folder, checkpoint_path, digest, identity, logger)
            final_success_rate = result.final_success_rate
        finally:
            logger.close(final_success_rate)
    except RunFolderError as err:  # found in what an earlier session left, before this one wrote anything
        raise _fail_unless_completed(folder, info or {}, err) from None
    except BaseException as err:
        folder.fail(err)
        raise
    finally:
        trainer.close()
    folder.complete(result.final_success_rate, result.epochs, result.final_test)
    return result


def _fail_unless_completed(folder: RunFolder, info: dict, err: RunFolderError) -> RunFolderError:
    """An unfinished run that cannot continue is marked failed with the reason: ``err``, to raise. A completed run
    keeps its status (its results stand, only the extension asked of it is refused), so restart=failed would not
    discard it: the error to raise says what does."""
    if info.get("status") != "completed":
        folder.fail(err)
        return err
    return type(err)(str(err).replace(RESTART_HINT, COMPLETED_HINT))


def _mismatch(cfg: Config, folder: RunFolder, info: dict, digest: str, dict_config) -> RunFolderMismatch:
    """The refusal of a config other than the folder's run, naming what differs when herlab's config copy is there."""
    old = folder.read_config()
    differs = ""
    if old is not None:
        node = dict_config if dict_config is not None else OmegaConf.structured(cfg)
        differs = config_differences(old, OmegaConf.to_container(node, resolve=True, enum_to_str=True))
    what = f"differs in {differs}" if differs else f"config hash {info.get('config_hash')}, this config's {digest}"
    return RunFolderMismatch(
        f"{folder.path} holds a run of another config ({what}); give this run another folder (hydra.run.dir=... or "
        "hydra.sweep.dir=...), or add restart=true to discard that run and train this config there"
    )


def _check_new_epochs(cfg: Config, folder: RunFolder, info: dict, checkpoint_path: Path) -> None:
    """The folder's run has this config but another ``budget.epochs``: it is continued from its checkpoint to the
    new number, unless that would drop epochs it has trained or there is no checkpoint to continue from."""
    trained, epochs = info.get("epochs_completed", 0), cfg.budget.epochs
    scratch = "or add restart=true to discard it and train this config from scratch there"
    if epochs < trained:
        raise RunFolderMismatch(
            f"{folder.path} holds this run trained for {trained} epochs, more than budget.epochs={epochs}: use "
            f"budget.epochs={trained} or more to continue it, another folder (hydra.run.dir=...), {scratch}"
        )
    if not checkpoint_path.exists():
        raise RunFolderMismatch(
            f"{folder.path} holds this run trained for {trained} epochs but no {CHECKPOINT} (it ran with "
            f"checkpoint=false), so budget.epochs={epochs} cannot continue it: use another folder "
            f"(hydra.run.dir=...), {scratch}"
        )
    if not cfg.checkpoint:
        raise RunFolderMismatch(
            f"{folder.path} holds this run trained for {trained} epochs; budget.epochs={epochs} continues it from "
            f"{checkpoint_path}, which checkpoint=false does not read: drop checkpoint=false, {scratch}"
        )


def _fit(trainer: Trainer, folder: RunFolder, checkpoint_path: Path, digest: str, identity: str,
         logger: RunLogger) -> RunResult:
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
    steps, wall = trainer.env_steps, trainer.wall_s
    while trainer.epoch < budget.epochs:
        row = trainer.run_epoch(bar, logger)
        success_rate = row["success_rate"]
        folder.append_metrics(**row)
        logger.epoch(row)
        if cfg.checkpoint:
            trainer.save_checkpoint(checkpoint_path, digest, identity)
        # the last epoch's test success and its env steps per second (its collection, updates and tests)
        rate = (row["env_steps"] - steps) / max(row["wall_s"] - wall, 1e-9)
        steps, wall = row["env_steps"], row["wall_s"]
        bar.set_postfix(success=f"{success_rate:.2f}", env_steps_per_s=f"{rate:.0f}")
    bar.close()
    if trainer.epoch > 0 and math.isnan(success_rate):
        success_rate = folder.last_success_rate()
    return RunResult(final_success_rate=success_rate, run_dir=folder.path, epochs=budget.epochs,
                     final_test=trainer.final_test())


def _mean(values: List[float]) -> Optional[float]:
    return float(np.mean(values)) if values else None
