"""What a run writes in its folder: ``metrics.csv`` (one row per epoch, flushed when the epoch ends), ``run.json``
(status, final success rate, package versions, error), ``config.yaml`` (herlab's copy of the run's resolved config)
and ``run.lock`` (held by the process that trains the run). Hydra writes its own ``.hydra/`` beside them; Hydra
writes it before herlab runs, also for a rerun herlab then refuses, so herlab's ``config.yaml`` is the one that says
which config the folder's results belong to.

Every fault herlab knows how to explain is a :class:`RunFolderError`, whose message is one line naming the file,
what is wrong and what to type. ``restart=true`` discards what the folder holds and trains the run from scratch.
"""

from __future__ import annotations

import contextlib
import csv
import dataclasses
import fcntl
import hashlib
import json
import logging
import os
import platform
import socket
import subprocess
import traceback
from datetime import datetime, timezone
from importlib import metadata
from pathlib import Path
from typing import Iterator, Optional

from omegaconf import OmegaConf

from herlab.config import ADDED_KEYS, NON_RESULT_KEYS

log = logging.getLogger("herlab")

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
VERSIONED_PACKAGES = ("herlab", "torch", "numpy", "stable-baselines3", "gymnasium", "gymnasium-robotics", "mujoco",
                      "hydra-core")
# What a segment of a run (its start, each resume) ran on: a run repeats digit for digit only where all of these
# and the versions are the same.
SEGMENT_KEYS = ("cpu", "cpu_capability", "torch_threads", "device", "matmuls")
CONFIG_COPY = "config.yaml"
LOCK = "run.lock"
# What an unfinished run that cannot continue is told to type: such a run is marked failed (or its run.json is
# unreadable), which restart=failed discards; in a sweep it retrains just those runs, where restart=true would
# retrain every run of the sweep.
RESTART_HINT = "rerun with restart=failed to train this run from scratch (in a sweep: only its failed runs)"
# ... and a completed run whose extension cannot continue, which stays completed (restart=failed keeps it).
COMPLETED_HINT = ("the run stays completed with the epochs it has; to train it from scratch, rerun it alone (its own "
                  "overrides) with restart=true")


class RunFolderError(RuntimeError):
    """A known fault of a run folder; the message is one line: which file, what is wrong, what to type."""


class RunFolderMismatch(RunFolderError):
    """The folder already holds a run of another config (or of the same one, but refused: fewer epochs, or more
    epochs without a checkpoint to continue from). The folder is left as it is."""


class RunFolderBusy(RunFolderError):
    """Another process holds the folder's lock: it is training this run now. The folder is left as it is."""


class RunFolderCorrupt(RunFolderError):
    """What the folder holds cannot be continued (a damaged checkpoint, one of another config, metrics rows lost);
    an unfinished run is marked failed with this reason."""


