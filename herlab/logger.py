"""The ``logger`` config group: following a run live, besides its metrics.csv.

metrics.csv is the record: analysis reads it, and every run writes it whatever the logger. A logger is an extra
view of the same numbers while the run trains:

- ``none`` (default): nothing more;
- ``tensorboard``: event files under ``<run folder>/tensorboard/``: each epoch's metrics row under ``epoch/``
  (x = env steps), each cycle's critic loss, actor loss and mean Q under ``cycle/`` (x = env steps at the end of
  the cycle's collection), and the run's config as TensorBoard hparams with the final success rate as their metric.
  ``tensorboard --logdir RUN_OR_SWEEP_FOLDER`` shows them. Needs ``pip install -e ".[tensorboard]"``;
- ``wandb``: a Weights & Biases run under ``<run folder>/wandb/`` with the same scalars against env steps, the
  run's config, and the final success rate in its summary; ``logger.mode=offline`` (default) writes files only,
  which ``wandb sync`` uploads later. Needs ``pip install -e ".[wandb]"``.

A logger never changes a run's results: ``logger`` is one of the config's non-result keys.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path
from typing import Optional

from herlab.config import ConfigError, LoggerConfig, require

LOGGERS = ("none", "tensorboard", "wandb")
TENSORBOARD_DIR = "tensorboard"
WANDB_MODES = ("offline", "online", "disabled")
# the extra that installs each logger's package: (module, extra)
PACKAGES = {"tensorboard": ("tensorboard", "tensorboard"), "wandb": ("wandb", "wandb")}


def check_logger_config(cfg: LoggerConfig) -> None:
    """Refuse an unknown logger, or one whose package is not installed, before any work starts."""
    require(cfg.name in LOGGERS, "logger", cfg.name, f"one of {', '.join(LOGGERS)}")
    if cfg.name == "wandb":
        require(cfg.mode in WANDB_MODES, "logger.mode", cfg.mode, f"one of {', '.join(WANDB_MODES)}")
    if cfg.name in PACKAGES:
        module, extra = PACKAGES[cfg.name]
        if importlib.util.find_spec(module) is None:
            raise ConfigError(f"logger={cfg.name} needs the {module} package: pip install -e \".[{extra}]\"")


class RunLogger:
    """The ``none`` logger, and what every logger offers the trainer."""

    def cycle(self, env_steps: int, critic_loss: float, actor_loss: Optional[float], q_mean: float) -> None:
        """After each cycle's gradient steps."""

    def epoch(self, row: dict) -> None:
        """After each epoch, with the row just written to metrics.csv."""

    def close(self, final_success_rate: Optional[float] = None) -> None:
        """At the end of this session of the run (``final_success_rate`` when the run completed)."""


class TensorBoardLogger(RunLogger):
    def __init__(self, run_dir: Path, config: dict) -> None:
        from torch.utils.tensorboard import SummaryWriter

        self.writer = SummaryWriter(log_dir=str(Path(run_dir) / TENSORBOARD_DIR))
        self.hparams = flat_hparams(config)

    def cycle(self, env_steps, critic_loss, actor_loss, q_mean) -> None:
        self.writer.add_scalar("cycle/critic_loss", critic_loss, env_steps)
        if actor_loss is not None:
            self.writer.add_scalar("cycle/actor_loss", actor_loss, env_steps)
        self.writer.add_scalar("cycle/q_mean", q_mean, env_steps)

    def epoch(self, row: dict) -> None:
        for key, value in row.items():
            if key not in ("epoch", "env_steps") and value is not None:
                self.writer.add_scalar(f"epoch/{key}", value, row["env_steps"])
        self.writer.flush()  # a reader sees each epoch as soon as metrics.csv does

    def close(self, final_success_rate: Optional[float] = None) -> None:
        if final_success_rate is not None:
            # run_name=".": the hparams go into the run's own event folder, not a subfolder per call
            self.writer.add_hparams(self.hparams, {"hparam/final_success_rate": final_success_rate}, run_name=".")
        self.writer.close()


class WandbLogger(RunLogger):
    def __init__(self, run_dir: Path, config: dict, project: str, mode: str) -> None:
        import wandb

        # the run folder's name (its overrides and seed) names the W&B run; its sweep folder groups a sweep's runs
        self.run = wandb.init(project=project, mode=mode, dir=str(run_dir), config=config, name=Path(run_dir).name,
                              group=Path(run_dir).parent.name, reinit="create_new")

    def cycle(self, env_steps, critic_loss, actor_loss, q_mean) -> None:
        values = {"cycle/critic_loss": critic_loss, "cycle/q_mean": q_mean}
        if actor_loss is not None:
            values["cycle/actor_loss"] = actor_loss
        self.run.log(values, step=env_steps)

    def epoch(self, row: dict) -> None:
        # at the env steps of the epoch's last cycle: W&B steps only go forward, and the two share them
        values = {f"epoch/{key}": value for key, value in row.items() if key != "env_steps" and value is not None}
        self.run.log(values, step=row["env_steps"])

    def close(self, final_success_rate: Optional[float] = None) -> None:
        if final_success_rate is not None:
            self.run.summary["final_success_rate"] = final_success_rate
        self.run.finish()


def flat_hparams(config: dict, prefix: str = "") -> dict:
    """A nested config as TensorBoard hparams: dotted keys, values that are numbers, strings or bools."""
    flat = {}
    for key, value in config.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            flat.update(flat_hparams(value, f"{name}."))
        elif isinstance(value, (bool, int, float, str)):
            flat[name] = value
        else:  # lists (net_arch), None
            flat[name] = str(value)
    return flat


def build_logger(cfg: LoggerConfig, run_dir: Path, config: dict) -> RunLogger:
    """The logger of ``cfg`` for the run in ``run_dir``; ``config`` is the run's resolved config as a dict."""
    check_logger_config(cfg)
    if cfg.name == "tensorboard":
        return TensorBoardLogger(run_dir, config)
    if cfg.name == "wandb":
        return WandbLogger(run_dir, config, cfg.project, cfg.mode)
    return RunLogger()
