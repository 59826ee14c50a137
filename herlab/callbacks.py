"""Hydra callbacks: a sweep is checked whole before its first run starts, and summarized when its last one ends.

``SweepSummary.on_multirun_start`` expands the sweep into its jobs as Hydra's basic sweeper will, composes and
validates each job's config, and refuses the whole sweep (exit 2, one line per bad job) when one is invalid, so a
typo in the last value of a list does not surface hours into a sweep, after the other runs were written.
``SweepSummary.on_multirun_end`` lists the runs that did not complete and makes the sweep exit 1.
"""

from __future__ import annotations

import copy
import dataclasses
import json
import os
import socket
import sys
from collections import Counter
from pathlib import Path
from typing import Any, Dict, List, Optional

from hydra._internal.core_plugins.basic_sweeper import BasicSweeper
from hydra.core.global_hydra import GlobalHydra
from hydra.core.override_parser.overrides_parser import OverridesParser
from hydra.core.override_parser.types import Override
from hydra.errors import HydraException
from hydra.experimental.callback import Callback
from omegaconf import DictConfig, OmegaConf, open_dict, read_write
from omegaconf.errors import OmegaConfBaseException

from herlab.config import Config, ConfigError, to_config
from herlab.run_folder import config_hash, lock_holder
from herlab.search import is_search, prepare_storage, search_bound_jobs
from herlab.validation import validate

BASIC_SWEEPER = "hydra._internal.core_plugins.basic_sweeper.BasicSweeper"
# Runs of a sweep that herlab refused without marking them failed (their folder holds another config's run, or is
# in use): one JSON object a line, appended by each job, read by the summary. Each sweep keeps its notes in a file
# of its own (refused-TOKEN.jsonl, the token passed to its jobs in HERLAB_SWEEP_TOKEN), so that two sweeps on one
# folder neither delete nor read each other's notes; a job started without a sweep's token writes refused.jsonl.
REFUSED = "refused.jsonl"
SWEEP_TOKEN = "HERLAB_SWEEP_TOKEN"


def refusal_notes(sweep_dir: Path) -> Path:
    """The file in which this process's sweep collects its refusal notes."""
    token = os.environ.get(SWEEP_TOKEN)
    return sweep_dir / (f"refused-{token}.jsonl" if token else REFUSED)


def sweep_jobs(config: DictConfig) -> Optional[List[List[str]]]:
    """The override lists of the jobs the sweep of ``config`` (the multirun's config) will launch, in order, or None
    when its sweeper is not Hydra's basic one (whose expansion herlab does not know).

    The basic sweeper parses ``hydra.sweeper.params`` (what a ``+sweep=NAME`` preset sets) followed by the command
    line's task overrides, so a command-line value replaces the preset's, and takes the product of the lists."""
    if config.hydra.sweeper.get("_target_") != BASIC_SWEEPER:
        return None
    (jobs,) = BasicSweeper.split_arguments(sweeper_overrides(config), max_batch_size=None)
    return jobs


def sweeper_overrides(config: DictConfig) -> List[Override]:
    """The overrides a sweeper reads (the basic one and optuna's alike): ``hydra.sweeper.params``, then the command
    line's task overrides, parsed."""
    params = config.hydra.sweeper.get("params") or {}
    arguments = [f"{key}={value}" for key, value in params.items()]
    arguments += list(OmegaConf.to_container(config.hydra.overrides.task, resolve=False))
    parser = OverridesParser.create(config_loader=GlobalHydra.instance().config_loader())
    return parser.parse_overrides(arguments)


def job_config(config: DictConfig, overrides: List[str]) -> Config:
    """The validated config of the job of ``overrides``, composed the way the sweeper composes it
    (``load_sweep_config``); raises what composition, the schema or :func:`herlab.validation.validate` raise."""
    job_cfg = GlobalHydra.instance().config_loader().load_sweep_config(config, list(overrides))
    # what the job function receives: its config without Hydra's node
    task_cfg = copy.deepcopy(job_cfg)
    with read_write(task_cfg), open_dict(task_cfg):
        del task_cfg["hydra"]
    typed = to_config(task_cfg)
    validate(typed)
    return typed


