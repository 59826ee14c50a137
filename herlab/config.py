"""herlab's configuration schema.

Every config group of ``conf/`` has one dataclass here. The top-level :class:`Config` is registered in Hydra's
ConfigStore as ``herlab_schema`` and is the first entry of ``conf/config.yaml``'s defaults list, so Hydra itself
refuses an unknown key or a value of the wrong type. What a type cannot express (``k >= 0``, an env id gymnasium
knows, an algorithm that matches the env's action space, ...) is checked by :func:`validate` before any work starts.
"""

from __future__ import annotations

import dataclasses
import enum
import typing
from dataclasses import dataclass, field
from typing import List, Optional

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING, OmegaConf


class ConfigError(ValueError):
    """A config value herlab refuses; the message names the key, the value and what is allowed."""


class Seeding(enum.Enum):
    """How ``seed`` seeds the run (HER+PER report, seed 002 §5.3)."""

    shared = "shared"  # one seed for env, numpy and torch
    independent = "independent"  # distinct seeds for env, numpy and torch, derived from ``seed``


@dataclass
class AlgoConfig:
    """Off-policy learner. Defaults follow OpenAI baselines' DDPG+HER (the HER paper's code)."""

    name: str = MISSING  # ddpg | td3 | dqn
    learning_rate: float = 1e-3  # Adam, actor and critic (or Q-network)
    gamma: float = 0.98  # 1 - 1/T for T = 50
    polyak: float = 0.95  # target <- polyak * target + (1 - polyak) * online, once per cycle
    net_arch: List[int] = field(default_factory=lambda: [256, 256, 256])
    action_l2: float = 1.0  # weight of mean(pi(s)^2) in the actor loss (ddpg, td3)
    clip_obs: float = 200.0  # raw observations and goals are clipped to +-clip_obs ...
    norm_clip: float = 5.0  # ... then normalized by running mean/std and clipped to +-norm_clip
    norm_eps: float = 0.01  # smallest std the normalizer divides by
    normalize: bool = True
    clip_target: bool = True  # clip the TD target to [-1/(1-gamma), 0] when the env's rewards are -1/0
    policy_delay: int = 1  # td3: actor updated every policy_delay critic updates
    target_policy_noise: float = 0.0  # td3: std of the target policy smoothing noise
    target_noise_clip: float = 0.0  # td3: clip of that noise
    max_grad_norm: float = 10.0  # dqn: gradient norm clip
    precision: str = "float32"  # float32 | bfloat16 (autocast matmuls in the train step; fast on AMX CPUs)


@dataclass
class BufferConfig:
    """Replay buffer. ``uniform`` replays stored transitions as they were; ``her`` relabels goals at sample time;
    ``per`` adds proportional prioritization over transitions; ``hgr`` ranks episodes and (transition, goal) pairs."""

    name: str = MISSING  # uniform | her | per | hgr
    size: int = 1_000_000  # capacity in transitions
    alpha: float = 0.6  # per, hgr: P ~ p^alpha over transitions (per) or episodes (hgr)
    beta0: float = 0.4  # per, hgr: IS exponent, annealed linearly to 1 over the run's gradient steps
    alpha_pair: float = 0.6  # hgr: alpha' of the pairs within an episode
    beta0_pair: float = 0.4  # hgr: beta0' of the pairs, annealed to 1
    eps: float = 1e-6  # per, hgr: p = |delta| + eps


@dataclass
class StrategyConfig:
    """Which achieved goal replaces the desired goal of a relabeled transition (HER paper, seed 000)."""

    name: str = MISSING  # final | future | episode | random


@dataclass
class NoiseConfig:
    """Exploration: with probability ``random_eps`` a uniform random action, else the policy's action plus noise.

    For DQN ``random_eps`` is the epsilon of epsilon-greedy, and only ``noise=none`` is accepted.
    """

    name: str = MISSING  # gaussian | ou | none
    sigma: float = 0.2  # std of the Gaussian noise, or of the OU process
    theta: float = 0.15  # ou: mean reversion rate
    dt: float = 1e-2  # ou: time step
    random_eps: float = 0.3


