"""The search group: an optuna study over a preset's space, each trial a run, resumed from its sqlite storage."""

from __future__ import annotations

import numpy as np
import optuna
import pandas as pd
import pytest
import yaml

from herlab.config import MAX_RUN_NAME, ConfigError, run_name
from herlab.search import objective
from herlab.validation import validate

from conftest import CONF, run_cli, typed_cfg

# The preset's space, on a task whose runs take seconds: continuous bit flipping (DDPG) over 4 bits.
TINY_SEARCH = ["+search=ddpg_fetch_push", "env=bit_flip", "env.n_bits=4", "budget=tiny", "budget.workers=1",
               "budget.epochs=3", "objective_epochs=2", "torch_threads=1"]


def preset_space():
    return yaml.safe_load((CONF / "search" / "ddpg_fetch_push.yaml").read_text())["hydra"]["sweeper"]["params"]


def trial_runs(sweep_dir):
    """(the searched values, the run folder) of every run of a search's sweep folder."""
    runs = []
    for config_path in sweep_dir.glob("*/config.yaml"):
        cfg = yaml.safe_load(config_path.read_text())
        values = {"algo.learning_rate": cfg["algo"]["learning_rate"], "algo.polyak": cfg["algo"]["polyak"],
                  "algo.action_l2": cfg["algo"]["action_l2"], "k": cfg["k"], "noise.sigma": cfg["noise"]["sigma"],
                  "budget.batch_size": cfg["budget"]["batch_size"]}
        runs.append((values, config_path.parent))
    return runs


def test_a_study_runs_its_trials_and_resumes_from_its_storage(tmp_path):
    storage = f"sqlite:///{tmp_path}/studies/tiny.db"  # its folder does not exist yet: herlab creates it
    first = run_cli([*TINY_SEARCH, "hydra.sweeper.n_trials=2", f"hydra.sweeper.storage={storage}",
                     f"hydra.sweep.dir={tmp_path}/first"], cwd=tmp_path)
    assert first.returncode == 0, first.stderr[-3000:]
    study = optuna.load_study(study_name="ddpg_fetch_push", storage=storage)
    assert [t.state for t in study.trials] == [optuna.trial.TrialState.COMPLETE] * 2
    assert study.direction == optuna.study.StudyDirection.MAXIMIZE

    runs = trial_runs(tmp_path / "first")
    assert len(runs) == 2
    for trial in study.trials:
        (run_dir,) = [d for values, d in runs if values == trial.params]  # the run that trial's values trained
        success = pd.read_csv(run_dir / "metrics.csv").success_rate
        assert len(success) == 3
        assert trial.value == pytest.approx(success.iloc[-2:].mean())  # objective_epochs=2
        p = trial.params
        assert 1e-4 <= p["algo.learning_rate"] <= 3e-3 and 0.9 <= p["algo.polyak"] <= 0.99
        assert 0.0 <= p["algo.action_l2"] <= 2.0 and 0.05 <= p["noise.sigma"] <= 0.5
        assert p["k"] in range(1, 9) and p["budget.batch_size"] in (128, 256, 512)
    assert study.trials[0].params != study.trials[1].params

    # The same command (another sweep folder) adds n_trials more to the stored study.
    again = run_cli([*TINY_SEARCH, "hydra.sweeper.n_trials=1", f"hydra.sweeper.storage={storage}",
                     f"hydra.sweep.dir={tmp_path}/again"], cwd=tmp_path)
    assert again.returncode == 0, again.stderr[-3000:]
    study = optuna.load_study(study_name="ddpg_fetch_push", storage=storage)
    assert len(study.trials) == 3 and study.trials[2].state == optuna.trial.TrialState.COMPLETE
    assert len(trial_runs(tmp_path / "again")) == 1
    best = yaml.safe_load((tmp_path / "again" / "optimization_results.yaml").read_text())
    assert best["best_value"] == pytest.approx(max(t.value for t in study.trials))


def test_a_search_space_reaching_an_invalid_value_is_refused_before_any_trial(tmp_path):
    storage = f"sqlite:///{tmp_path}/tiny.db"
    result = run_cli([*TINY_SEARCH, "algo.polyak=interval(0.9, 1.5)",
                      f"hydra.sweeper.storage={storage}", f"hydra.sweep.dir={tmp_path}/sweep"], cwd=tmp_path)
    assert result.returncode == 2
    assert "bound values of the search space" in result.stderr
    assert "algo.polyak=1.5" in result.stderr and "a number in [0, 1]" in result.stderr
    assert not list(tmp_path.rglob("run.json")) and not (tmp_path / "tiny.db").exists()


def test_every_bound_of_the_preset_space_is_a_valid_config():
    """The preset's own space passes the check that refuses the one above (each interval end, each choice)."""
    preset = typed_cfg(["+search=ddpg_fetch_push"])
    validate(preset)
    assert (preset.env.id, preset.budget.workers, preset.budget.epochs, preset.objective_epochs) == (
        "FetchPush-v4", 8, 10, 3)
    space = preset_space()
    assert set(space) == {"algo.learning_rate", "algo.polyak", "algo.action_l2", "k", "noise.sigma",
                          "budget.batch_size"}
    for overrides in (["algo.learning_rate=0.0001"], ["algo.polyak=0.99"], ["k=8"], ["budget.batch_size=512"],
                      ["noise.sigma=0.5"], ["algo.action_l2=0.0"]):
        validate(typed_cfg([*overrides, "env=fetch_push", "budget=paper", "budget.workers=8"]))


def test_objective_is_the_mean_success_of_the_last_epochs(tmp_path):
    pd.DataFrame({"epoch": [0, 1, 2], "success_rate": [0.1, 0.4, 0.8]}).to_csv(tmp_path / "metrics.csv", index=False)
    assert objective(tmp_path, 1) == pytest.approx(0.8)
    assert objective(tmp_path, 2) == pytest.approx(0.6)
    assert objective(tmp_path, 3) == pytest.approx(1.3 / 3)


@pytest.mark.parametrize("value", [0, 3])
def test_objective_epochs_outside_the_run_is_refused(value):
    with pytest.raises(ConfigError, match=r"objective_epochs=.*\[1, budget.epochs=2\]"):
        validate(typed_cfg(["budget=tiny", f"objective_epochs={value}"]))


def test_long_run_names_are_cut_to_a_file_name_and_stay_distinct():
    long_a = ",".join(f"algo.key{i}=0.{i}123456789012345" for i in range(12))
    long_b = long_a[:-1] + "9"  # differs only in its last character
    names = {run_name(long_a, 0), run_name(long_b, 0), run_name(long_a, 1)}
    assert len(names) == 3
    assert all(len(name.encode()) <= MAX_RUN_NAME and name.endswith((",seed=0", ",seed=1")) for name in names)
    assert run_name("buffer=her", 3) == "buffer=her,seed=3"  # short names are as before
    assert run_name("", 0) == "seed=0"


def test_the_objective_of_a_run_without_metrics_is_nan_not_a_traceback(tmp_path, caplog):
    assert np.isnan(objective(tmp_path, 1))
    assert "metrics.csv is missing" in caplog.text