def check_job(config: DictConfig, overrides: List[str]) -> Optional[str]:
    """Why the job of ``overrides`` would be refused, or None when it is valid (:func:`job_config`)."""
    try:
        job_config(config, overrides)
    except JOB_ERRORS as err:
        return first_line(err)
    return None


JOB_ERRORS = (ConfigError, HydraException, OmegaConfBaseException)


def first_line(err: BaseException) -> str:
    lines = str(err).strip().splitlines()
    return lines[0] if lines else type(err).__name__


def repeated_jobs(configs: Dict[int, Config]) -> List[List[int]]:
    """Groups of two or more jobs (by index) whose configs are the same in every value: one run twice. Jobs that
    differ only in keys that do not change results (``torch_threads=1,2``) are not refused: a sweep may time them
    in folders of their own, and in one folder the second is skipped as completed, saying so."""
    by_config: Dict[str, List[int]] = {}
    for index, typed in configs.items():
        by_config.setdefault(json.dumps(dataclasses.asdict(typed), sort_keys=True, default=str), []).append(index)
    return [group for group in by_config.values() if len(group) > 1]


def record_refusal(sweep_dir: Path, run_dir: Path, err: BaseException) -> None:
    """Note that the sweep's run in ``run_dir`` was refused, for :meth:`SweepSummary.on_multirun_end`."""
    sweep_dir.mkdir(parents=True, exist_ok=True)
    line = json.dumps({"folder": str(run_dir), "type": type(err).__name__, "message": str(err)})
    with open(refusal_notes(sweep_dir), "a") as f:  # one short append per job: lines of parallel jobs do not mix
        f.write(line + "\n")


def unwritable(folder: Path) -> Optional[str]:
    """Why ``folder`` cannot be created and written (a read-only file system, a file where a folder must go, no
    permission), or None when it can. Creates nothing: it asks of the nearest part of the path that exists."""
    existing = folder
    while not existing.exists() and existing != existing.parent:
        existing = existing.parent
    if not existing.is_dir():
        return f"{existing} is not a folder"
    if not os.access(existing, os.W_OK | os.X_OK):
        return f"{existing} is not writable"
    return None


def require_writable(folder: Path, key: str) -> None:
    """Stop before Hydra writes anything (its job log would fail with a traceback) when the run or sweep folder
    cannot be written: one line, exit 1, nothing created."""
    why = unwritable(folder)
    if why is not None:
        print(f"herlab: cannot write {folder}: {why}; give the run another folder ({key}=PATH)", file=sys.stderr)
        sys.exit(1)


