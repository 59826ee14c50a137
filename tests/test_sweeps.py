"""Presets in sweeps/: each names its question and seed, composes, and runs with budget=tiny and one seed. A sweep
with an invalid job is refused before any run starts; a sweep rerun on another config's run folders fails."""

from __future__ import annotations

import json
import os
import socket
import sys
from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra

from herlab.config import NON_RESULT_KEYS
from herlab.run_folder import RunFolder, config_hash, lock_holder

from conftest import CONF, REPO, run_cli, typed_cfg

PRESETS = sorted(p.stem for p in (REPO / "sweeps").glob("*.yaml"))
EXPECTED = {"her_vs_ddpg", "strategies", "k", "per_vs_her", "hgr", "bitflip", "shaped", "noise_algo", "ci_tiny",
            "ci_tiny_uniform", "single_goal"}


def compose_with_hydra(overrides=()):
    """The config of those overrides with its hydra node (sweeper params, folder-name settings)."""
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        return compose(config_name="config", overrides=list(overrides), return_hydra_config=True)


def sweep_params(name: str, overrides=()) -> dict:
    cfg = compose_with_hydra([f"+sweep={name}", *overrides])
    return dict(cfg.hydra.sweeper.params), cfg


def test_every_preset_is_there():
    assert set(PRESETS) == EXPECTED


@pytest.mark.parametrize("name", PRESETS)
def test_preset_names_its_question_source_and_precision(name):
    head = (REPO / "sweeps" / f"{name}.yaml").read_text().split("\n")[:10]
    text = "\n".join(head)
    assert text.startswith("# @package _global_")
    assert "# Question:" in text and "# Source:" in text and "seed 00" in text
    (precision,) = [line for line in head if line.startswith("# Precision:")]
    assert typed_cfg([f"+sweep={name}"]).algo.precision in precision


@pytest.mark.parametrize("name", PRESETS)
def test_preset_composes_as_a_multirun(name):
    params, cfg = sweep_params(name)
    assert cfg.hydra.mode.name == "MULTIRUN" and params
    assert "seed" in params or name == "ci_tiny"


def test_single_goal_preset_fixes_the_goal():
    params, cfg = sweep_params("single_goal")
    assert cfg.env.name == "bit_flip" and cfg.env.fixed_goal is True and cfg.algo.name == "dqn"
    assert params["env.n_bits"] == "10,20,30" and params["buffer"] == "uniform,her"


def test_command_line_overrides_beat_the_preset():
    _, cfg = sweep_params("hgr", ["budget=tiny"])
    assert cfg.budget.epochs == 2 and cfg.budget.batches_per_cycle == 4


@pytest.mark.parametrize("name", PRESETS)
def test_preset_runs_with_a_tiny_budget(tmp_path, name):
    sweep = tmp_path / name
    args = [f"+sweep={name}", "budget=tiny", "seed=0", f"hydra.sweep.dir={sweep}", "hydra/launcher=joblib",
            "hydra.launcher.n_jobs=2"]
    result = run_cli(args, cwd=tmp_path, timeout=900)
    assert result.returncode == 0, result.stderr[-3000:]
    params, _ = sweep_params(name, ["seed=0"])
    expected = 1
    for key, values in params.items():
        if key != "seed":
            expected *= len(str(values).split(","))
    infos = [json.loads(p.read_text()) for p in sweep.rglob("run.json")]
    assert len(infos) == expected
    assert all(info["status"] == "completed" for info in infos)


def test_command_line_overrides_beat_the_hgr_per_task_settings():
    """conf/preset_task/hgr.yaml refines budget=hgr and buffer=hgr per task; the command line still wins."""
    _, cfg = sweep_params("hgr", ["env=fetch_push", "buffer=hgr"])
    assert (cfg.budget.epochs, cfg.budget.batches_per_cycle, cfg.buffer.alpha) == (300, 40, 0.8)
    _, cfg = sweep_params("hgr", ["env=fetch_push", "buffer=hgr", "budget=tiny", "buffer.alpha=0.7"])
    assert (cfg.budget.epochs, cfg.budget.batches_per_cycle) == (2, 4)
    assert (cfg.buffer.alpha, cfg.buffer.alpha_pair, cfg.buffer.weight_norm) == (0.7, 0.0, "global")


