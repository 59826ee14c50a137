"""What a run writes: ``metrics.csv`` (one row per epoch, flushed when the epoch ends) and ``run.json`` (status,
final success rate, package versions, error). Hydra writes the resolved config to ``.hydra/`` beside them.
"""

from __future__ import annotations

import csv
import dataclasses
import hashlib
import json
import os
import traceback
from datetime import datetime, timezone
from importlib import metadata
from pathlib import Path
from typing import Optional

METRICS_COLUMNS = (
    "epoch",
    "env_steps",
    "episodes",
    "updates",
    "success_rate",
    "train_success_rate",
    "critic_loss",
    "actor_loss",
    "q_mean",
    "wall_s",
)
VERSIONED_PACKAGES = ("herlab", "torch", "stable-baselines3", "gymnasium", "gymnasium-robotics", "mujoco", "hydra-core")


class RunFolderMismatch(RuntimeError):
    """The folder already holds a run of another config."""


# Keys that change how a run is shown or scheduled, never its results.
NON_RESULT_KEYS = ("progress", "torch_threads", "checkpoint", "vector_env")


def config_hash(cfg) -> str:
    """A digest of everything in the config that can change a run's results."""
    values = {k: v for k, v in dataclasses.asdict(cfg).items() if k not in NON_RESULT_KEYS}
    text = json.dumps(values, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def package_versions() -> dict:
    versions = {}
    for name in VERSIONED_PACKAGES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = None
    return versions


def _now() -> str:
    return datetime.now(timezone.utc).isoformat(timespec="seconds")


class RunFolder:
    """The files of one run in ``path`` (usually Hydra's output folder)."""

    def __init__(self, path: Path) -> None:
        self.path = Path(path)
        self.metrics_path = self.path / "metrics.csv"
        self.info_path = self.path / "run.json"
        self.info: dict = {}

    def read_info(self) -> Optional[dict]:
        return read_info(self.path)

    def start(self, cfg, digest: str) -> None:
        """A new run: a metrics.csv with only its header, run.json ``running``."""
        self.path.mkdir(parents=True, exist_ok=True)
        with open(self.metrics_path, "w", newline="") as f:
            csv.writer(f).writerow(METRICS_COLUMNS)
        self.info = {
            "status": "running",
            "final_success_rate": None,
            "epochs_completed": 0,
            "seed": cfg.seed,
            "torch_threads": cfg.torch_threads,
            "config_hash": digest,
            "started": _now(),
            "finished": None,
            "resumed": [],
            "versions": package_versions(),
            "error": None,
        }
        self._write_info()

    def resume(self, cfg, digest: str, rows: int) -> None:
        """Continue a run from a checkpoint after ``rows`` epochs: metrics.csv is cut back to exactly those rows,
        which drops a row written after the checkpoint and any half-written line."""
        with open(self.metrics_path, newline="") as f:
            lines = f.read().splitlines(keepends=True)
        if len(lines) < rows + 1:
            raise RuntimeError(f"{self.metrics_path} has {len(lines) - 1} rows, its checkpoint {rows}: cannot resume")
        tmp = self.metrics_path.with_suffix(".csv.tmp")
        tmp.write_text("".join(lines[: rows + 1]))
        os.replace(tmp, self.metrics_path)
        self.info = read_info(self.path) or {}
        self.info.update(status="running", epochs_completed=rows, config_hash=digest, error=None, finished=None)
        self.info.setdefault("resumed", []).append({"at": _now(), "epochs_completed": rows})
        self.info["versions"] = package_versions()
        self._write_info()

    def last_success_rate(self) -> float:
        with open(self.metrics_path, newline="") as f:
            rows = list(csv.DictReader(f))
        return float(rows[-1]["success_rate"]) if rows else float("nan")

    def append_metrics(self, **row) -> None:
        missing = set(METRICS_COLUMNS) - set(row)
        if missing:
            raise ValueError(f"metrics row lacks {sorted(missing)}")
        with open(self.metrics_path, "a", newline="") as f:
            csv.writer(f).writerow(["" if row[c] is None else row[c] for c in METRICS_COLUMNS])
            f.flush()
            os.fsync(f.fileno())
        self.info["epochs_completed"] = int(row["epoch"]) + 1
        self._write_info()

    def complete(self, final_success_rate: float, epochs: int) -> None:
        self.info.update(status="completed", final_success_rate=final_success_rate, finished=_now())
        self._write_info()

    def fail(self, err: BaseException) -> None:
        self.info.update(
            status="failed",
            finished=_now(),
            error={"type": type(err).__name__, "message": str(err), "traceback": traceback.format_exc()},
        )
        self._write_info()

    def _write_info(self) -> None:
        # Written to a temporary file and renamed, so a reader never sees half a run.json.
        tmp = self.info_path.with_suffix(".json.tmp")
        tmp.write_text(json.dumps(self.info, indent=2) + "\n")
        os.replace(tmp, self.info_path)


def read_info(path: Path) -> Optional[dict]:
    info = Path(path) / "run.json"
    return json.loads(info.read_text()) if info.exists() else None
