"""Hyperparameter search with Hydra's optuna sweeper (``+search=NAME``, conf/search/; the ``[search]`` extra).

Each trial is one herlab run; what it returns to the sweeper is :func:`objective`, the mean test success of its last
``objective_epochs`` epochs, which the presets maximize. The study is kept in the sweeper's ``storage`` (a sqlite
file for the presets), so the same command again adds ``n_trials`` more trials to it.

Before the first trial starts, :func:`search_bound_jobs` gives one job per end of every searched interval and per
value of every choice or range; the sweep callback composes and validates each, so a search space that reaches an
invalid value (``budget.batch_size=0``, a polyak above 1) is refused before any run, as a basic sweep is.
"""

from __future__ import annotations

import csv
import logging
from pathlib import Path
from typing import List

from hydra.core.override_parser.types import IntervalSweep, Override
from omegaconf import DictConfig

OPTUNA_SWEEPER = "hydra_plugins.hydra_optuna_sweeper.optuna_sweeper.OptunaSweeper"
SQLITE = "sqlite:///"


log = logging.getLogger("herlab")


def objective(run_dir: Path, last_epochs: int) -> float:
    """The mean test success rate of the run's last ``last_epochs`` epochs, read from its metrics.csv; NaN, with a
    warning, when the folder has no metrics (a completed run whose metrics.csv was removed) or no rows."""
    metrics = Path(run_dir) / "metrics.csv"
    if not metrics.exists():
        log.warning("%s is missing: the run's objective is NaN (restart=true trains the run again)", metrics)
        return float("nan")
    with open(metrics, newline="") as f:
        success = [float(row["success_rate"]) for row in csv.DictReader(f)]
    last = success[-last_epochs:]
    return sum(last) / len(last) if last else float("nan")


def is_search(config: DictConfig) -> bool:
    """Whether the multirun of ``config`` is an optuna search."""
    return config.hydra.sweeper.get("_target_") == OPTUNA_SWEEPER


def bound_values(override: Override) -> List[str]:
    """The values of one searched key worth checking: both ends of an interval, every value of a choice or range."""
    value = override.value()
    if isinstance(value, IntervalSweep):
        return [str(value.start), str(value.end)]
    return list(override.sweep_string_iterator())


def search_bound_jobs(overrides: List[Override]) -> List[List[str]]:
    """Jobs that together reach every bound of the search space of ``overrides`` (the sweeper's, parsed): for each
    searched key and each of its :func:`bound_values`, the fixed overrides plus that one value (the other searched
    keys at their config values)."""
    fixed, searched = {}, {}
    for override in overrides:  # a later override of a key replaces an earlier one, as in the sweeper
        key = override.get_key_element()
        fixed.pop(key, None)
        searched.pop(key, None)
        if override.is_sweep_override():
            searched[key] = override
        else:
            fixed[key] = override.input_line
    base = list(fixed.values())
    return [base + [f"{key}={value}"] for key, override in searched.items() for value in bound_values(override)]


def prepare_storage(config: DictConfig) -> None:
    """Create the folder of a sqlite study file (optuna creates the file, not its folder)."""
    if not is_search(config):
        return
    storage = config.hydra.sweeper.get("storage")
    if isinstance(storage, str) and storage.startswith(SQLITE) and storage != SQLITE + ":memory:":
        Path(storage[len(SQLITE):]).parent.mkdir(parents=True, exist_ok=True)