@pytest.mark.parametrize("sweep, bad", [("k=-1,4", ["k=-1"]), ("seed=0,1,2,-1", ["seed=-1"])])
def test_a_sweep_with_an_invalid_job_is_refused_before_any_run(tmp_path, sweep, bad):
    result = run_cli(["-m", "budget=tiny", sweep, f"hydra.sweep.dir={tmp_path / 'sweep'}"], cwd=tmp_path)
    assert result.returncode == 2, result.stderr[-2000:]
    assert "sweep refused, no run started" in result.stderr
    jobs = [line for line in result.stderr.splitlines() if line.startswith("herlab:   job ")]
    assert len(jobs) == len(bad)
    for line, value in zip(jobs, bad):
        assert f"({value}): {value} is not allowed" in line
    assert not list(tmp_path.rglob("metrics.csv")) and not list(tmp_path.rglob("run.json"))
    assert not (tmp_path / "sweep").exists()


@pytest.mark.parametrize("sweep, groups", [
    # jobs alike in every value are named by all of them
    (["seed=0,0"], ["job 0 (budget=tiny seed=0 progress=False), job 1 (budget=tiny seed=0 progress=False)"]),
    (["seed=0,1,0"], ["job 0 (seed=0), job 2 (seed=0)"]),
    (["k=4,2,4"], ["job 0 (k=4), job 2 (k=4)"]),
])
def test_a_sweep_that_repeats_a_run_is_refused_before_any_run(tmp_path, sweep, groups):
    """Two jobs of one config are one run in one folder: the sweep is refused, naming them."""
    result = run_cli(["-m", "budget=tiny", *sweep, f"hydra.sweep.dir={tmp_path / 'sweep'}"], cwd=tmp_path)
    assert result.returncode == 2, result.stderr[-2000:]
    assert "sweep refused, no run started" in result.stderr and "repeat another job's run" in result.stderr
    named = [line.split(": config hash")[0].removeprefix("herlab:   ") for line in result.stderr.splitlines()
             if line.startswith("herlab:   job ")]
    assert named == groups
    assert not (tmp_path / "sweep").exists()


def test_a_presets_jobs_are_checked_with_the_command_lines(tmp_path):
    # the k preset sweeps k over 5 values; seed=0,-1 on the command line replaces its seeds
    result = run_cli(["+sweep=k", "budget=tiny", "seed=0,-1", f"hydra.sweep.dir={tmp_path / 'sweep'}"], cwd=tmp_path)
    assert result.returncode == 2
    assert "5 of 10 jobs have an invalid config" in result.stderr
    jobs = [line for line in result.stderr.splitlines() if line.startswith("herlab:   job ")]
    assert [line.split("(")[1].split(")")[0] for line in jobs] == [f"k={k} seed=-1" for k in (1, 2, 4, 8, 16)]
    assert not (tmp_path / "sweep").exists()


def test_sweep_jobs_follow_the_basic_sweeper_and_skip_others():
    from omegaconf import open_dict

    from herlab.callbacks import sweep_jobs

    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose(config_name="config", overrides=["+sweep=k", "seed=7"], return_hydra_config=True)
        jobs = sweep_jobs(cfg)
        # the preset's k values times the command line's seed, which replaces the preset's 3 seeds
        assert [[o for o in job if o.split("=")[0] in ("k", "seed")] for job in jobs] == [
            [f"k={k}", "seed=7"] for k in (1, 2, 4, 8, 16)]
        assert all("+sweep=k" in job for job in jobs)
        with open_dict(cfg):
            cfg.hydra.sweeper._target_ = "some.other.Sweeper"
        assert sweep_jobs(cfg) is None


