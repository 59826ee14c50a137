"""The ``logger`` config group: following a run live, besides its metrics.csv.

metrics.csv is the record: analysis reads it, and every run writes it whatever the logger. A logger is an extra
view of the same numbers while the run trains:

- ``none`` (default): nothing more;
- ``tensorboard``: event files under ``<run folder>/tensorboard/``: each epoch's metrics row under ``epoch/``
  (x = env steps), each cycle's critic loss, actor loss and mean Q under ``cycle/`` (x = env steps at the end of
  the cycle's collection), and the run's config as TensorBoard hparams with the final success rate as their metric.
  ``tensorboard --logdir RUN_OR_SWEEP_FOLDER`` shows them. Needs ``pip install -e ".[tensorboard]"``.

A logger never changes a run's results: ``logger`` is one of the config's non-result keys.
"""

from __future__ import annotations

from pathlib import Path
from typing import Optional

from herlab.config import ConfigError, LoggerConfig, require

LOGGERS = ("none", "tensorboard")
TENSORBOARD_DIR = "tensorboard"


def check_logger_config(cfg: LoggerConfig) -> None:
    """Refuse an unknown logger, or one whose package is not installed, before any work starts."""
    require(cfg.name in LOGGERS, "logger", cfg.name, f"one of {', '.join(LOGGERS)}")
    if cfg.name == "tensorboard":
        try:
            import tensorboard  # noqa: F401
        except ImportError:
            raise ConfigError(
                "logger=tensorboard needs the tensorboard package: pip install -e \".[tensorboard]\""
            ) from None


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
    return RunLogger()