def _digest(values: dict) -> str:
    text = json.dumps(values, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _result_values(cfg) -> dict:
    """The config's values that can change a run's results: all but :data:`NON_RESULT_KEYS`, and the
    :data:`ADDED_KEYS` that are at the value that behaves as before they existed."""
    values = {k: v for k, v in dataclasses.asdict(cfg).items() if k not in NON_RESULT_KEYS}
    for (group, key), neutral in ADDED_KEYS.items():
        node = values.get(group)
        if isinstance(node, dict) and key in node and node[key] == neutral:
            values[group] = {k: v for k, v in node.items() if k != key}
    return values


def config_hash(cfg) -> str:
    """A digest of everything in the config that can change a run's results."""
    return _digest(_result_values(cfg))


# Budget keys that say how long a run trains and how its end is tested, not how it trains: runs that differ only in
# them are one run, stopped earlier or later (budget.final_test_episodes runs after the last epoch, on the policy
# the checkpoint holds).
NON_IDENTITY_BUDGET_KEYS = ("epochs", "final_test_episodes")


def identity_hash(cfg) -> str:
    """:func:`config_hash` without :data:`NON_IDENTITY_BUDGET_KEYS`: two configs with the same identity are the
    same run trained for more or fewer epochs (or its final policy tested by another number of episodes), so a
    finished run can be continued, or given its final test, in its own folder. A run with no final test hashes as
    it did before the final test was left out of the identity (its key is left out at 0 anyway, ADDED_KEYS)."""
    values = _result_values(cfg)
    values["budget"] = {k: v for k, v in values["budget"].items() if k not in NON_IDENTITY_BUDGET_KEYS}
    return _digest(values)


def package_versions() -> dict:
    versions = {}
    for name in VERSIONED_PACKAGES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = None
    return versions


def cpu_model() -> str:
    """The CPU's model name with its family and model numbers as Linux reports them (``/proc/cpuinfo``; a virtual
    machine may name only the vendor, e.g. "AMD EPYC (family 25, model 1)"), else what Python's platform module
    says."""
    fields = {}
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                key, _, value = line.partition(":")
                key = key.strip()
                if key in ("model name", "cpu family", "model") and key not in fields:
                    fields[key] = value.strip()
                if not line.strip() and fields:
                    break  # the first processor's block is enough
    except OSError:
        pass
    if "model name" not in fields:
        return platform.processor() or platform.machine()
    numbers = f" (family {fields.get('cpu family')}, model {fields.get('model')})" if "model" in fields else ""
    return fields["model name"] + numbers


def segment(cfg) -> dict:
    """What this session of a run trains on: the CPU, torch's CPU capability (the kernels it picks), the torch
    threads, the device and whose matmuls the train step runs (``onednn``: herlab's oneDNN layers on a CPU;
    ``torch``: torch's own), which decide the last digits of a run."""
    import torch  # here, not at the top: analysis reads run folders without torch

    from herlab.precision import ONEDNN

    matmuls = "onednn" if ONEDNN and str(cfg.device).startswith("cpu") else "torch"
    return {"cpu": cpu_model(), "cpu_capability": torch.backends.cpu.get_cpu_capability(),
            "torch_threads": cfg.torch_threads, "device": cfg.device, "matmuls": matmuls}


def _now() -> str:
    return datetime.now(timezone.utc).isoformat(timespec="seconds")


def one_line(err: BaseException, limit: int = 160) -> str:
    """An exception as ``Type: first sentence of its message``, for one-line error messages (torch explains a
    damaged file in a paragraph)."""
    lines = str(err).strip().splitlines()
    if not lines:
        return type(err).__name__
    text = lines[0].split(". ")[0]
    return f"{type(err).__name__}: {text[:limit]}"


class RunFolder:
    """The files of one run in ``path`` (usually Hydra's output folder)."""

    def __init__(self, path: Path) -> None:
        self.path = Path(path)
        self.metrics_path = self.path / "metrics.csv"
        self.info_path = self.path / "run.json"
        self.config_path = self.path / CONFIG_COPY
        self.lock_path = self.path / LOCK
        self.info: dict = {}

    @contextlib.contextmanager
    def locked(self) -> Iterator[None]:
        """Hold the folder's lock for the block: a second process started on the same folder is refused at once
        (:class:`RunFolderBusy`) instead of writing the same files. ``flock`` locks are released by the kernel when
        the holder exits, however it exits, so a killed run leaves no stale lock (the file itself stays; removing
        it would let a third process lock a new file while the second still holds the old one). Not reliable on
        network file systems that do not support ``flock``."""
        self.path.mkdir(parents=True, exist_ok=True)
        fd = os.open(self.lock_path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = _read_holder(fd)
            os.close(fd)
            raise RunFolderBusy(
                f"{self.path} is in use by {holder} (lock {self.lock_path}): wait for that run to end, or give "
                "this one another folder (hydra.run.dir=... or hydra.sweep.dir=...)"
            ) from None
        try:
            # Who holds it, for the message of a process that is refused.
            os.ftruncate(fd, 0)
            os.write(fd, f"herlab pid {os.getpid()} on {socket.gethostname()}\n".encode())
            yield
        finally:
            os.close(fd)  # releases the lock

    def failed(self) -> bool:
        """Whether the run here failed, as ``restart=failed`` asks: marked failed, or a run.json that cannot be read
        (no run is known to have completed here)."""
        try:
            return (read_info(self.path) or {}).get("status") == "failed"
        except ValueError:  # json.JSONDecodeError
            return True

    def read_info(self) -> Optional[dict]:
        try:
            return read_info(self.path)
        except ValueError as err:  # json.JSONDecodeError
            raise RunFolderCorrupt(f"{self.info_path} is not valid JSON ({one_line(err)}); {RESTART_HINT}") from None

    def discard(self) -> None:
        """``restart=true``: remove what an earlier run left here (Hydra's ``.hydra/`` is the new run's already)."""
        for name in ("metrics.csv", "metrics.csv.tmp", "run.json", "run.json.tmp", CONFIG_COPY, CONFIG_COPY + ".tmp",
                     "checkpoint.pt", "checkpoint.tmp"):
            (self.path / name).unlink(missing_ok=True)

    def write_config(self, config) -> None:
        """herlab's copy of the run's config: a DictConfig (what the Hydra job received) or a typed Config, saved
        resolved in the shape of Hydra's ``.hydra/config.yaml``. Written when the run starts, resumes or is
        extended, never when it is refused, so it always names the config of the results beside it."""
        node = config if OmegaConf.is_config(config) else OmegaConf.structured(config)
        tmp = self.config_path.with_suffix(".yaml.tmp")
        OmegaConf.save(node, tmp, resolve=True)
        os.replace(tmp, self.config_path)

    def read_config(self) -> Optional[dict]:
        """herlab's copy of the config of the run in this folder, if it wrote one."""
        if not self.config_path.exists():
            return None
        return OmegaConf.to_container(OmegaConf.load(self.config_path))

    def complete_rows(self) -> Optional[int]:
        """Metrics rows ending in a newline (a torn last line is not counted); None without a metrics.csv."""
        if not self.metrics_path.exists():
            return None
        with open(self.metrics_path, newline="") as f:
            lines = f.read().splitlines(keepends=True)
        return max(0, sum(1 for line in lines if line.endswith("\n")) - 1)

    def check_rows(self, rows: int) -> None:
        """Refuse to continue a checkpoint of ``rows`` epochs unless metrics.csv holds at least those rows."""
        have = self.complete_rows()
        if have is None:
            raise RunFolderCorrupt(
                f"{self.metrics_path} is missing, so the metrics of the {rows} epochs in checkpoint.pt are lost; "
                f"{RESTART_HINT}"
            )
        if have < rows:
            raise RunFolderCorrupt(
                f"{self.metrics_path} has {have} complete rows, fewer than the {rows} epochs in checkpoint.pt, so "
                f"metrics rows are lost; {RESTART_HINT}"
            )

    def start(self, cfg, digest: str, identity: str) -> None:
        """A new run: a metrics.csv with only its header, run.json ``running``."""
        self.path.mkdir(parents=True, exist_ok=True)
        with open(self.metrics_path, "w", newline="") as f:
            csv.writer(f).writerow(METRICS_COLUMNS)
        self.info = {
            "status": "running",
            "final_success_rate": None,
            "epochs": cfg.budget.epochs,
            "epochs_completed": 0,
            "seed": cfg.seed,
            "precision": cfg.algo.precision,
            **segment(cfg),
            "commit": git_commit(),
            "config_hash": digest,
            "identity_hash": identity,
            "started": _now(),
            "finished": None,
            "resumed": [],
            "extended": [],
            "versions": package_versions(),
            "error": None,
        }
        self._write_info()

    def resume(self, cfg, digest: str, identity: str, rows: int) -> None:
        """Continue a run from a checkpoint after ``rows`` epochs: metrics.csv is cut back to exactly those rows,
        which drops a row written after the checkpoint and any half-written line. When ``budget.epochs`` differs
        from the run's, the run is extended (or, unfinished, given fewer epochs): run.json records it."""
        self.check_rows(rows)
        with open(self.metrics_path, newline="") as f:
            lines = f.read().splitlines(keepends=True)
        tmp = self.metrics_path.with_suffix(".csv.tmp")
        tmp.write_text("".join(lines[: rows + 1]))
        os.replace(tmp, self.metrics_path)
        self.info = read_info(self.path) or {}
        planned = self.info.get("epochs")
        if planned is not None and planned != cfg.budget.epochs:
            self.info.setdefault("extended", []).append(
                {"at": _now(), "from_epochs": planned, "to_epochs": cfg.budget.epochs, "epochs_completed": rows}
            )
        self.info.update(status="running", epochs=cfg.budget.epochs, epochs_completed=rows, config_hash=digest,
                         identity_hash=identity, error=None, finished=None, final_success_rate=None)
        # A resumed run may continue on another CPU, with other threads or another device than it started with:
        # each resume records its own, so run.json never claims the first segment's for the whole run. Each of
        # them changes the floating-point rounding of the gradient steps (2 threads split a product's sums
        # differently from 1, AVX-512 kernels from AVX2 ones), so the run goes on as a sample of the same config
        # but no longer digit for digit as an uninterrupted run.
        now = segment(cfg)
        previous = (self.info.get("resumed") or [self.info])[-1]
        changed = [f"{key} {previous.get(key)} -> {now[key]}" for key in SEGMENT_KEYS
                   if key in previous and previous[key] != now[key]]
        if changed:
            log.warning("%s continues with %s: the same config, but its numbers from epoch %d on differ from an "
                        "uninterrupted run's in their rounding (continue it where it ran to repeat it exactly)",
                        self.path, ", ".join(changed), rows)
        self.info.setdefault("resumed", []).append({"at": _now(), "epochs_completed": rows, **now,
                                                    "commit": git_commit()})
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

    def complete(self, final_success_rate: float, epochs: int, final_test: Optional[dict] = None) -> None:
        """Mark the run completed; ``final_test`` is the final policy's test (episodes, success_rate), if it ran."""
        self.info.update(status="completed", final_success_rate=final_success_rate, finished=_now())
        if final_test is not None:
            self.info["final_test"] = final_test
        self._write_info()

    def fail(self, err: BaseException) -> None:
        """Mark the run failed with ``err``; also before the run started here (a fault found in what an earlier
        session left), when this object has not read run.json yet."""
        if not self.info:
            self.info = read_info(self.path) or {}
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


def _read_holder(fd: int) -> str:
    """The holder a run.lock names (what :meth:`RunFolder.locked` writes into it)."""
    return os.read(fd, 200).decode(errors="replace").strip() or "another process"


def git_commit() -> Optional[str]:
    """The commit of herlab's own checkout (an editable install), with ``+dirty`` when its tracked files differ;
    None where herlab is not a git checkout."""
    here = Path(__file__).resolve().parent.parent
    try:
        commit = subprocess.run(["git", "-C", str(here), "rev-parse", "HEAD"], capture_output=True, text=True,
                                timeout=10, check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(here), "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, timeout=10, check=True).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return None
    return commit + ("+dirty" if dirty else "")


def lock_holder(path: Path) -> Optional[str]:
    """Who holds the run.lock of the run folder ``path`` now (``"herlab pid N on HOST"``), or None when no live
    process does: a run whose ``run.json`` says ``running`` is training elsewhere if this names a holder, and was
    cut short if not. It takes a shared lock for an instant to find out, so a run starting on the folder in that
    instant is refused as busy (exit 1, its folder untouched)."""
    try:
        fd = os.open(Path(path) / LOCK, os.O_RDONLY)
    except FileNotFoundError:
        return None
    try:
        fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
    except BlockingIOError:
        return _read_holder(fd)
    finally:
        os.close(fd)  # releases the shared lock when it was taken
    return None


def read_info(path: Path) -> Optional[dict]:
    info = Path(path) / "run.json"
    return json.loads(info.read_text()) if info.exists() else None


def config_differences(old: dict, new: dict, limit: int = 3) -> str:
    """The result keys whose values differ between two nested configs, as ``key: old -> new``, for the message
    that refuses a rerun of another config in a folder."""

    def flat(node, prefix=""):
        out = {}
        for key, value in (node or {}).items():
            if isinstance(value, dict):
                out.update(flat(value, f"{prefix}{key}."))
            else:
                out[f"{prefix}{key}"] = value
        return out

    before, after = flat(old), flat(new)
    keys = [k for k in sorted(set(before) | set(after)) if k not in NON_RESULT_KEYS and before.get(k) != after.get(k)]
    parts = [f"{k}: {before.get(k)!r} -> {after.get(k)!r}" for k in keys[:limit]]
    if len(keys) > limit:
        parts.append(f"and {len(keys) - limit} more")
    return ", ".join(parts)