def test_a_run_another_process_trains_is_listed_and_one_cut_short_fails_the_sweep(tmp_path):
    """Two lanes share a sweep folder, so a lane's sweep can end while the other lane's run trains there: that
    run is listed as running in another process and the ending sweep exits 0. Once no process holds it, the same
    `running` run.json is a run cut short, and the sweep exits 1."""
    sweep = tmp_path / "sweep"
    common = ["-m", "budget=tiny", "seed=0", f"hydra.sweep.dir={sweep}", "hydra.sweep.subdir=seed${seed}"]
    assert run_cli(common, cwd=tmp_path).returncode == 0
    other = RunFolder(sweep / "seed1")
    other.path.mkdir()
    (other.path / "run.json").write_text(json.dumps({"status": "running"}))
    assert lock_holder(other.path) is None  # no lock file yet
    holder = f"herlab pid {os.getpid()} on {socket.gethostname()}"
    with other.locked():  # the other lane, mid-training
        assert lock_holder(other.path) == holder
        beside = run_cli(common, cwd=tmp_path)
        assert lock_holder(other.path) == holder  # looking did not take it
    assert beside.returncode == 0, beside.stderr[-2000:]
    assert f"running in another process ({holder}): {other.path}" in beside.stdout
    assert "once it ends, the same command skips what it completed" in beside.stdout  # what to type, and when
    assert "running: " not in beside.stderr
    assert lock_holder(other.path) is None  # the lock file stays, nobody holds it
    cut_short = run_cli(common, cwd=tmp_path)
    assert cut_short.returncode == 1
    assert f"running: {other.path}: running" in cut_short.stderr
    assert "another process" not in cut_short.stdout


def test_a_run_another_sweep_trained_meanwhile_is_not_this_sweeps_fault(tmp_path):
    """Two sweeps of one grid on one folder: each job the other is training is refused as busy. When that run ends
    completed (or still trains there), the refusal is listed, not counted: the sweep exits 0."""
    sweep = tmp_path / "sweep"
    common = ["-m", "budget=tiny", "seed=0", f"hydra.sweep.dir={sweep}", "hydra.sweep.subdir=seed${seed}"]
    other = RunFolder(sweep / "seed0")
    other.path.mkdir(parents=True)
    with other.locked():  # the other sweep trains seed 0 ...
        (other.path / "run.json").write_text(json.dumps({"status": "completed"}))  # ... and has finished it
        beside = run_cli(common, cwd=tmp_path)
    assert beside.returncode == 0, beside.stderr[-2000:]
    assert f"trained by another process: {other.path}" in beside.stdout
    assert "refused:" not in beside.stderr
    # the refused job is not called a failure: the other process holds it
    assert "run failed" not in beside.stderr and "left to the process that holds it" in beside.stderr


def test_two_sweeps_on_one_folder_keep_their_refusal_notes_apart(tmp_path, monkeypatch, capsys):
    """A sweep that starts while another one runs on its folder neither deletes the other's refusal notes (the
    other would end with exit 0 over a run it refused) nor reads them at its own end."""
    from omegaconf import OmegaConf

    from herlab.callbacks import SWEEP_TOKEN, SweepSummary, record_refusal, refusal_notes

    sweep = tmp_path / "sweep"
    ended = OmegaConf.create({"hydra": {"sweep": {"dir": str(sweep)}}})
    monkeypatch.setenv(SWEEP_TOKEN, "host-1")  # the first sweep's job refuses a run
    record_refusal(sweep, sweep / "seed0", ValueError("the folder holds another config's run"))
    first_notes = refusal_notes(sweep)
    monkeypatch.setenv(SWEEP_TOKEN, "host-2")  # a second sweep starts, and ends with nothing refused
    assert refusal_notes(sweep) != first_notes
    refusal_notes(sweep).unlink(missing_ok=True)  # what its start clears
    SweepSummary().on_multirun_end(ended)
    assert "refused" not in capsys.readouterr().err and first_notes.exists()
    monkeypatch.setenv(SWEEP_TOKEN, "host-1")  # the first one ends: its refusal is still there, and fails it
    with pytest.raises(SystemExit) as err:
        SweepSummary().on_multirun_end(ended)
    assert err.value.code == 1
    assert f"refused: {sweep / 'seed0'}: ValueError: the folder holds another config's run" in capsys.readouterr().err
    assert not first_notes.exists()  # read once, at its sweep's end