@dataclass
class EnvConfig:
    """A goal-conditioned task: a gymnasium-robotics Fetch env, or bit flipping."""

    name: str = MISSING
    id: str = MISSING  # gymnasium id, or "BitFlipping" for SB3's bit flipping env
    sparse: bool = True  # rewards are -1 (goal not reached) / 0 (reached)
    n_bits: int = 10  # bit flipping only
    max_steps: Optional[int] = None  # bit flipping: episode length (None: n_bits)
    random_goal: bool = True  # bit flipping: a new uniform goal each episode (HER paper) instead of all ones
    continuous: Optional[bool] = None  # bit flipping: action space; None follows the algorithm


@dataclass
class BudgetConfig:
    """How long a run trains: epochs x cycles x (episodes, then batches), then eval episodes each epoch."""

    epochs: int = MISSING
    cycles: int = MISSING
    episodes_per_cycle: int = MISSING
    batches_per_cycle: int = MISSING
    batch_size: int = MISSING
    eval_episodes: int = MISSING


@dataclass
class Config:
    """A whole herlab run."""

    algo: AlgoConfig = MISSING
    buffer: BufferConfig = MISSING
    strategy: StrategyConfig = MISSING
    noise: NoiseConfig = MISSING
    env: EnvConfig = MISSING
    budget: BudgetConfig = MISSING
    k: int = 4  # relabeled goals per real one: relabel probability 1 - 1/(1+k)
    seed: int = 0
    seeding: Seeding = Seeding.shared
    torch_threads: Optional[int] = None  # None: 1, or cores / parallel jobs under the joblib launcher
    progress: bool = True  # tqdm progress bar
    checkpoint: bool = True  # write checkpoint.pt after every epoch, so a rerun continues an interrupted run
    n_envs: int = 1  # envs stepped together to collect a cycle's episodes (one batched policy forward per step)
    vector_env: str = "sync"  # sync: envs in this process; async: one subprocess per env


def run_name(override_dirname: str, seed: int) -> str:
    """The folder name of a run: its overrides (without seed) followed by the seed, so two runs never share one."""
    return f"{override_dirname},seed={seed}" if override_dirname else f"seed={seed}"


def register() -> None:
    """Register the schema and herlab's resolvers; safe to call more than once."""
    ConfigStore.instance().store(name="herlab_schema", node=Config)
    if not OmegaConf.has_resolver("herlab_run_name"):
        OmegaConf.register_new_resolver("herlab_run_name", run_name)


def to_config(cfg) -> Config:
    """Turn a composed DictConfig into a typed :class:`Config` (validated)."""
    if isinstance(cfg, Config):
        typed = cfg
    else:
        _check_known_keys(cfg, Config, "")
        typed = OmegaConf.to_object(cfg)
    validate(typed)
    return typed


def _check_known_keys(node, schema: type, prefix: str) -> None:
    """Hydra's ``+key=value`` can add a key to a structured config; herlab refuses keys its schema lacks."""
    known = typing.get_type_hints(schema)
    for key in node.keys():
        if key not in known:
            raise ConfigError(f"{prefix}{key} is not a herlab config key: allowed keys are {sorted(known)}")
        if dataclasses.is_dataclass(known[key]):
            _check_known_keys(node[key], known[key], f"{prefix}{key}.")


def _require(ok: bool, key: str, value, allowed: str) -> None:
    if not ok:
        raise ConfigError(f"{key}={value!r} is not allowed: {allowed}")


