"""herlab's configuration schema: one dataclass per option of every config group, and nothing else.

Each option of ``conf/<group>/`` has its own schema here (``DDPGConfig`` for ``algo=ddpg``, ``HERConfig`` for
``buffer=her``, ...), registered in Hydra's ConfigStore as ``<group>/<option>_schema`` and named first in the option's
defaults list. So Hydra itself refuses a key the chosen option does not have: ``buffer.alpha=0.5`` with ``buffer=her``,
``noise.sigma=0.1`` with ``noise=none``, ``algo.max_grad_norm=1`` with ``algo=ddpg``. The top-level :class:`Config`
is ``herlab_schema``, the first entry of ``conf/config.yaml``.

This module imports no implementation. What a type cannot express (ranges, an env id gymnasium knows, memory) is
checked by each group's own module, all of them called by :func:`herlab.validation.validate`.
"""

from __future__ import annotations

import dataclasses
import enum
import hashlib
import math
import typing
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING, OmegaConf
from omegaconf import errors as omegaconf_errors


class ConfigError(ValueError):
    """A config value herlab refuses; the message names the key, the value and what is allowed."""


class Seeding(enum.Enum):
    """How ``seed`` seeds the run (HER+PER report, seed 002 §5.3)."""

    shared = "shared"  # one seed for env, numpy and torch
    independent = "independent"  # distinct seeds for env, numpy and torch, derived from ``seed``


def require(ok: bool, key: str, value, allowed: str) -> None:
    """Raise :class:`ConfigError` for ``key=value`` unless ``ok``; ``allowed`` says what would be accepted."""
    if not ok:
        raise ConfigError(f"{key}={value!r} is not allowed: {allowed}")


def require_finite(value, key: str, lowest: float, inclusive: bool = True) -> None:
    """A finite number >= ``lowest`` (> ``lowest`` when not ``inclusive``)."""
    above = value >= lowest if inclusive else value > lowest
    require(math.isfinite(value) and above, key, value, f"a finite number {'>=' if inclusive else '>'} {lowest}")


# -- algo ---------------------------------------------------------------------------------------------------------


@dataclass
class AlgoConfig:
    """What every off-policy learner takes. Defaults follow OpenAI baselines' DDPG+HER (the HER paper's code)."""

    name: str = MISSING
    learning_rate: float = 1e-3  # Adam, actor and critic (or Q-network)
    gamma: float = 0.98  # 1 - 1/T for T = 50
    polyak: float = 0.95  # target <- polyak * target + (1 - polyak) * online, once per cycle
    net_arch: List[int] = field(default_factory=lambda: [256, 256, 256])
    clip_obs: float = 200.0  # raw observations and goals are clipped to +-clip_obs ...
    norm_clip: float = 5.0  # ... then normalized by running mean/std and clipped to +-norm_clip
    norm_eps: float = 0.01  # smallest std the normalizer divides by
    normalize: bool = True
    # relabeled: statistics from HER-relabeled transitions of each new episode (baselines); episode: its raw states
    # and its desired and achieved goals
    normalizer_update: str = "relabeled"
    # clip the TD target to the return range of the task's rewards (conf/README.md, target clipping)
    clip_target: bool = True
    # float32 | bfloat16: the hidden layers' matmuls of the train step autocast to bfloat16, the output layers (Q,
    # targets, TD errors, priorities) in float32; refused on CPUs without native bfloat16 (AMX or AVX512-BF16)
    precision: str = "float32"


@dataclass
class ActorCriticConfig(AlgoConfig):
    action_l2: float = 1.0  # weight of mean(pi(s)^2) in the actor loss
    # simultaneous: actor and critic gradients both from the networks before the step (baselines' DDPG);
    # critic_first: the critic is stepped, then the actor's gradient taken through it (TD3's order)
    update_order: str = "simultaneous"
    # xavier: Glorot-uniform weights, zero biases (baselines); torch: torch.nn.Linear's default (SB3's networks)
    init: str = "xavier"


@dataclass
class DDPGConfig(ActorCriticConfig):
    """DDPG as in OpenAI baselines HER."""

    name: str = "ddpg"