def test_a_sweep_rerun_with_another_config_is_refused_and_the_sweep_fails(tmp_path):
    sweep = tmp_path / "sweep"
    # one folder per seed, whatever else the command sets: the second sweep lands on the first one's folders
    common = ["-m", "budget=tiny", "seed=0,1", f"hydra.sweep.dir={sweep}", "hydra.sweep.subdir=seed${seed}"]
    first = run_cli(common, cwd=tmp_path)
    assert first.returncode == 0, first.stderr[-2000:]
    second = run_cli(common + ["k=2"], cwd=tmp_path)
    assert second.returncode == 1
    refused = [line for line in second.stderr.splitlines() if line.strip().startswith("refused: ")]
    assert len(refused) == 2 and all("RunFolderMismatch" in line and "k: 4 -> 2" in line for line in refused)
    infos = [json.loads(p.read_text()) for p in sweep.rglob("run.json")]
    assert len(infos) == 2 and all(info["status"] == "completed" for info in infos)
    third = run_cli(common, cwd=tmp_path)  # the first sweep's config again: both runs skipped, a clean exit
    assert third.returncode == 0, third.stderr[-2000:]


def test_non_result_keys_stay_out_of_run_folder_names(tmp_path):
    _, cfg = sweep_params("bitflip")
    assert set(NON_RESULT_KEYS) <= set(cfg.hydra.job.config.override_dirname.exclude_keys)
    # so the same sweep with restart=true (and another thread count) retrains the runs it has, in their folders
    sweep = tmp_path / "sweep"
    common = ["-m", "algo=dqn", "env=bit_flip", "env.n_bits=4", "budget=tiny", "k=2,4", f"hydra.sweep.dir={sweep}"]
    first = run_cli(common, cwd=tmp_path)
    assert first.returncode == 0, first.stderr[-2000:]
    folders = sorted(p.name for p in sweep.iterdir() if p.is_dir())
    assert folders == ["algo=dqn,budget=tiny,env.n_bits=4,env=bit_flip,k=2,seed=0",
                       "algo=dqn,budget=tiny,env.n_bits=4,env=bit_flip,k=4,seed=0"]
    started = {p: json.loads(p.read_text())["started"] for p in sweep.rglob("run.json")}
    again = run_cli(common + ["restart=true", "torch_threads=1"], cwd=tmp_path)
    assert again.returncode == 0, again.stderr[-2000:]
    assert sorted(p.name for p in sweep.iterdir() if p.is_dir()) == folders
    assert all(json.loads(p.read_text())["started"] > when for p, when in started.items())  # trained again


@pytest.mark.parametrize("preset,overrides,workers,epochs,precision", [
    ("her_vs_ddpg", ["env=fetch_reach"], 1, 10, "float32"),  # seed 004: Reach in one thread
    ("her_vs_ddpg", ["env=fetch_push", "buffer=uniform"], 8, 30, "float32"),  # ... the others in eight
    ("her_vs_ddpg", ["env=fetch_slide"], 8, 50, "float32"),
    ("her_vs_ddpg", ["env=fetch_pick_and_place"], 8, 50, "float32"),
    ("strategies", ["strategy=final"], 8, 30, "float32"),  # the HER paper's 8 workers
    ("k", ["k=16"], 8, 30, "float32"),
    ("shaped", ["env=fetch_push_dense", "buffer=uniform"], 8, 30, "float32"),
    ("per_vs_her", ["env=fetch_slide", "buffer=per"], 1, 200, "float32"),  # seed 002: one worker, 200 epochs
    ("noise_algo", ["noise=ou", "algo=td3"], 1, 200, "float32"),
    ("hgr", ["env=fetch_push"], 1, 300, "float32"),
    ("bitflip", ["env.n_bits=50"], 8, 50, "float32"),  # the HER paper's bit-flipping schedule, as 8 workers
    ("single_goal", ["env.n_bits=30"], 8, 50, "float32"),
    ("k", ["budget=tiny"], 1, 2, "float32"),  # a smoke test stays tiny
    ("per_vs_her", ["budget=tiny"], 1, 2, "float32"),
    ("k", ["budget.workers=2"], 2, 30, "float32"),  # the command line beats the preset
])
def test_presets_run_their_seeds_worker_counts_and_precision(preset, overrides, workers, epochs, precision):
    """Each preset's workers, epochs and precision: float32 everywhere (issue 45's registered test did not show
    bfloat16 equal to it)."""
    cfg = typed_cfg([f"+sweep={preset}", *overrides])
    assert (cfg.budget.workers, cfg.budget.epochs, cfg.algo.precision) == (workers, epochs, precision)


