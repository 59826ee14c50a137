"""A peer reproduction's learning speed beside herlab's: epochs and env steps to a success threshold.

A peer file (``analysis/references/peers/her_pytorch.yaml``) holds what another implementation's published curves show, read
off its figure: per env and variant, the epochs trained (counted from 1) after which its curve first reaches each
threshold, with the schedule that turns epochs into env steps (workers, cycles per epoch, episodes per cycle,
steps per episode)::

    source: "TianhongDai/hindsight-experience-replay, figures/results.png: median of 5 seeds, read off the figure"
    rows:
      - env: fetch_push
        variant: {buffer: her}
        workers: 8
        epochs: 50
        seeds: 5
        epochs_to: {0.5: 13, 0.9: 17}   # null: never within its `epochs`

:func:`peer_table` puts herlab's runs of each row beside it: the epoch at which the median curve over herlab's
seeds first reaches the threshold (a peer's figure draws its median), each seed's own epoch, and both in env steps,
so that runs with other worker counts compare by experience collected. :func:`load_peer` refuses a bad row naming
the file, the row, the key and what is allowed.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, List, Optional

import numpy as np
import pandas as pd

from analysis.reference import _fail, _positive_int, read_rows
from analysis.stats import steps_to_threshold

ROW_KEYS = {"env", "variant", "task", "workers", "cycles", "episodes_per_cycle", "episode_steps", "epochs", "seeds",
            "epochs_to", "note"}


@dataclass(frozen=True)
class PeerRow:
    """One curve of the peer: its env and variant, its schedule and the epochs at which it reaches each threshold."""

    env: str
    variant: Dict[str, object]
    workers: int
    epochs: int  # how long the peer trained: a threshold it never reached, it did not reach within these
    epochs_to: Dict[float, Optional[int]]  # threshold -> epochs trained (from 1), None: not within `epochs`
    cycles: int = 50
    episodes_per_cycle: int = 2
    episode_steps: int = 50
    seeds: Optional[int] = None
    task: Optional[str] = None
    note: Optional[str] = None

    def env_steps(self, epochs: int) -> int:
        """The env steps of the peer's first ``epochs`` epochs, all workers together."""
        return epochs * self.cycles * self.episodes_per_cycle * self.episode_steps * self.workers

    def matches(self, config: Dict[str, object]) -> bool:
        return str(config.get("env")) == self.env and all(
            str(config.get(key)) == str(value) for key, value in self.variant.items())


@dataclass(frozen=True)
class Peer:
    source: str
    rows: List[PeerRow] = field(default_factory=list)
    path: Optional[Path] = None


def load_peer(path: Path) -> Peer:
    """The peer file at ``path``, every row checked (:class:`ReferenceError` for the first bad one)."""
    path = Path(path)
    source, rows = read_rows(path, "peer", "the peer, its figure, how it was read", ROW_KEYS,
                             "env, variant, workers, epochs, epochs_to")
    parsed = []
    for where, row in rows:
        for key in ("workers", "epochs"):
            if not _positive_int(row.get(key)):
                _fail(path, where, key, row.get(key), "an integer >= 1 (the peer's schedule)")
        for key in ("cycles", "episodes_per_cycle", "episode_steps", "seeds"):
            if row.get(key) is not None and not _positive_int(row[key]):
                _fail(path, where, key, row[key], "an integer >= 1, or left out")
        reached = row.get("epochs_to")
        if not isinstance(reached, dict) or not reached:
            _fail(path, where, "epochs_to", reached, "a mapping of thresholds in (0, 1] to epochs trained "
                  "(from 1), null where the peer never reached it")
        epochs_to = {}
        for threshold, epochs in reached.items():
            if isinstance(threshold, bool) or not isinstance(threshold, (int, float)) or not 0 < threshold <= 1:
                _fail(path, where, "epochs_to", threshold, "thresholds in (0, 1] (a success rate: 50% is 0.5)")
            if epochs is not None and (not _positive_int(epochs) or epochs > row["epochs"]):
                _fail(path, where, f"epochs_to.{threshold}", epochs,
                      f"an integer from 1 to the peer's epochs ({row['epochs']}), or null for never")
            epochs_to[float(threshold)] = epochs
        defaults = {key: row.get(key) or PeerRow.__dataclass_fields__[key].default
                    for key in ("cycles", "episodes_per_cycle", "episode_steps")}
        parsed.append(PeerRow(env=row["env"], variant=dict(row["variant"]), workers=row["workers"],
                              epochs=row["epochs"], epochs_to=epochs_to, seeds=row.get("seeds"),
                              task=row.get("task"), note=row.get("note"), **defaults))
    return Peer(source=source, rows=parsed, path=path)


def _epochs_to(curve: pd.DataFrame, threshold: float) -> Optional[int]:
    """Epochs trained (from 1) until ``curve`` (epoch, success_rate) first reaches ``threshold``; None: never."""
    epoch = steps_to_threshold(curve.epoch, curve.success_rate, threshold)
    return None if epoch is None else int(epoch) + 1