@dataclass
class TD3Config(ActorCriticConfig):
    """TD3 (Fujimoto et al. 2018) on the DDPG+HER defaults."""

    name: str = "td3"
    update_order: str = "critic_first"  # as TD3's authors' code updates
    policy_delay: int = 2  # actor updated every policy_delay critic updates
    target_policy_noise: float = 0.2  # std of the target policy smoothing noise
    target_noise_clip: float = 0.5  # clip of that noise


@dataclass
class DQNConfig(AlgoConfig):
    """DQN for discrete actions (bit flipping)."""

    name: str = "dqn"
    net_arch: List[int] = field(default_factory=lambda: [256])
    max_grad_norm: float = 10.0  # gradient norm clip


# -- buffer -------------------------------------------------------------------------------------------------------


@dataclass
class BufferConfig:
    """What every replay buffer takes."""

    name: str = MISSING
    size: int = 1_000_000  # capacity in transitions, per worker (budget.workers): N workers keep N x size
    # when full, a new episode overwrites: random, a slot drawn uniformly (baselines' replay buffer); oldest, the
    # slot written longest ago (a ring)
    overwrite: str = "random"


@dataclass
class UniformConfig(BufferConfig):
    """Plain replay: transitions with the goal they were collected with (``k`` and ``strategy`` do not apply)."""

    name: str = "uniform"


@dataclass
class HERConfig(BufferConfig):
    """Hindsight relabeling at sample time: a fraction 1 - 1/(1+k) of samples gets a goal from the strategy."""

    name: str = "her"


@dataclass
class PrioritizedConfig(BufferConfig):
    """What PER and HGR share."""

    alpha: float = 0.6  # P ~ p^alpha (per: transitions; hgr: episodes by their mean pair priority)
    beta0: float = 0.4  # IS exponent, annealed linearly to 1 over the run's gradient steps
    eps: float = 1e-6  # p = |delta| + eps


@dataclass
class PERConfig(PrioritizedConfig):
    """Proportional prioritized replay over transitions, with HER relabeling (seed 002)."""

    name: str = "per"
    # the priority a new transition starts with: max, the largest seen (Schaul et al. 2015; seed 002's Figure 2);
    # td, its own |delta| with the goal it pursued, under the networks that collected it (seed 002, section 6.1)
    new_priority: str = "max"


@dataclass
class HGRConfig(PrioritizedConfig):
    """Hindsight goal ranking (seed 001): episodes by mean pair priority, then (transition, goal) pairs."""

    name: str = "hgr"
    alpha_pair: float = 0.6  # alpha' of the pairs within an episode
    beta0_pair: float = 0.4  # beta0' of the pairs, annealed to 1
    # pairs: original-goal samples draw their transition from the pair distribution, carry the pair IS term and
    # update pair priorities (the authors' code); uniform: they draw it uniformly and update nothing
    original_goal: str = "pairs"
    # batch: IS weights divided by the batch's largest; global: each level's weight by the largest it can take in
    # the whole buffer (the authors' "global_norm", used for Push and Slide)
    weight_norm: str = "batch"


# -- strategy -----------------------------------------------------------------------------------------------------


@dataclass
class StrategyConfig:
    """Which achieved goal replaces the desired goal of a relabeled transition (HER paper, seed 000)."""

    name: str = MISSING  # final | future | episode | random


# -- logger -------------------------------------------------------------------------------------------------------


@dataclass
class LoggerConfig:
    """Where a run's numbers go besides metrics.csv, which stays the record analysis reads."""

    name: str = "none"  # none | tensorboard | wandb


@dataclass
class WandbLoggerConfig(LoggerConfig):
    """Weights & Biases: one W&B run per session of a herlab run, its files under the run folder's wandb/."""

    name: str = "wandb"
    project: str = "herlab"
    mode: str = "offline"  # offline: files only (`wandb sync` uploads them); online: needs `wandb login`; disabled


# -- noise --------------------------------------------------------------------------------------------------------


@dataclass
class NoiseConfig:
    """Exploration: with probability ``random_eps`` a uniform random action, else the policy's action plus noise.

    For DQN ``random_eps`` is the epsilon of epsilon-greedy (``algo=dqn`` selects ``noise=none``).
    """

    name: str = MISSING
    random_eps: float = 0.3


@dataclass
class NoNoiseConfig(NoiseConfig):
    name: str = "none"


@dataclass
class GaussianNoiseConfig(NoiseConfig):
    name: str = "gaussian"
    sigma: float = 0.2  # std of the noise at every step