@pytest.mark.parametrize("preset,overrides", [
    ("her_vs_ddpg", ["env=fetch_reach"]), ("her_vs_ddpg", ["env=fetch_slide", "buffer=uniform"]),
    ("strategies", ["strategy=random"]), ("k", ["k=8"]), ("shaped", ["env=fetch_push_dense"]),
])
def test_her_paper_presets_test_their_final_policy_over_50_episodes(preset, overrides):
    """The HER paper's experiments report the final policy over 50 test episodes (run.json final_test), which
    budget=tiny, a smoke test, leaves out."""
    assert typed_cfg([f"+sweep={preset}", *overrides]).budget.final_test_episodes == 50
    assert typed_cfg([f"+sweep={preset}", *overrides, "budget=tiny"]).budget.final_test_episodes == 0


CAMPAIGN = [line for line in (REPO / "sweeps" / "campaign.txt").read_text().splitlines()
            if line.strip() and not line.startswith("#")]
# the keys herlab leaves out of run folder names by default (conf/config.yaml)
DEFAULT_EXCLUDE_KEYS = list(compose_with_hydra().hydra.job.config.override_dirname.exclude_keys)
# the config hash of every committed run, and where it is
COMMITTED_RUNS = {json.loads(p.read_text())["config_hash"]: p.parent.relative_to(REPO)
                  for p in sorted((REPO / "results").glob("*/runs/*/run.json"))}


# a Table 1 line as the last campaign queued it (results/per_vs_her_200/README.md), with its seed left open
TABLE_1_LINE = ("python -m herlab +sweep=per_vs_her env=fetch_slide buffer=her seeding=shared seed={seed} "
                "budget.epochs=200 progress=false torch_threads=1 'hydra.job.config.override_dirname.exclude_keys="
                "[seed,sweep,budget.epochs,progress,torch_threads,checkpoint,vector_env,restart,logger,device,"
                "objective_epochs]' hydra.sweep.dir=per_vs_her_200")


def check_campaign_line(line: str) -> None:
    """Asserts that one line of sweeps/campaign.txt is one valid run, named like the committed runs and not one of
    them."""
    import shlex

    from herlab.callbacks import check_job, sweep_jobs

    words = shlex.split(line)
    assert words[:3] == ["python", "-m", "herlab"]
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose(config_name="config", overrides=words[3:], return_hydra_config=True)
        jobs = sweep_jobs(cfg)
        # one run a line, so that a lane's unit of work is one run that fits a block
        assert jobs is not None and len(jobs) == 1
        assert check_job(cfg, jobs[0]) is None
    # herlab's own name-excluded keys plus budget.epochs: a longer budget later extends these runs, and the folder
    # names match the committed runs' (her_vs_ddpg's Push her arm is strategies' future and k's k = 4)
    default = DEFAULT_EXCLUDE_KEYS
    assert list(cfg.hydra.job.config.override_dirname.exclude_keys) == default[:2] + ["budget.epochs"] + default[2:]
    assert not Path(cfg.hydra.sweep.dir).is_absolute()
    # one thread for every campaign run, as the committed runs had: runs repeat digit for digit only at one count
    assert "torch_threads=1" in words
    # not a run already committed under another preset's name (per_vs_her's PickAndPlace with shared seeds is hgr's
    # her and per arms; noise_algo's DDPG with Gaussian noise is per_vs_her's FetchSlide HER): collect.sh copies it
    same = COMMITTED_RUNS.get(config_hash(typed_cfg(jobs[0])))
    assert same is None, f"this line's run is committed already: {same} (copy it with sweeps/collect.sh -- SRC::NAME)"


