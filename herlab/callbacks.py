"""Hydra callbacks: the end-of-sweep summary that lists failed runs and makes the sweep exit non-zero."""

from __future__ import annotations

import json
import sys
from collections import Counter
from pathlib import Path
from typing import Any

from hydra.experimental.callback import Callback
from omegaconf import DictConfig


class SweepSummary(Callback):
    """After a multirun, count the runs of the sweep folder by status and print each one that did not complete.

    Exits with status 1 when a run failed or did not finish, so scripts and CI notice.
    """

    def on_multirun_end(self, config: DictConfig, **kwargs: Any) -> None:
        sweep_dir = Path(config.hydra.sweep.dir)
        statuses = {}
        for info_path in sorted(sweep_dir.rglob("run.json")):
            statuses[info_path.parent] = json.loads(info_path.read_text())
        counts = Counter(info.get("status") for info in statuses.values())
        print(f"sweep {sweep_dir}: {len(statuses)} runs, " + ", ".join(f"{n} {s}" for s, n in sorted(counts.items())))
        bad = {folder: info for folder, info in statuses.items() if info.get("status") != "completed"}
        for folder, info in bad.items():
            error = info.get("error") or {}
            why = f"{error.get('type')}: {error.get('message')}" if error else info.get("status")
            print(f"  {info.get('status')}: {folder}: {why}", file=sys.stderr)
        if bad:
            sys.exit(1)