@dataclass
class OUNoiseConfig(NoiseConfig):
    """Ornstein-Uhlenbeck noise x_{n+1} = x_n - theta x_n dt + s sqrt(dt) N(0, 1) (SB3's process)."""

    name: str = "ou"
    # stationary: sigma is the std of the noise at every step (each episode starts from the stationary law, and
    # s = sigma sqrt((1 - (1 - theta dt)^2) / dt)); sb3: sigma is SB3's s and each episode starts at 0
    parameterization: str = "stationary"
    sigma: float = 0.2
    theta: float = 0.15  # mean reversion rate
    dt: float = 1e-2  # time step


# -- env ----------------------------------------------------------------------------------------------------------


@dataclass
class EnvConfig:
    """A goal-conditioned task."""

    name: str = MISSING
    id: str = MISSING  # gymnasium id, or "BitFlipping" for SB3's bit flipping env
    fixed_goal: bool = False  # the same goal in every episode (seed 000's single-goal experiment)


@dataclass
class FetchConfig(EnvConfig):
    """A gymnasium-robotics Fetch task; ``sparse`` must match the id (``...Dense-v4`` is the dense reward)."""

    sparse: bool = True  # rewards are -1 (goal not reached) / 0 (reached); false: minus the distance
    # the dense reward (sparse=false): distance, gymnasium's -|g - ag|; squared_distance, -|g - ag|^2, the shaped
    # reward of the HER paper's Figure 5 (seed 000)
    dense_reward: str = "distance"
    # with fixed_goal: the goal of the env's first episode after reset(seed=fixed_goal_seed), i.e. one draw from the
    # task's own goal distribution, the same for every run and seed of the config
    fixed_goal_seed: int = 0


@dataclass
class BitFlipConfig(EnvConfig):
    """Bit flipping (HER paper): n bits, one action flips one bit, reward 0 only when state == goal. A new uniform
    goal each episode; ``fixed_goal=true``: all ones every episode (SB3's env, the seed's "target g = 111")."""

    id: str = "BitFlipping"
    n_bits: int = 10
    max_steps: Optional[int] = None  # episode length (None: n_bits)
    continuous: Optional[bool] = None  # action space; None follows the algorithm


# -- budget -------------------------------------------------------------------------------------------------------


@dataclass
class BudgetConfig:
    """How long a run trains: epochs x cycles x (episodes, then batches), then eval episodes each epoch.

    ``workers`` emulates the N MPI workers of OpenAI baselines (the HER paper's code) in one process: each worker
    collects ``episodes_per_cycle`` episodes per cycle into a replay of ``buffer.size`` transitions, takes its
    gradient on its own ``batch_size`` transitions, and the gradients are summed (MPI Adam); each runs
    ``eval_episodes`` test episodes. One learner here keeps N x ``buffer.size`` transitions and takes each gradient
    step on N x ``batch_size`` of them: the mean of N workers' mean losses is the mean loss over their union, and
    the sum of N gradients is N times that mean's gradient, which Adam's update m / sqrt(v) does not see (up to its
    epsilon of 1e-8), so the schedule is the same (herlab/README.md, workers).

    ``final_test_episodes``: after the last epoch the final policy runs this many test episodes (all workers
    together), recorded in run.json as ``final_test`` (seed 002's Table 1 measure: 50); 0 runs none.
    """

    epochs: int = MISSING
    cycles: int = MISSING
    episodes_per_cycle: int = MISSING  # per worker
    batches_per_cycle: int = MISSING
    batch_size: int = MISSING  # per worker
    eval_episodes: int = MISSING  # per worker
    workers: int = 1
    final_test_episodes: int = 0

    @property
    def cycle_episodes(self) -> int:
        """Episodes collected per cycle by all workers."""
        return self.workers * self.episodes_per_cycle

    @property
    def update_batch_size(self) -> int:
        """Transitions in one gradient step: every worker's batch."""
        return self.workers * self.batch_size

    @property
    def test_episodes(self) -> int:
        """Test episodes per epoch, all workers'."""
        return self.workers * self.eval_episodes


# -- the whole run ------------------------------------------------------------------------------------------------

DEFAULT_K = 4
DEFAULT_STRATEGY = "future"