def test_each_campaign_line_is_one_valid_run_named_like_the_committed_ones(native_bfloat16_cpu):
    # bfloat16 lines are checked as on the CPU their lanes take them on (sweeps/lane.sh); between campaigns the
    # queue is empty; the check itself is exercised by the test below either way
    for line in CAMPAIGN:
        check_campaign_line(line)


def test_the_campaign_check_takes_a_new_run_and_refuses_a_committed_one():
    check_campaign_line(TABLE_1_LINE.format(seed=3))
    with pytest.raises(AssertionError, match="committed already: results/per_vs_her_200/runs/"):
        check_campaign_line(TABLE_1_LINE.format(seed=0))
    with pytest.raises(AssertionError):
        check_campaign_line(TABLE_1_LINE.format(seed=3).replace(" torch_threads=1", ""))


def test_two_lanes_run_each_queued_command_once_and_log_its_exit_status(tmp_path):
    import subprocess

    done = tmp_path / "done.txt"
    queue = tmp_path / "queue.txt"
    commands = [f"sleep 0.2; echo {i} >> {done}" for i in range(6)]
    queue.write_text("# a comment\n\n" + "\n".join(commands[:3]) + "\nexit 3\n" + "\n".join(commands[3:]) + "\n")
    lane = [str(REPO / "sweeps" / "lane.sh"), str(queue)]
    lanes = [subprocess.Popen(lane, cwd=tmp_path, stdout=subprocess.PIPE, text=True) for _ in range(2)]
    logs = [process.communicate(timeout=60)[0] for process in lanes]
    assert all(process.returncode == 0 for process in lanes)
    assert sorted(done.read_text().split()) == [str(i) for i in range(6)]
    assert sum(log.count("start:") for log in logs) == 7
    assert sum(log.count("exit 3: exit 3") for log in logs) == 1
    assert all(log.rstrip().endswith("queue done") for log in logs)
    assert sorted(int(n) for n in (tmp_path / "queue.txt.taken").read_text().split()) == [3, 4, 5, 6, 7, 8, 9]
    # every line is taken: a lane started again in the same folder runs nothing
    again = subprocess.run(lane, cwd=tmp_path, capture_output=True, text=True, timeout=60)
    assert again.returncode == 0 and "start:" not in again.stdout
    assert len(done.read_text().split()) == 6


@pytest.mark.parametrize("native", [0, 1])
def test_a_lane_on_a_cpu_without_native_bfloat16_leaves_bfloat16_lines_to_others(tmp_path, native):
    """The lane asks herlab.precision.native_bfloat16 through the python on PATH; a stand-in answers for the CPU."""
    import subprocess

    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    (bin_dir / "python").write_text(f"#!/bin/sh\necho {native}\n")
    (bin_dir / "python").chmod(0o755)
    done = tmp_path / "done.txt"
    queue = tmp_path / "queue.txt"
    queue.write_text(f"echo float32 >> {done} # algo.precision=float32\n"
                     f"echo bfloat16 >> {done} # algo.precision=bfloat16\n")
    lane = subprocess.run([str(REPO / "sweeps" / "lane.sh"), str(queue)], cwd=tmp_path, capture_output=True,
                          text=True, timeout=60, env=dict(os.environ, PATH=f"{bin_dir}:{os.environ['PATH']}"))
    assert lane.returncode == 0
    taken = (tmp_path / "queue.txt.taken").read_text().split()
    if native:
        assert done.read_text().split() == ["float32", "bfloat16"] and taken == ["1", "2"]
        assert "skip line" not in lane.stderr
    else:
        assert done.read_text().split() == ["float32"] and taken == ["1"]  # line 2 stays for a native lane
        assert "skip line 2: algo.precision=bfloat16 needs a CPU with native bfloat16" in lane.stderr


