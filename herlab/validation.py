"""Everything herlab checks about a config before any work starts.

Each group's module checks its own options (:func:`herlab.algo.check_algo_config`,
:func:`herlab.buffer.check_buffer_config`, ...); this module calls them, checks the top-level values, the budget and
what spans groups, and refuses a run whose replay buffer, networks and batches would not fit in this machine's memory.
Every refusal is a :class:`~herlab.config.ConfigError` naming the key, the value and what is allowed.
"""

from __future__ import annotations

import os

from herlab import algo, buffer, env, logger, noise, strategy
from herlab.config import RESTARTS, Config, ConfigError, require

SEED_LIMIT = 2**32  # numpy's and gymnasium's seeds are 32-bit
MAX_THREADS_PER_CORE = 8


def machine_memory_bytes() -> int:
    """Physical memory of this machine."""
    return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")


def _gib(n_bytes: float) -> str:
    return f"{n_bytes / 2**30:,.1f} GiB"


def validate(cfg: Config) -> None:
    """Refuse what a type cannot express. Raises :class:`ConfigError` naming key, value and what is allowed."""
    require(0 <= cfg.seed < SEED_LIMIT, "seed", cfg.seed, f"an integer in [0, 2^32) = [0, {SEED_LIMIT})")
    require(cfg.k >= 0, "k", cfg.k, "an integer >= 0 (relabeled goals per real one)")
    require(cfg.budget.final_test_episodes >= 0, "budget.final_test_episodes", cfg.budget.final_test_episodes,
            "an integer >= 0 (test episodes of the final policy; 0: none)")
    # More threads than cores only contend, and far more crash torch (1,000,000 segfaulted): a bound with room for
    # oversubscription
    most = MAX_THREADS_PER_CORE * (os.cpu_count() or 1)
    require(cfg.torch_threads is None or 1 <= cfg.torch_threads <= most, "torch_threads", cfg.torch_threads,
            f"an integer in [1, {most}] ({MAX_THREADS_PER_CORE} per core of this machine), or null")
    require(cfg.n_envs is None or cfg.n_envs >= 1, "n_envs", cfg.n_envs,
            "an integer >= 1, or null for one env per episode of a cycle")
    require(cfg.vector_env in ("sync", "async"), "vector_env", cfg.vector_env, "'sync' or 'async'")
    require(cfg.restart.lower() in RESTARTS, "restart", cfg.restart,
            "true (train from scratch), failed (from scratch only if the run failed) or false")
    budget = cfg.budget
    for key in ("epochs", "cycles", "episodes_per_cycle", "batch_size", "eval_episodes", "workers"):
        require(getattr(budget, key) >= 1, f"budget.{key}", getattr(budget, key), "an integer >= 1")
    require(1 <= cfg.objective_epochs <= budget.epochs, "objective_epochs", cfg.objective_epochs,
            f"an integer in [1, budget.epochs={budget.epochs}] (the last epochs whose test success a sweeper "
            "maximizes)")
    require(budget.batches_per_cycle >= 0, "budget.batches_per_cycle", budget.batches_per_cycle, "an integer >= 0")
    require(
        cfg.n_envs is None or budget.cycle_episodes % cfg.n_envs == 0,
        "n_envs",
        cfg.n_envs,
        f"a divisor of budget.workers x budget.episodes_per_cycle={budget.cycle_episodes} (a cycle collects whole "
        "rounds)",
    )

    algo.check_device(cfg.device)
    spec = algo.check_algo_config(cfg.algo)
    algo.check_precision(cfg.algo.precision, cfg.device)
    strategy.check_strategy_config(cfg.strategy)
    logger.check_logger_config(cfg.logger)
    noise.check_noise_config(cfg.noise, discrete=spec.discrete)
    buffer.check_buffer_config(cfg.buffer, k=cfg.k, strategy=cfg.strategy.name)
    task = env.make_task(cfg.env, discrete=spec.discrete)  # checks the env config first
    require(
        cfg.buffer.size >= task.max_steps,
        "buffer.size",
        cfg.buffer.size,
        f"at least one episode ({task.max_steps} transitions) for env={cfg.env.name}",
    )
    check_memory(cfg, task)


def check_memory(cfg: Config, task: env.GoalTask) -> None:
    """Refuse a run that could only end in an out-of-memory error, saying what it would need."""
    # key -> (its value, the bytes it costs)
    needs = {
        "buffer.size": (cfg.buffer.size,
                        buffer.memory_bytes(cfg.buffer, task, cfg.strategy.name, cfg.budget.workers)),
        "algo.net_arch": (cfg.algo.net_arch, algo.network_bytes(cfg.algo, task)),
        "budget.batch_size": (cfg.budget.batch_size, algo.batch_bytes(cfg.algo, task, cfg.budget.update_batch_size)),
    }
    available = machine_memory_bytes()
    total = sum(cost for _, cost in needs.values())
    if total > available:
        key = max(needs, key=lambda k: needs[k][1])  # the largest share is the value to make smaller
        value = needs[key][0]
        # bit flipping's n_bits sets the observation, the goal and the episode length, so every share grows with it:
        # where the networks and a batch alone would not fit, no buffer.size can help, and n_bits is the value to name
        if hasattr(cfg.env, "n_bits") and total - needs["buffer.size"][1] > available:
            key, value = "env.n_bits", cfg.env.n_bits
        parts = ", ".join(f"{k}: {_gib(cost)}" for k, (_, cost) in needs.items())
        raise ConfigError(
            f"{key}={value!r} is not allowed: this run would need {_gib(total)} of memory ({parts}; "
            f"env={cfg.env.name} has observations of {task.obs_dim} and goals of {task.goal_dim}), this machine has "
            f"{_gib(available)}; make it smaller"
        )