@dataclass
class Config:
    """A whole herlab run. Each group's node is the schema of the option chosen for it (:data:`SCHEMAS`)."""

    algo: Any = MISSING
    buffer: Any = MISSING
    strategy: StrategyConfig = MISSING
    noise: Any = MISSING
    env: Any = MISSING
    budget: BudgetConfig = MISSING
    logger: Any = field(default_factory=LoggerConfig)
    k: int = DEFAULT_K  # relabeled goals per real one: relabel probability 1 - 1/(1+k)
    seed: int = 0  # in [0, 2^32)
    seeding: Seeding = Seeding.shared
    torch_threads: Optional[int] = None  # None: all cores for one run at a time, cores / jobs under joblib
    device: str = "auto"  # where networks, optimizers and batches live: auto (CUDA when torch sees one), cpu, cuda
    progress: bool = True  # tqdm progress bar
    checkpoint: bool = True  # write checkpoint.pt after every epoch, so a rerun continues an interrupted run
    # true: discard what the run folder holds (metrics, checkpoint) and train from scratch; failed: only if its run
    # failed (a sweep's completed runs are skipped, its interrupted ones continue); false: neither
    restart: str = "false"
    # envs stepped together to collect a cycle's episodes (one batched policy forward per step); None: one per
    # episode of a cycle (budget.workers x episodes_per_cycle), as each baselines worker steps its rollouts together
    n_envs: Optional[int] = None
    vector_env: str = "sync"  # sync: envs in this process; async: one subprocess per env
    # what `python -m herlab` returns to a sweeper that optimizes (hydra/sweeper=optuna): the mean test success over
    # the run's last objective_epochs epochs (1: the final success rate)
    objective_epochs: int = 1


    @property
    def envs(self) -> int:
        """The number of envs a run steps together: ``n_envs``, or all of a cycle's episodes when it is None."""
        return self.n_envs if self.n_envs is not None else self.budget.cycle_episodes


RESTARTS = ("false", "true", "failed")  # restart (Hydra's true/false arrive as the strings "True"/"False")

# Top-level keys that change how a run is shown, scheduled or stored, not what it is: left out of the run's config
# hash (herlab.run_folder) and never a variant or a column in analysis (analysis.runs). Two of them, torch_threads
# and device, change the floating-point rounding of the gradient steps, so a run repeats digit for digit only at the
# same values (run.json records them, per resumed segment too); its config, and what it samples, stay the same.
NON_RESULT_KEYS = ("progress", "torch_threads", "checkpoint", "vector_env", "restart", "logger", "device",
                   "objective_epochs")


# Keys added to a schema after runs were made with it, each with the value at which a run behaves as runs made before
# the key existed. At that value the key is left out of the run hashes (herlab.run_folder), so the folders of earlier
# runs still continue, extend or skip under the code that added it. (group, key) -> neutral value.
# A saved config without one of them is read (:func:`from_saved`) at that value too.
ADDED_KEYS = {
    ("env", "fixed_goal"): False,
    ("env", "fixed_goal_seed"): 0,
    ("env", "dense_reward"): "distance",
    ("algo", "update_order"): "critic_first",
    ("algo", "init"): "torch",
    ("buffer", "overwrite"): "oldest",
    ("budget", "final_test_episodes"): 0,
    ("buffer", "new_priority"): "max",
}


# The schema of every option of every group with more than one schema: conf/<group>/<option>.yaml names
# ``<option>_schema`` first in its defaults list.
SCHEMAS: Dict[str, Dict[str, type]] = {
    "algo": {"ddpg": DDPGConfig, "td3": TD3Config, "dqn": DQNConfig},
    "buffer": {"uniform": UniformConfig, "her": HERConfig, "per": PERConfig, "hgr": HGRConfig},
    "noise": {"gaussian": GaussianNoiseConfig, "ou": OUNoiseConfig, "none": NoNoiseConfig},
    "env": {"fetch": FetchConfig, "bit_flip": BitFlipConfig},
    "logger": {"none": LoggerConfig, "tensorboard": LoggerConfig, "wandb": WandbLoggerConfig},
}


# Longest run folder name: file systems allow 255 bytes, and a search's overrides (six floats of 17 digits) exceed it.
MAX_RUN_NAME = 200


