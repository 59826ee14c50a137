"""``python -m herlab``: train one run, or a sweep with ``-m`` or a preset (``+sweep=NAME``).

    python -m herlab                                   # DDPG + HER (future, k=4) on FetchReach, seed 0
    python -m herlab -m buffer=uniform,her seed=0,1    # one run folder per combination
    python -m herlab +sweep=hgr budget=tiny            # a preset from sweeps/
    python -m herlab budget.epochs=100                 # rerun of a finished 50-epoch run: extends it to 100
    python -m herlab restart=true                      # discard what the run folder holds, train from scratch

A sweep is checked whole before any of its runs starts: every job's config is composed and validated, and a sweep
with an invalid job is refused (exit 2), naming each bad job. A fault of a run folder that herlab knows (another
config's run, a damaged checkpoint, a folder in use by another process, ...) is one line on stderr saying what to
type, exit 1; in a sweep the run is marked failed and the others go on.
"""

from __future__ import annotations

import logging
import os
import sys
from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from omegaconf import DictConfig

from herlab.callbacks import record_refusal
from herlab.config import Config, ConfigError, register, to_config
from herlab.run_folder import RunFolderBusy, RunFolderError
from herlab.search import objective
from herlab.validation import validate

CONF_DIR = Path(__file__).resolve().parent.parent / "conf"
if not (CONF_DIR / "config.yaml").exists():
    raise SystemExit(f"herlab: no config at {CONF_DIR}; install herlab from its repository with `pip install -e .`")
register()
log = logging.getLogger("herlab")


def available_cores() -> int:
    """The cores this process may run on (its CPU affinity, which a container or ``taskset`` can narrow)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def resolve_torch_threads(config: Config) -> None:
    """``torch_threads=null``: all cores for a run that trains alone (a single run, or the basic launcher's runs one
    after another); the cores shared out among the joblib launcher's parallel jobs; 1 under other launchers
    (submitit, ray), which may start any number of jobs on one machine at once."""
    if config.torch_threads is not None:
        return
    target = str(HydraConfig.get().launcher.get("_target_", "")).lower()
    cores = available_cores()
    if "joblib" in target:
        n_jobs = HydraConfig.get().launcher.get("n_jobs") or -1
        jobs = cores if n_jobs < 0 else n_jobs
        config.torch_threads = max(1, cores // max(1, jobs))
    elif "basic" in target or not target:
        config.torch_threads = cores
    else:
        config.torch_threads = 1


@hydra.main(version_base="1.3", config_path=str(CONF_DIR), config_name="config")
def main(cfg: DictConfig) -> float:
    try:
        config = to_config(cfg)
        validate(config)
    except ConfigError as err:
        print(f"herlab: invalid config: {err}", file=sys.stderr)
        raise SystemExit(2) from None
    from herlab.trainer import NonFiniteLossError, train

    resolve_torch_threads(config)
    from herlab.algo import resolve_device

    config.device = str(resolve_device(config.device))  # run.json says where the run trained
    hydra_cfg = HydraConfig.get()
    run_dir = Path(hydra_cfg.runtime.output_dir)
    try:
        result = train(config, run_dir, dict_config=cfg)
    except Exception as err:
        if hydra_cfg.mode != RunMode.MULTIRUN:
            if isinstance(err, RunFolderError):
                # A fault herlab can explain: its one-line message says what to type; a traceback would bury it.
                print(f"herlab: {err}", file=sys.stderr)
                raise SystemExit(1) from None
            if isinstance(err, NonFiniteLossError):
                # a failed run, not a bug: run.json holds its traceback, the user needs the one line
                print(f"herlab: run failed: {type(err).__name__}: {err}; run.json in {run_dir} has the details",
                      file=sys.stderr)
                raise SystemExit(1) from None
            raise
        # In a sweep one failed run must not stop the others: it is marked failed in its run.json, and the sweep
        # summary at the end lists it and makes the command exit non-zero. A refused run (another config's run
        # in its folder, a folder in use) leaves run.json as it is, so the summary learns of it from its note.
        if isinstance(err, RunFolderError):
            record_refusal(Path(hydra_cfg.sweep.dir), run_dir, err)
        if isinstance(err, RunFolderBusy):  # not a failure: the other process trains this run
            log.info("left to another process: %s", err)
            print(f"herlab: run left to the process that holds it: {err}; the sweep's summary says whether it "
                  "completed there", file=sys.stderr)
            return float("nan")
        log.error("run failed: %s: %s (%s)", type(err).__name__, err, run_dir)
        print(f"herlab: run failed: {type(err).__name__}: {err} ({run_dir})", file=sys.stderr)
        return float("nan")
    if result.skipped:
        print(f"already completed with this config, skipped: {run_dir}")
    print(f"final success rate: {result.final_success_rate:.3f}")
    if result.final_test is not None:
        print(f"final policy over {result.final_test['episodes']} test episodes: {result.final_test['success_rate']:.3f}")
    print(f"run folder: {run_dir}")
    return objective(run_dir, config.objective_epochs)  # what an optimizing sweeper maximizes (herlab.search)


if __name__ == "__main__":
    main()