def peer_table(table: pd.DataFrame, configs: Dict[str, dict], peer: Peer) -> pd.DataFrame:
    """herlab beside the peer: one row per peer row and threshold. ``table``: the report's long table of completed
    runs (folder, epoch, env_steps, success_rate); ``configs``: each run folder's flat config. Columns: env,
    variant, threshold, peer_epochs, peer_env_steps, peer_trained (its epochs), runs (herlab's seeds of the cell),
    epochs and env_steps (of herlab's median curve over seeds; NaN where it never reaches the threshold),
    trained_epochs and trained_env_steps (the most any of herlab's runs had), seed_low and seed_high (the fewest
    and most epochs a seed took, over the seeds that reached it), reached (how many seeds did) and steps_ratio
    (herlab's env steps over the peer's). Rows of an env none of ``table``'s runs trained on are left out."""
    rows = []
    envs = {str(configs[f].get("env")) for f in dict.fromkeys(table.folder)}
    for ref in peer.rows:
        if ref.env not in envs:  # a task the report does not show; its variant missing is shown as no runs
            continue
        folders = [f for f in dict.fromkeys(table.folder) if ref.matches(configs[f])]
        runs = table[table.folder.isin(folders)]
        median = (runs.groupby("epoch", as_index=False).agg(success_rate=("success_rate", "median"),
                                                              env_steps=("env_steps", "median"))
                  if folders else pd.DataFrame(columns=["epoch", "success_rate", "env_steps"]))
        steps_per_epoch = (float(median.env_steps.iloc[0]) / (int(median.epoch.iloc[0]) + 1)
                           if len(median) else np.nan)
        for threshold, peer_epochs in ref.epochs_to.items():
            epochs = _epochs_to(median, threshold) if len(median) else None
            per_seed = [e for e in (_epochs_to(runs[runs.folder == f], threshold) for f in folders) if e is not None]
            env_steps = np.nan if epochs is None else epochs * steps_per_epoch
            peer_steps = None if peer_epochs is None else ref.env_steps(peer_epochs)
            rows.append({
                "env": ref.env, "variant": ", ".join(f"{k}={v}" for k, v in ref.variant.items()),
                "threshold": threshold, "peer_epochs": peer_epochs, "peer_env_steps": peer_steps,
                "peer_trained": ref.epochs, "peer_workers": ref.workers, "runs": len(folders),
                "epochs": np.nan if epochs is None else epochs, "env_steps": env_steps,
                "trained_epochs": int(runs.epoch.max()) + 1 if folders else np.nan,
                "trained_env_steps": float(runs.env_steps.max()) if folders else np.nan,
                "workers": max(int(configs[f].get("budget.workers") or 1) for f in folders) if folders else np.nan,
                "seed_low": min(per_seed) if per_seed else np.nan,
                "seed_high": max(per_seed) if per_seed else np.nan, "reached": len(per_seed),
                "steps_ratio": (env_steps / peer_steps if peer_steps and not np.isnan(env_steps) else np.nan)})
    return pd.DataFrame(rows)


def _at(epochs, steps) -> str:
    return f"{int(epochs)} ({int(steps):,} env steps)"


def _workers(n) -> str:
    return f"{int(n)} worker{'' if int(n) == 1 else 's'}"


def peer_display(frame: pd.DataFrame, env_names, variant_names) -> pd.DataFrame:
    """:func:`peer_table` as a report prints it: a row per env, variant and threshold."""
    rows = []
    for row in frame.itertuples():
        if row.peer_epochs is None or pd.isna(row.peer_epochs):
            peer = f"not within its {row.peer_trained} epochs"
        else:
            peer = _at(row.peer_epochs, row.peer_env_steps)
        if row.runs == 0:
            ours = seeds = "— (no runs)"
        elif pd.isna(row.epochs):
            ours = f"not within {int(row.trained_epochs)} ({int(row.trained_env_steps):,} env steps)"
        else:
            ours = _at(row.epochs, row.env_steps)
        if row.runs:
            spread = (f"{int(row.seed_low)}–{int(row.seed_high)}" if row.reached and row.seed_low != row.seed_high
                      else f"{int(row.seed_low)}" if row.reached else "—")
            seeds = f"{spread} ({row.reached} of {row.runs} reached it)"
        rows.append({
            "env": env_names.get(row.env, row.env), "variant": variant_names.get(row.variant, row.variant),
            "success": f"{row.threshold:g}",
            f"peer: epoch (env steps)": f"{peer}, {_workers(row.peer_workers)}",
            "herlab: median curve's epoch (env steps)": (f"{ours}, {_workers(row.workers)}" if row.runs else ours),
            "herlab's seeds: epochs": seeds,
            "env steps, herlab / peer": "—" if pd.isna(row.steps_ratio) else f"{row.steps_ratio:.2f}"})
    return pd.DataFrame(rows)