def run_name(override_dirname: str, seed: int) -> str:
    """The folder name of a run: its overrides (without seed) followed by the seed, so two runs never share one.
    Overrides too long for a file name are cut and followed by a hash of them all, which keeps names distinct."""
    if len(override_dirname.encode()) + len(f",seed={seed}") > MAX_RUN_NAME:
        digest = hashlib.sha1(override_dirname.encode()).hexdigest()[:12]
        override_dirname = f"{override_dirname.encode()[:MAX_RUN_NAME - 60].decode(errors='ignore')}...{digest}"
    return f"{override_dirname},seed={seed}" if override_dirname else f"seed={seed}"


def register() -> None:
    """Register the schemas and herlab's resolvers; safe to call more than once."""
    store = ConfigStore.instance()
    store.store(name="herlab_schema", node=Config)
    for group, options in SCHEMAS.items():
        for option, schema in options.items():
            store.store(group=group, name=f"{option}_schema", node=schema)
    if not OmegaConf.has_resolver("herlab_run_name"):
        OmegaConf.register_new_resolver("herlab_run_name", run_name)


def to_config(cfg) -> Config:
    """Turn a composed DictConfig into a typed :class:`Config`, refusing keys no schema has (not yet validated:
    see :func:`herlab.validation.validate`)."""
    if isinstance(cfg, Config):
        return cfg
    try:
        _check_known_keys(cfg, Config, "")
        return OmegaConf.to_object(cfg)
    except omegaconf_errors.MissingMandatoryValue as err:
        # e.g. env=bit_flip_schema: a schema chosen as if it were an option leaves its keys without values
        key = err.full_key or "a key"
        group = key.split(".")[0]
        raise ConfigError(f"{key} has no value: {group}=... must name an option of conf/{group}, not its schema "
                          "(python -m herlab --help lists the options)") from None
    except omegaconf_errors.OmegaConfBaseException as err:  # an interpolation that fails or gives the wrong type
        lines = str(err).strip().splitlines()
        key = getattr(err, "full_key", None) or "a value"
        raise ConfigError(f"{key} is not allowed: {lines[0] if lines else type(err).__name__}") from None


def from_saved(saved: dict) -> Config:
    """The typed :class:`Config` of a run folder's ``config.yaml`` (as :class:`~herlab.run_folder.RunFolder` saved
    it): each group's node gets the schema of its option back, so the config is exactly the run's, whatever
    conf/ says today. Raises :class:`ConfigError` for a file that is not such a config."""
    try:
        groups = {}
        for group, options in SCHEMAS.items():
            if group == "logger" and group not in saved:  # runs saved before the logger group existed
                continue
            node = saved[group]
            if group == "env":
                option = "bit_flip" if node.get("id") == "BitFlipping" else "fetch"
                if "random_goal" in node:  # bit flipping runs saved before env.fixed_goal replaced it
                    node = {**node, "fixed_goal": not node["random_goal"]}
                    del node["random_goal"]
            else:
                option = node["name"]
            schema_keys = typing.get_type_hints(options[option])
            node = {**{key: neutral for (g, key), neutral in ADDED_KEYS.items() if g == group and key in schema_keys},
                    **node}
            groups[group] = OmegaConf.merge(OmegaConf.structured(options[option]), node)
        rest = {key: value for key, value in saved.items() if key not in SCHEMAS}
        if "budget" in rest:  # the budget has one schema: the keys it gained since the run was saved
            rest["budget"] = {**{key: neutral for (g, key), neutral in ADDED_KEYS.items() if g == "budget"},
                              **rest["budget"]}
        merged = OmegaConf.merge(OmegaConf.structured(Config), rest, groups)
        return OmegaConf.to_object(merged)
    except (KeyError, TypeError, AttributeError, ValueError, omegaconf_errors.OmegaConfBaseException) as err:
        raise ConfigError(f"not a herlab run config: {err}") from None


def _check_known_keys(node, schema: type, prefix: str) -> None:
    """Hydra's ``+key=value`` can add a key to a structured config; herlab refuses keys its schema lacks."""
    known = typing.get_type_hints(schema)
    for key in node.keys():
        if key not in known:
            where = f"{prefix.rstrip('.')} ({schema.__name__})" if prefix else "the top level"
            raise ConfigError(f"{prefix}{key} is not a herlab config key at {where}: allowed keys are {sorted(known)}")
        child = node[key]
        child_schema = OmegaConf.get_type(node, key) if OmegaConf.is_config(child) else None
        if child_schema is not None and dataclasses.is_dataclass(child_schema):
            _check_known_keys(child, child_schema, f"{prefix}{key}.")
