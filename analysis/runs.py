"""Finding run folders and reading what they wrote: ``metrics.csv``, ``config.yaml`` and ``run.json``.

A run's config is herlab's own copy, ``config.yaml`` in the run folder, written when the run starts. Hydra's
``.hydra/config.yaml`` is read only when that copy is absent (runs from before herlab wrote one): Hydra rewrites it
for every command started on the folder, also for a rerun of another config that herlab then refuses.

The analysis reads only these files; it never imports the trainer. A folder whose files are damaged (cut off,
not JSON or YAML, non-numeric cells, unreadable) is never an error of the analysis: the run is left out with a
one-line reason (status ``damaged``), and every other folder is still read.

A run is counted once: folders are compared by their resolved path (a sweep given twice, a run reached through a
symlink), and of runs with the same config and seed (a copied run folder) one is kept, the others are marked
``duplicate`` with the folder they repeat.
"""

from __future__ import annotations

import io
import json
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np
import pandas as pd
import yaml

from herlab.config import NON_RESULT_KEYS

# The key of a run's matmul precision (algo.precision): arms of one comparison must share it (analysis.report).
PRECISION_KEY = "algo.precision"
# Config keys every table shows, in this order; other keys appear only when they vary.
STANDARD_KEYS = ("env", "algo", "buffer", "strategy", "k", "noise", "seed", "seeding")
# Keys that never change a result: not columns, never a variant (the list herlab's config hash leaves out).
IGNORED_KEYS = set(NON_RESULT_KEYS)
GROUP_NAME_KEYS = {"env.name": "env", "algo.name": "algo", "buffer.name": "buffer", "strategy.name": "strategy",
                   "noise.name": "noise"}
# The metrics columns the tables are computed from: a completed run must have a number in each of them, every row.
REQUIRED_COLUMNS = ("epoch", "env_steps", "success_rate")
# Statuses of a run that is not in the tables and not counted elsewhere: the report says why and exits 1.
LEFT_OUT = ("failed", "running", "incomplete", "damaged")


@dataclass
class Run:
    """One run folder as read from disk."""

    folder: Path  # resolved, so one folder reached through two paths is one run
    config: Dict[str, object]
    status: str  # completed | failed | running | incomplete | damaged | duplicate
    reason: str = ""  # why a run is not completed
    metrics: Optional[pd.DataFrame] = None
    duplicate_of: Optional[Path] = None  # for status duplicate: the folder of the run that is counted instead
    final_test: Optional[float] = None  # run.json's final_test success rate (budget.final_test_episodes > 0)


@dataclass
class RunSet:
    """The runs found under the paths given, and the folders that were reached more than once."""

    runs: List[Run] = field(default_factory=list)
    # (path as reached, resolved folder it is the same as): a folder given or linked twice, read once
    aliases: List[Tuple[Path, Path]] = field(default_factory=list)

    @property
    def included(self) -> List[Run]:
        return [r for r in self.runs if r.status == "completed"]

    @property
    def excluded(self) -> List[Run]:
        """Runs left out of the tables: failed, running, incomplete or damaged (not the duplicates, whose run is
        counted through another folder)."""
        return [r for r in self.runs if r.status in LEFT_OUT]

    @property
    def duplicates(self) -> List[Run]:
        return [r for r in self.runs if r.status == "duplicate"]


def _exists(path: Path) -> bool:
    try:
        return path.exists()
    except OSError:  # a folder we may not look into holds nothing we can read
        return False


def _is_run_folder(folder: Path) -> bool:
    """A run folder holds its ``run.json``, Hydra's ``.hydra/config.yaml``, or herlab's ``config.yaml`` beside a
    ``metrics.csv`` (alone, a ``config.yaml`` could be any config file, such as herlab's own ``conf/config.yaml``)."""
    return (_exists(folder / "run.json") or _exists(folder / ".hydra" / "config.yaml")
            or (_exists(folder / "config.yaml") and _exists(folder / "metrics.csv")))


def _subfolders(folder: Path) -> List[Path]:
    """The folders in ``folder`` (symlinks to folders included), sorted; none when it cannot be listed."""
    try:
        children = list(folder.iterdir())
    except OSError:
        return []
    out = []
    for child in children:
        try:
            if child.is_dir():
                out.append(child)
        except OSError:
            continue
    return sorted(out)