def test_collect_copies_run_folders_without_checkpoints_and_prints_each_status(tmp_path):
    import subprocess

    def run_folder(path: Path, status: str, final) -> Path:
        (path / ".hydra").mkdir(parents=True)
        (path / ".hydra" / "config.yaml").write_text("seed: 0\n")
        (path / "run.json").write_text(json.dumps({"status": status, "epochs_completed": 3,
                                                    "final_success_rate": final}))
        for name in ("metrics.csv", "checkpoint.pt", "run.lock", "herlab.log"):
            (path / name).write_text("x")
        return path

    tested = run_folder(tmp_path / "sweep" / "buffer=her,seed=0", "completed", 0.5)
    info = json.loads((tested / "run.json").read_text())
    (tested / "run.json").write_text(json.dumps({**info, "final_test": {"episodes": 50, "success_rate": 0.58}}))
    run_folder(tmp_path / "sweep" / "buffer=her,seed=1", "interrupted", None)
    other = run_folder(tmp_path / "elsewhere" / "buffer=her,seed=0", "completed", 0.25)
    collect = [str(REPO / "sweeps" / "collect.sh"), str(tmp_path / "results" / "p")]
    result = subprocess.run([*collect, str(tmp_path / "sweep"), "--", f"{other}::strategy=future,seed=0"],
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    assert result.stdout.splitlines() == [
        "buffer=her,seed=0: completed, 3 epochs, final success 0.5, final test 0.58 over 50 episodes",
        "buffer=her,seed=1: interrupted, 3 epochs, final success None",
        "strategy=future,seed=0: completed, 3 epochs, final success 0.25"]
    runs = tmp_path / "results" / "p" / "runs"
    assert sorted(p.name for p in runs.iterdir()) == ["buffer=her,seed=0", "buffer=her,seed=1",
                                                      "strategy=future,seed=0"]
    for run in runs.iterdir():
        assert sorted(p.name for p in run.iterdir()) == [".hydra", "metrics.csv", "run.json"]
    # a folder that is not a run is refused
    bad = subprocess.run([*collect, "--", f"{tmp_path / 'sweep'}::x"], capture_output=True, text=True, timeout=60)
    assert bad.returncode == 1 and "not a run folder" in bad.stderr


def test_campaign_status_tabulates_epochs_cpus_speed_and_what_is_left(tmp_path):
    import subprocess

    campaign = tmp_path / "campaign"
    run = campaign / "per_vs_her_200" / "seed=0"
    run.mkdir(parents=True)
    info = {"status": "running", "epochs": 200, "epochs_completed": 21, "cpu": "AMD EPYC (family 25, model 1)",
            "cpu_capability": "AVX2", "resumed": [{"cpu": "Intel Xeon (family 6, model 143)", "cpu_capability": "AVX512"}]}
    (run / "run.json").write_text(json.dumps(info))
    # 21 epochs of 40 s each after a first one of 100 s: the last 10 cost 40 s each
    walls = [100.0 + 40.0 * i for i in range(21)]
    (run / "metrics.csv").write_text("epoch,wall_s\n" + "".join(f"{i},{w}\n" for i, w in enumerate(walls)))
    # a completed run of the her arm (50 s an epoch over its 200) and a committed one of it elsewhere (30 s)
    done = campaign / "per_vs_her_200" / "buffer=her,seed=1"
    done.mkdir()
    (done / "run.json").write_text(json.dumps({"status": "completed", "epochs": 200, "epochs_completed": 200}))
    (done / "metrics.csv").write_text("epoch,wall_s\n" + "".join(f"{i},{50.0 * (i + 1)}\n" for i in range(200)))
    committed = tmp_path / "results" / "runs" / "buffer=her,seed=3"
    committed.mkdir(parents=True)
    (committed / "run.json").write_text(json.dumps({"status": "completed", "epochs": 200, "epochs_completed": 200}))
    (committed / "metrics.csv").write_text("epoch,wall_s\n" + "".join(f"{i},{30.0 * (i + 1)}\n" for i in range(200)))
    queue = tmp_path / "queue.txt"
    command = ("python -m herlab +sweep=per_vs_her buffer={} seed={} budget.epochs=200 "
               "'hydra.job.config.override_dirname.exclude_keys=[seed,sweep,budget.epochs]' hydra.sweep.dir={}\n")
    queue.write_text("# comment\n" + command.format("per", 0, "per_vs_her_200")  # answered by seed=0's folder
                     + command.format("her", 2, "per_vs_her_200") + command.format("per", 1, "elsewhere"))
    status = [sys.executable, str(REPO / "sweeps" / "campaign_status.py"), str(campaign),
              "--queue", str(queue)]
    out = subprocess.run(status, capture_output=True, text=True, check=True).stdout
    (row,) = [line for line in out.splitlines() if "seed=0" in line]
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert cells[:3] == ["per_vs_her_200/seed=0", "running", "21 of 200"]
    assert cells[3] == "AMD EPYC (family 25, model 1), AVX2; Intel Xeon (family 6, model 143), AVX512"
    assert cells[4] == "40" and cells[5] == f"{179 * 40 / 3600:.1f} h"
    rows = {line.split("|")[1].strip(): [c.strip() for c in line.strip("|").split("|")] for line in out.splitlines()}
    # a queued line costs its budget at its arm's mean speed; one with no run of its arm has no cost
    assert rows["per_vs_her_200/buffer=her,seed=2"][1:6] == ["queued", "0 of 200", "—", "50", f"{200 * 50 / 3600:.1f} h"]
    assert rows["elsewhere/buffer=per,seed=1"][4:6] == ["—", "—"]
    total = f"{(179 * 40 + 200 * 50) / 3600:.1f} h of lane time and 1 run without a speed"
    assert rows["all that is left: 3 runs"][5] == total
    # the committed runs' speeds count too: the her arm's mean is (50 + 30) / 2
    more = subprocess.run(status + ["--speeds-from", f"{committed.parent}::per_vs_her_200"], capture_output=True,
                          text=True, check=True).stdout
    assert "| per_vs_her_200/buffer=her,seed=2 | queued | 0 of 200 | — | 40 |" in more
    bad = subprocess.run(status + ["--speeds-from", str(committed.parent)], capture_output=True, text=True)
    assert bad.returncode == 2 and "FOLDER::SWEEP_DIR" in bad.stderr


def test_campaign_status_results_lists_the_completed_runs_as_a_results_readme_does(tmp_path):
    import subprocess

    runs = tmp_path / "runs"
    for name, status in (("buffer=her,seed=0", "completed"), ("buffer=her,seed=1", "running")):
        (runs / name).mkdir(parents=True)
        info = {"status": status, "epochs": 20, "epochs_completed": 20 if status == "completed" else 3,
                "cpu": "AMD EPYC (family 25, model 1)", "cpu_capability": "AVX2", "commit": "84d0257bd05dee81",
                "final_test": {"episodes": 50, "success_rate": 0.58, "after_epochs": 20}}
        (runs / name / "run.json").write_text(json.dumps(info))
        # success 0.05 * epoch: the last 10% of 20 evaluations are the last 2, 0.9 and 0.95
        (runs / name / "metrics.csv").write_text("epoch,success_rate,wall_s\n" + "".join(
            f"{i},{0.05 * i:.2f},{40.0 * (i + 1)}\n" for i in range(20)))
    out = subprocess.run([sys.executable, str(REPO / "sweeps" / "campaign_status.py"), str(runs), "--results"],
                         capture_output=True, text=True, check=True).stdout.splitlines()
    assert len(out) == 3  # header, rule, the completed run: the running one is not a result yet
    cells = [c.strip() for c in out[2].strip("|").split("|")]
    assert cells == ["buffer=her,seed=0", "completed, 20 epochs", "0.58 over 50 episodes",
                     "0.75, 0.8, 0.85, 0.9, 0.95", "0.925", "800 s", "AMD EPYC (family 25, model 1), AVX2; 84d0257"]