class SweepSummary(Callback):
    """Check every job of a multirun before any starts; after it, count the runs of the sweep folder by status and
    print each one that did not complete.

    Exits with status 2 before the sweep when a job's config is invalid, and with status 1 after it when a run
    failed, was refused or did not finish, so scripts and CI notice. A run of the folder that another process is
    training now (another lane's, whose ``run.lock`` is held) is listed but not counted against the sweep.
    """

    def on_run_start(self, config: DictConfig, **kwargs: Any) -> None:
        require_writable(Path(config.hydra.run.dir), "hydra.run.dir")

    def on_multirun_start(self, config: DictConfig, **kwargs: Any) -> None:
        require_writable(Path(config.hydra.sweep.dir), "hydra.sweep.dir")
        # This sweep's refusal notes go to a file of its own: a concurrent sweep's are not its own. The token is the
        # sweep process's (host and pid), the same for every sweep of one process, whose job workers (joblib's
        # reused ones among them) keep the environment they started with; a note left by a process that died is
        # not this one's either.
        os.environ[SWEEP_TOKEN] = f"{socket.gethostname()}-{os.getpid()}"
        refusal_notes(Path(config.hydra.sweep.dir)).unlink(missing_ok=True)
        prepare_storage(config)
        jobs = sweep_jobs(config)
        search = jobs is None
        if search:
            # an optuna search: its trials are only known as it runs, so the bounds of its search space are checked
            if not is_search(config):
                return  # another sweeper: each job is validated as it starts
            jobs = search_bound_jobs(sweeper_overrides(config))
        bad: Dict[int, str] = {}
        configs: Dict[int, Config] = {}
        for index, overrides in enumerate(jobs):
            try:
                configs[index] = job_config(config, overrides)
            except JOB_ERRORS as err:
                bad[index] = first_line(err)
        swept = [i for i in range(len(jobs[0])) if len({job[i] for job in jobs}) > 1] if jobs else []

        def label(index: int) -> str:  # a job named by the values it sweeps (all its overrides in a sweep of one)
            return " ".join(jobs[index][i] for i in swept) if swept else " ".join(jobs[index])

        if bad:
            what = "bound values of the search space give" if search else "jobs have"
            print(f"herlab: sweep refused, no run started: {len(bad)} of {len(jobs)} {what} an invalid config; "
                  "fix or remove these values and rerun:", file=sys.stderr)
            for index, why in bad.items():
                print(f"herlab:   job {index} ({label(index)}): {why}", file=sys.stderr)
            sys.exit(2)
        repeated = [] if search else repeated_jobs(configs)
        if repeated:
            print(f"herlab: sweep refused, no run started: {sum(len(g) for g in repeated)} of {len(jobs)} jobs "
                  "repeat another job's run (the same config in every value: one run); remove the repeated "
                  "values and rerun:", file=sys.stderr)
            for group in repeated:
                names = ", ".join(f"job {i} ({label(i)})" for i in group)
                print(f"herlab:   {names}: config hash {config_hash(configs[group[0]])}", file=sys.stderr)
            sys.exit(2)

    def on_multirun_end(self, config: DictConfig, **kwargs: Any) -> None:
        sweep_dir = Path(config.hydra.sweep.dir)
        statuses = {}
        for info_path in sorted(sweep_dir.rglob("run.json")):
            try:
                statuses[info_path.parent] = json.loads(info_path.read_text())
            except ValueError:  # only a damaged file: run.json is written whole and renamed
                statuses[info_path.parent] = {"status": "unreadable run.json"}
        counts = Counter(info.get("status") for info in statuses.values())
        print(f"sweep {sweep_dir}: {len(statuses)} runs, " + ", ".join(f"{n} {s}" for s, n in sorted(counts.items())))
        # A run another process is training now (another lane or sweep on the same folder) is not this sweep's to
        # judge: it is listed, and only this sweep's own faults make it exit 1.
        elsewhere = {folder: holder for folder, info in statuses.items()
                     if info.get("status") == "running" and (holder := lock_holder(folder)) is not None}
        for folder, holder in elsewhere.items():
            print(f"  running in another process ({holder}): {folder}")
        if elsewhere:
            print("  those runs are the other process's; once it ends, the same command skips what it completed and "
                  "continues what it left from its checkpoint")
        bad = {folder: info for folder, info in statuses.items()
               if info.get("status") != "completed" and folder not in elsewhere}
        for folder, info in bad.items():
            error = info.get("error") or {}
            why = f"{error.get('type')}: {error.get('message')}" if error else info.get("status")
            print(f"  {info.get('status')}: {folder}: {why}", file=sys.stderr)
        notes = refusal_notes(sweep_dir)
        refused = []
        if notes.exists():
            refused = [json.loads(line) for line in notes.read_text().splitlines() if line.strip()]
            notes.unlink()  # read once, here: what it says is printed below
        # A run refused because another process was training it (two sweeps of one grid on one folder) is that
        # process's: listed, not this sweep's fault, once that process completed it or still trains it.
        elsewhere_done = [note for note in refused if note["type"] == "RunFolderBusy"
                          and statuses.get(Path(note["folder"]), {}).get("status") in ("completed", "running")]
        for note in elsewhere_done:
            print(f"  trained by another process: {note['folder']}")
        refused = [note for note in refused if note not in elsewhere_done]
        for note in refused:
            if Path(note["folder"]) not in bad:  # a run marked failed is listed above already
                print(f"  refused: {note['folder']}: {note['type']}: {note['message']}", file=sys.stderr)
        if bad or refused:
            if any(info.get("status") == "failed" for info in bad.values()):
                print("  the same command with restart=failed trains the failed runs again from scratch, and only "
                      "them", file=sys.stderr)
            sys.exit(1)