def search_run_folders(paths: Sequence[Path]) -> Tuple[List[Path], List[Tuple[Path, Path]]]:
    """Every run folder under ``paths`` (or a path itself), resolved, in the order of the paths given (sorted within
    each), and the aliases met on the way.

    Symlinked folders are followed (runs gathered into a folder by links are found), but each real folder is read
    once: a folder reached again (the same sweep given as an absolute and a relative path, a second link to a run)
    is recorded as an alias ``(path as reached, resolved folder)`` and not descended into again, which also ends
    symlink loops. A folder that cannot be listed is skipped (its runs cannot be found).
    """
    seen: set = set()
    aliases: List[Tuple[Path, Path]] = []
    runs: List[Path] = []
    for root in map(Path, paths):
        stack = [root]
        while stack:
            folder = stack.pop()
            try:
                real = folder.resolve()
            except (OSError, RuntimeError):  # RuntimeError: a symlink loop (Python 3.11)
                continue
            if real in seen:
                aliases.append((folder, real))
                continue
            seen.add(real)
            if _is_run_folder(real):
                runs.append(real)
            stack.extend(reversed(_subfolders(folder)))
    return runs, aliases


def find_run_folders(paths: Sequence[Path]) -> List[Path]:
    """Every run folder under ``paths`` (or a path itself), resolved, sorted, each once (see
    :func:`search_run_folders`)."""
    return sorted(search_run_folders(paths)[0])


class DamagedFile(ValueError):
    """A file of a run folder that cannot be read as what it should be; the message is one line naming it."""


def _one_line(err: BaseException) -> str:
    text = str(err).strip().splitlines()
    return f"{type(err).__name__}: {text[0][:160]}" if text else type(err).__name__


def read_config(folder: Path) -> dict:
    """The run's nested config: herlab's ``config.yaml``, else Hydra's ``.hydra/config.yaml``, else empty.

    herlab's copy is not replaced by Hydra's when it is damaged: Hydra's may be that of a refused rerun, so the
    results beside it would be put under the wrong config. Raises :class:`DamagedFile`.
    """
    for config in (folder / "config.yaml", folder / ".hydra" / "config.yaml"):
        if not config.exists():
            continue
        name = config.relative_to(folder)
        try:
            node = yaml.safe_load(config.read_text())
        except (OSError, UnicodeDecodeError) as err:
            raise DamagedFile(f"{name} cannot be read ({_one_line(err)})") from None
        except yaml.YAMLError as err:
            raise DamagedFile(f"{name} is not YAML ({_one_line(err)})") from None
        if node is None:
            return {}
        if not isinstance(node, dict):
            raise DamagedFile(f"{name} holds a {type(node).__name__}, not a mapping of config keys")
        return node
    return {}


def read_info(folder: Path) -> Optional[dict]:
    """``run.json`` as a dict; None without one. Raises :class:`DamagedFile` when it is cut off (not JSON), not an
    object, or unreadable."""
    path = folder / "run.json"
    if not path.exists():
        return None
    try:
        info = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError) as err:
        raise DamagedFile(f"run.json cannot be read ({_one_line(err)})") from None
    except ValueError as err:  # json.JSONDecodeError: cut off mid-write, or not JSON at all
        raise DamagedFile(f"run.json is not valid JSON, cut off mid-write? ({_one_line(err)})") from None
    if not isinstance(info, dict):
        raise DamagedFile(f"run.json holds {json.dumps(info)[:40]}, not an object with the run's status")
    return info