def validate(cfg: Config) -> None:
    """Refuse values a type cannot express. Raises :class:`ConfigError` naming key, value and what is allowed."""
    # Imported here so that the schema module stays free of torch / gymnasium imports.
    from herlab import algo, buffer, env, noise, strategy

    _require(cfg.algo.name in algo.ALGOS, "algo.name", cfg.algo.name, f"one of {sorted(algo.ALGOS)}")
    _require(cfg.buffer.name in buffer.BUFFERS, "buffer.name", cfg.buffer.name, f"one of {sorted(buffer.BUFFERS)}")
    _require(
        cfg.strategy.name in strategy.STRATEGIES,
        "strategy.name",
        cfg.strategy.name,
        f"one of {sorted(strategy.STRATEGIES)}",
    )
    _require(cfg.noise.name in noise.NOISES, "noise.name", cfg.noise.name, f"one of {sorted(noise.NOISES)}")
    _require(cfg.k >= 0, "k", cfg.k, "an integer >= 0 (relabeled goals per real one)")
    _require(
        cfg.torch_threads is None or cfg.torch_threads >= 1, "torch_threads", cfg.torch_threads, "an integer >= 1 or null"
    )
    _require(0.0 <= cfg.algo.gamma < 1.0, "algo.gamma", cfg.algo.gamma, "a float in [0, 1)")
    _require(0.0 <= cfg.algo.polyak <= 1.0, "algo.polyak", cfg.algo.polyak, "a float in [0, 1]")
    _require(cfg.algo.learning_rate > 0, "algo.learning_rate", cfg.algo.learning_rate, "a float > 0")
    _require(cfg.algo.precision in ("float32", "bfloat16"), "algo.precision", cfg.algo.precision,
             "'float32' or 'bfloat16'")
    _require(cfg.algo.policy_delay >= 1, "algo.policy_delay", cfg.algo.policy_delay, "an integer >= 1")
    _require(
        len(cfg.algo.net_arch) >= 1 and all(n >= 1 for n in cfg.algo.net_arch),
        "algo.net_arch",
        cfg.algo.net_arch,
        "a non-empty list of positive layer widths",
    )
    _require(0.0 <= cfg.noise.random_eps <= 1.0, "noise.random_eps", cfg.noise.random_eps, "a float in [0, 1]")
    _require(cfg.noise.sigma >= 0.0, "noise.sigma", cfg.noise.sigma, "a float >= 0")
    for key in ("alpha", "alpha_pair"):
        _require(getattr(cfg.buffer, key) >= 0, f"buffer.{key}", getattr(cfg.buffer, key), "a float >= 0")
    for key in ("beta0", "beta0_pair"):
        value = getattr(cfg.buffer, key)
        _require(0.0 <= value <= 1.0, f"buffer.{key}", value, "a float in [0, 1]")
    _require(cfg.buffer.eps > 0, "buffer.eps", cfg.buffer.eps, "a float > 0")
    _require(cfg.n_envs >= 1, "n_envs", cfg.n_envs, "an integer >= 1")
    _require(
        cfg.budget.episodes_per_cycle % cfg.n_envs == 0,
        "n_envs",
        cfg.n_envs,
        f"a divisor of budget.episodes_per_cycle={cfg.budget.episodes_per_cycle} (a cycle collects whole rounds)",
    )
    _require(cfg.vector_env in ("sync", "async"), "vector_env", cfg.vector_env, "'sync' or 'async'")
    _require(cfg.buffer.size >= 1, "buffer.size", cfg.buffer.size, "an integer >= 1 (transitions)")
    for key in ("epochs", "cycles", "episodes_per_cycle", "batch_size", "eval_episodes"):
        value = getattr(cfg.budget, key)
        _require(value >= 1, f"budget.{key}", value, "an integer >= 1")
    _require(cfg.budget.batches_per_cycle >= 0, "budget.batches_per_cycle", cfg.budget.batches_per_cycle, ">= 0")
    algo.check_algo_config(cfg.algo)
    task = env.make_task(cfg.env, discrete=algo.ALGOS[cfg.algo.name].discrete)  # validates the env config
    if algo.ALGOS[cfg.algo.name].discrete:
        _require(
            cfg.noise.name == "none",
            "noise",
            cfg.noise.name,
            "'none' with algo=dqn (discrete actions take no action noise; noise.random_eps is DQN's epsilon)",
        )
    _require(
        cfg.buffer.size >= task.max_steps,
        "buffer.size",
        cfg.buffer.size,
        f"at least one episode ({task.max_steps} transitions) for env={cfg.env.name}",
    )
