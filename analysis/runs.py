"""Finding run folders and reading what they wrote: ``metrics.csv``, ``config.yaml`` and ``run.json``.

A run's config is herlab's own copy, ``config.yaml`` in the run folder, written when the run starts. Hydra's
``.hydra/config.yaml`` is read only when that copy is absent (runs from before herlab wrote one): Hydra rewrites it
for every command started on the folder, also for a rerun of another config that herlab then refuses.

The analysis reads only these files; it never imports the trainer.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, List, Optional, Sequence

import pandas as pd
import yaml

# Config keys every table shows, in this order; other keys appear only when they vary.
STANDARD_KEYS = ("env", "algo", "buffer", "strategy", "k", "noise", "seed", "seeding")
# Keys that never change a result: not columns, never a variant.
IGNORED_KEYS = {"progress", "torch_threads", "restart"}
GROUP_NAME_KEYS = {"env.name": "env", "algo.name": "algo", "buffer.name": "buffer", "strategy.name": "strategy",
                   "noise.name": "noise"}


@dataclass
class Run:
    """One run folder as read from disk."""

    folder: Path
    config: Dict[str, object]
    status: str  # completed | failed | running | incomplete
    reason: str = ""  # why a run is not completed
    metrics: Optional[pd.DataFrame] = None


@dataclass
class RunSet:
    runs: List[Run] = field(default_factory=list)

    @property
    def included(self) -> List[Run]:
        return [r for r in self.runs if r.status == "completed"]

    @property
    def excluded(self) -> List[Run]:
        return [r for r in self.runs if r.status != "completed"]


def find_run_folders(paths: Sequence[Path]) -> List[Path]:
    """Every folder under ``paths`` (or a path itself) that holds a run: its ``run.json``, Hydra's
    ``.hydra/config.yaml``, or herlab's ``config.yaml`` beside a ``metrics.csv`` (alone, a ``config.yaml`` could be
    any config file, such as herlab's own ``conf/config.yaml``)."""
    folders = set()
    for path in paths:
        path = Path(path)
        folders.update(info.parent for info in path.rglob("run.json"))
        folders.update(config.parent.parent for config in path.rglob(".hydra/config.yaml"))
        folders.update(m.parent for m in path.rglob("metrics.csv") if (m.parent / "config.yaml").exists())
    return sorted(folders)


def read_config(folder: Path) -> dict:
    """The run's nested config: herlab's ``config.yaml``, else Hydra's ``.hydra/config.yaml``, else empty."""
    for config in (folder / "config.yaml", folder / ".hydra" / "config.yaml"):
        if config.exists():
            return yaml.safe_load(config.read_text()) or {}
    return {}


def flatten_config(config: dict, prefix: str = "") -> Dict[str, object]:
    """Nested config -> {"algo.gamma": 0.98, ...}, with each group's ``name`` under the group's own key."""
    flat: Dict[str, object] = {}
    for key, value in config.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            flat.update(flatten_config(value, f"{name}."))
        elif isinstance(value, list):
            flat[name] = str(value)
        else:
            flat[GROUP_NAME_KEYS.get(name, name)] = value
    return flat


def read_run(folder: Path) -> Run:
    config = flatten_config(read_config(folder))
    for key in IGNORED_KEYS:
        config.pop(key, None)
    metrics_path, info_path = folder / "metrics.csv", folder / "run.json"
    metrics = None
    if metrics_path.exists():
        try:
            metrics = pd.read_csv(metrics_path)
        except (pd.errors.EmptyDataError, pd.errors.ParserError) as err:
            return Run(folder, config, "incomplete", f"metrics.csv unreadable: {err}")
    if not info_path.exists():
        return Run(folder, config, "incomplete", "no run.json: the run never started", metrics)
    info = json.loads(info_path.read_text())
    status = info.get("status")
    if status == "failed":
        error = info.get("error") or {}
        reason = f"{error.get('type', 'error')}: {error.get('message', '')}".strip()
        return Run(folder, config, "failed", reason, metrics)
    if status == "running":
        done = info.get("epochs_completed", 0)
        return Run(folder, config, "running", f"still running or interrupted after {done} epochs", metrics)
    if metrics is None or metrics.empty:
        return Run(folder, config, "incomplete", "no metrics rows", metrics)
    planned = config.get("budget.epochs")
    if planned is not None and len(metrics) < int(planned):
        return Run(folder, config, "incomplete", f"{len(metrics)} of {planned} epochs in metrics.csv", metrics)
    return Run(folder, config, "completed", "", metrics)


def load_runs(paths: Sequence[Path]) -> RunSet:
    return RunSet([read_run(folder) for folder in find_run_folders(paths)])


def varying_keys(runs: Sequence[Run]) -> List[str]:
    """Config keys whose value differs between runs (standard keys first)."""
    keys = sorted({k for r in runs for k in r.config})
    varying = [k for k in keys if len({repr(r.config.get(k)) for r in runs}) > 1]
    return [k for k in STANDARD_KEYS if k in varying] + [k for k in varying if k not in STANDARD_KEYS]


def variant_keys(runs: Sequence[Run]) -> List[str]:
    """What tells variants apart: the keys that vary, minus the seed (runs of one variant) and the env (a panel),
    minus keys that only follow from the env or from keys already chosen (``algo.net_arch`` follows ``algo`` when
    the options' defaults differ), so that labels stay short."""
    chosen: List[str] = []
    for key in varying_keys(runs):
        if key in ("seed", "env"):
            continue
        groups: Dict[tuple, set] = {}
        for run in runs:
            group = tuple(repr(run.config.get(k)) for k in ["env", *chosen])
            groups.setdefault(group, set()).add(repr(run.config.get(key)))
        if any(len(values) > 1 for values in groups.values()):
            chosen.append(key)
    return chosen


def variant_label(config: Dict[str, object], keys: Sequence[str]) -> str:
    if not keys:
        return f"{config.get('algo')}+{config.get('buffer')}"
    return ", ".join(f"{k}={config.get(k)}" for k in keys)


def long_table(run_set: RunSet) -> pd.DataFrame:
    """Every run's metrics, one row per run x epoch, with its config columns, variant, status and folder."""
    runs = run_set.runs
    columns = [k for k in STANDARD_KEYS] + [k for k in varying_keys(runs) if k not in STANDARD_KEYS]
    keys = variant_keys(run_set.included or runs)
    frames = []
    for run in runs:
        metrics = run.metrics if run.metrics is not None else pd.DataFrame({"epoch": []})
        frame = metrics.copy()
        for key in columns:
            frame[key] = run.config.get(key)
        frame["variant"] = variant_label(run.config, keys)
        frame["status"] = run.status
        frame["folder"] = str(run.folder)
        frames.append(frame)
    table = pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()
    first = columns + ["variant", "status", "folder"]
    return table[first + [c for c in table.columns if c not in first]]