def read_metrics(folder: Path) -> Tuple[Optional[pd.DataFrame], List[str]]:
    """``metrics.csv`` as numbers, and what is wrong with it (empty when nothing).

    A last line without its newline is a row cut off mid-write: it is dropped (its numbers may be half-written,
    ``0.8`` read as ``0.``) and named. A cell that is not a number is named and read as NaN; an empty cell is
    allowed (herlab writes one for a loss before the first update) except in :data:`REQUIRED_COLUMNS`, named too.
    Returns ``(None, [why])`` when there is no table at all. Raises :class:`DamagedFile` when it cannot be read.
    """
    path = folder / "metrics.csv"
    if not path.exists():
        return None, ["no metrics.csv"]
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as err:
        raise DamagedFile(f"metrics.csv cannot be read ({_one_line(err)})") from None
    problems = []
    if text and not text.endswith("\n"):
        text = text[: text.rfind("\n") + 1]
        problems.append("metrics.csv: the last line is cut off (no newline at its end)")
    if not text.strip():
        return None, problems + ["metrics.csv has no header"]
    try:
        raw = pd.read_csv(io.StringIO(text), dtype=str, keep_default_na=False)
    except (pd.errors.ParserError, ValueError) as err:
        raise DamagedFile(f"metrics.csv is not a table ({_one_line(err)})") from None
    missing = [c for c in REQUIRED_COLUMNS if c not in raw.columns]
    if missing:
        problems.append(f"metrics.csv has no column {', '.join(missing)}")
    metrics = pd.DataFrame(index=raw.index)
    for column in raw.columns:
        cells = raw[column].fillna("").astype(str).str.strip()  # a short row leaves NaN: an empty cell
        values = pd.to_numeric(cells.replace("", np.nan), errors="coerce")
        # "nan" is a number to float() (herlab writes a NaN loss as nan); any other text is damage
        text_cells = (cells != "") & values.isna() & (cells.str.lower() != "nan")
        if text_cells.any():
            row = int(np.flatnonzero(text_cells.to_numpy())[0])
            problems.append(f"metrics.csv: {column} is not a number in row {row + 1} ({cells.iloc[row]!r})")
        elif column in REQUIRED_COLUMNS and not np.isfinite(values.to_numpy(float)).all():
            row = int(np.flatnonzero(~np.isfinite(values.to_numpy(float)))[0])
            problems.append(f"metrics.csv: {column} is empty, nan or infinite in row {row + 1}")
        metrics[column] = values
    return metrics, problems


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
    """One run folder: its config, status and metrics. Never raises for what the folder holds: a damaged file
    makes the run ``damaged`` with the reason (see :func:`_read_run`)."""
    folder = Path(folder).resolve()
    try:
        return _read_run(folder)
    except Exception as err:  # noqa: BLE001 -- one bad folder must cost only that folder, whatever is wrong in it
        return Run(folder, {}, "damaged", f"cannot be read: {_one_line(err)}")


def _read_run(folder: Path) -> Run:
    # Each file is read on its own, so a damaged run.json still shows the run's config in runs.csv.
    try:
        config = flatten_config(read_config(folder))
    except DamagedFile as err:
        return Run(folder, {}, "damaged", str(err))
    for key in IGNORED_KEYS:
        config.pop(key, None)
    try:
        metrics, problems = read_metrics(folder)
    except DamagedFile as err:
        return Run(folder, config, "damaged", str(err))
    try:
        info = read_info(folder)
    except DamagedFile as err:
        return Run(folder, config, "damaged", str(err), metrics)
    if info is None:
        return Run(folder, config, "incomplete", "no run.json: the run never started", metrics)
    status = info.get("status")
    if status == "failed":
        error = info.get("error") if isinstance(info.get("error"), dict) else {}
        reason = f"{error.get('type', 'error')}: {error.get('message', '')}".strip()
        return Run(folder, config, "failed", reason, metrics)
    if status == "running":
        done = info.get("epochs_completed", 0)
        return Run(folder, config, "running", f"still running or interrupted after {done} epochs", metrics)
    if status is None:
        return Run(folder, config, "damaged", "run.json has no status", metrics)
    if status != "completed":
        return Run(folder, config, "damaged", f"run.json has an unknown status {status!r}", metrics)
    if not config:
        return Run(folder, config, "damaged", "no config.yaml (nor .hydra/config.yaml): its config is unknown",
                   metrics)
    if config.get("env") is None:
        return Run(folder, config, "damaged", "its config names no env", metrics)
    if problems:
        return Run(folder, config, "damaged", "; ".join(problems), metrics)
    if metrics is None or metrics.empty:
        return Run(folder, config, "incomplete", "no metrics rows", metrics)
    planned = _integer(config.get("budget.epochs"))
    if planned is not None and len(metrics) < planned:
        return Run(folder, config, "incomplete", f"{len(metrics)} of {planned} epochs in metrics.csv", metrics)
    final_test = info.get("final_test")
    final_rate = final_test.get("success_rate") if isinstance(final_test, dict) else None
    return Run(folder, config, "completed", "", metrics, final_test=None if final_rate is None else float(final_rate))


def _integer(value) -> Optional[int]:
    try:
        return int(value)
    except (TypeError, ValueError):
        return None


def mark_duplicates(runs: Sequence[Run]) -> None:
    """Of runs with the same flattened config (seed included, :data:`IGNORED_KEYS` left out), a copied run folder
    for instance, keep one and mark the others ``duplicate``: counted twice, one run would weigh as two seeds. The
    one kept is a completed run if there is one, else the first found (``runs`` come in the order of the paths
    given, so the first path's copy is kept); runs whose config is unknown are never compared."""
    groups: Dict[str, List[Run]] = {}
    for run in runs:
        if run.config:
            groups.setdefault(json.dumps(run.config, sort_keys=True, default=str), []).append(run)
    for group in groups.values():
        if len(group) < 2:
            continue
        kept = min(group, key=lambda r: r.status != "completed")  # min keeps the first of equals
        for run in group:
            if run is kept:
                continue
            same = run.metrics is not None and kept.metrics is not None and run.metrics.equals(kept.metrics)
            own = f"{run.status}: {run.reason}" if run.reason else run.status
            run.reason = (f"same config and seed as {kept.folder} ({own}; "
                          f"{'same metrics' if same else 'its metrics differ'})")
            run.status, run.duplicate_of = "duplicate", kept.folder


def load_runs(paths: Sequence[Path]) -> RunSet:
    """Every run under ``paths``, each folder read once, duplicates marked (see :func:`mark_duplicates`)."""
    folders, aliases = search_run_folders(paths)
    runs = [read_run(folder) for folder in folders]
    mark_duplicates(runs)
    return RunSet(runs, aliases)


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
        # a precision that varies within a task is always named, even where it follows another key (a bfloat16
        # her arm beside a float32 uniform one): analysis.report refuses such a table unless asked for it
        given = ["env"] if key == PRECISION_KEY else ["env", *chosen]
        groups: Dict[tuple, set] = {}
        for run in runs:
            group = tuple(repr(run.config.get(k)) for k in given)
            groups.setdefault(group, set()).add(repr(run.config.get(key)))
        if any(len(values) > 1 for values in groups.values()):
            chosen.append(key)
    return chosen


def variant_label(config: Dict[str, object], keys: Sequence[str]) -> str:
    if not keys:
        return f"{config.get('algo')}+{config.get('buffer')}"
    return ", ".join(f"{k}={config.get(k)}" for k in keys)


_PAIR_SPLIT = re.compile(r", (?=[\w.]+=)")


def variant_pairs(variant: str) -> List[Tuple[str, str]]:
    """A :func:`variant_label` back as (key, value) pairs: "buffer=her, k=4" -> [("buffer", "her"), ("k", "4")];
    a value may hold ", " itself (``[256, 256]``). The "algo+buffer" label of runs where nothing varies has none."""
    if "=" not in variant:
        return []
    return [(key, value) for key, _, value in (part.partition("=") for part in _PAIR_SPLIT.split(variant))]


def value_sort_key(value) -> tuple:
    """Sorts config values as a reader expects: numbers by value (k=2 before k=16, also when written as text),
    then text naturally (``[64, 64]`` before ``[256, 256]``), then None."""
    if isinstance(value, str):
        try:
            value = float(value)
        except ValueError:
            parts = re.split(r"(\d+)", value)
            return (1, 0.0, tuple((int(p), "") if p.isdigit() else (-1, p) for p in parts))
    if isinstance(value, (int, float)) and not (isinstance(value, float) and math.isnan(value)):
        return (0, float(value), ())
    if value is None:
        return (3, 0.0, ())
    return (2, 0.0, ((-1, str(value)),))


def variant_sort_key(config: Dict[str, object], keys: Sequence[str]) -> tuple:
    """A variant's place in tables and figures: its values of the variant keys, in key order, each by
    :func:`value_sort_key`."""
    return tuple(value_sort_key(config.get(k)) for k in keys)


def long_table(run_set: RunSet) -> pd.DataFrame:
    """Every run's metrics, one row per run x epoch, with its config columns, variant, variant_rank (the variant's
    place in tables and figures, numbers by value: see :func:`analysis.tables.variant_order`), status and folder."""
    runs = run_set.runs
    columns = [k for k in STANDARD_KEYS] + [k for k in varying_keys(runs) if k not in STANDARD_KEYS]
    keys = variant_keys(run_set.included or runs)
    sort_keys: Dict[str, tuple] = {}
    for run in runs:
        sort_keys.setdefault(variant_label(run.config, keys), variant_sort_key(run.config, keys))
    ranked = sorted(sort_keys, key=lambda label: (sort_keys[label], label))
    rank = {label: i for i, label in enumerate(ranked)}
    frames = []
    for run in runs:
        metrics = run.metrics if run.metrics is not None else pd.DataFrame({"epoch": []})
        frame = metrics.copy()
        for key in columns:
            frame[key] = run.config.get(key)
        frame["variant"] = variant_label(run.config, keys)
        frame["variant_rank"] = rank[variant_label(run.config, keys)]
        frame["status"] = run.status
        frame["folder"] = str(run.folder)
        if any(r.final_test is not None for r in runs):  # a column only where a run tested its final policy
            frame["final_test"] = run.final_test
        frames.append(frame)
    table = pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()
    first = columns + ["variant", "variant_rank", "status", "folder"]
    return table[first + [c for c in table.columns if c not in first]] if frames else table
