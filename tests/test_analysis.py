"""analysis: synthetic run folders with known numbers, and a tiny real sweep end to end."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from analysis.aggregate import probability_of_improvement_ci
from analysis.report import main as analysis_main
from analysis.runs import load_runs, variant_keys
from analysis.stats import iqm, probability_of_improvement, stratified_bootstrap_ci, steps_to_threshold

from conftest import REPO, run_cli


def make_run(root: Path, name: str, success, env="fetch_push", buffer="her", seed=0, status="completed",
             steps_per_epoch=1000, epochs=None, env_id=None, **extra):
    folder = root / name
    (folder / ".hydra").mkdir(parents=True)
    config = {"algo": {"name": "ddpg", "gamma": 0.98}, "buffer": {"name": buffer, "size": 1000000},
              "strategy": {"name": "future"}, "noise": {"name": "gaussian"}, "env": {"name": env, "id": env_id or env},
              "budget": {"epochs": epochs or len(success)}, "k": 4, "seed": seed, "seeding": "shared",
              "progress": False, **extra}
    (folder / ".hydra" / "config.yaml").write_text(yaml.safe_dump(config))
    n = len(success)
    pd.DataFrame({"epoch": range(n), "env_steps": steps_per_epoch * np.arange(1, n + 1), "success_rate": success,
                  "train_success_rate": success, "wall_s": np.arange(n)}).to_csv(folder / "metrics.csv", index=False)
    info = {"status": status, "final_success_rate": success[-1] if n else None, "epochs_completed": n,
            "error": {"type": "FloatingPointError", "message": "critic loss is nan"} if status == "failed" else None}
    (folder / "run.json").write_text(json.dumps(info))
    return folder


def test_iqm_trims_a_quarter_each_side():
    assert iqm([0, 1, 2, 3, 4, 5, 6, 100]) == pytest.approx(np.mean([2, 3, 4, 5]))
    assert iqm([0.5] * 7) == 0.5


def test_stratified_bootstrap_ci_contains_the_true_iqm():
    rng = np.random.default_rng(0)
    tasks = [rng.normal(0.6, 0.1, 30), rng.normal(0.6, 0.1, 30)]
    low, high = stratified_bootstrap_ci(tasks, seed=0)
    assert low < 0.6 < high and high - low < 0.1


def test_probability_of_improvement():
    assert probability_of_improvement([[0.9, 0.8]], [[0.1, 0.2]]) == 1.0
    assert probability_of_improvement([[0.5, 0.5]], [[0.5, 0.5]]) == 0.5
    assert probability_of_improvement([[1.0, 0.0]], [[0.5]]) == 0.5
    assert probability_of_improvement([[1.0], [0.0]], [[0.0], [1.0]]) == 0.5  # averaged over tasks


def test_runs_with_the_same_test_successes_tie_whatever_their_order():
    # noise_algo's TD3 seed 1 runs: the same final success 0.46, means of 5 evaluations that differ in the last bit
    x, y = np.mean([0.5, 0.4, 0.4, 0.4, 0.6]), np.mean([0.3, 0.6, 0.4, 0.6, 0.4])
    assert x != y
    assert probability_of_improvement([[x]], [[y]]) == probability_of_improvement([[y]], [[x]]) == 0.5
    assert probability_of_improvement_ci([[x, x]], [[y, y]], reps=200) == (0.5, 0.5, 0.5)  # and in every resample


def test_steps_to_threshold_is_exact():
    steps = [1000, 2000, 3000, 4000]
    success = [0.2, 0.5, 0.74, 0.96]
    assert steps_to_threshold(steps, success, 0.5) == 2000
    assert steps_to_threshold(steps, success, 0.75) == 4000
    assert steps_to_threshold(steps, success, 0.97) is None


def test_variant_is_found_from_the_varying_keys(tmp_path):
    for seed in (0, 1):
        for buffer in ("her", "hgr"):
            for env in ("fetch_push", "fetch_slide"):
                make_run(tmp_path, f"{env}-{buffer}-{seed}", [0.1, 0.2], env=env, buffer=buffer, seed=seed,
                         env_id=env.title())
    runs = load_runs([tmp_path]).runs
    assert variant_keys(runs) == ["buffer"]  # not seed, not env, not env.id (follows env)


def test_report_on_synthetic_runs(tmp_path):
    sweep = tmp_path / "sweep"
    # her: two seeds whose mean curve is [0.3, 0.6, 0.8, 1.0]; hgr: [0.15, 0.45, 0.65, 0.85]
    make_run(sweep, "her-0", [0.2, 0.5, 0.7, 1.0], buffer="her", seed=0)
    make_run(sweep, "her-1", [0.4, 0.7, 0.9, 1.0], buffer="her", seed=1)
    make_run(sweep, "hgr-0", [0.05, 0.35, 0.55, 0.85], buffer="hgr", seed=0)
    make_run(sweep, "hgr-1", [0.25, 0.55, 0.75, 0.85], buffer="hgr", seed=1)
    make_run(sweep, "hgr-2", [0.0, 0.1], buffer="hgr", seed=2, status="failed")
    make_run(sweep, "hgr-3", [0.0], buffer="hgr", seed=3, status="running", epochs=4)
    make_run(sweep, "hgr-4", [0.0, 0.1], buffer="hgr", seed=4, epochs=4)  # completed but short: incomplete
    (sweep / "never" / ".hydra").mkdir(parents=True)
    (sweep / "never" / ".hydra" / "config.yaml").write_text(yaml.safe_dump({"env": {"name": "fetch_push"}, "seed": 9}))

    assert analysis_main([str(sweep), "--last", "2"]) == 1  # the report is written; runs were left out
    out = sweep / "report"
    for name in ("runs.csv", "learning_curves.png", "learning_curves.pdf", "results.csv", "results.md",
                 "results.tex", "probability_of_improvement.csv", "summary.md"):
        assert (out / name).exists(), name

    runs = pd.read_csv(out / "runs.csv")
    assert set(runs.status) == {"completed", "failed", "running", "incomplete"}
    assert {"env", "algo", "buffer", "strategy", "k", "noise", "seed", "seeding", "folder"} <= set(runs.columns)
    assert len(runs[runs.status == "completed"]) == 16

    results = pd.read_csv(out / "results.csv").set_index("variant")
    assert results.loc["buffer=her", "seeds"] == 2 and results.loc["buffer=hgr", "seeds"] == 2
    assert results.loc["buffer=her", "mean"] == pytest.approx(np.mean([0.85, 0.95]))  # mean of the last 2 evals
    assert results.loc["buffer=her", "steps_to_50"] == 2000  # mean curve 0.3, 0.6, ...
    assert results.loc["buffer=her", "steps_to_75"] == 3000
    assert results.loc["buffer=her", "steps_to_95"] == 4000
    assert results.loc["buffer=hgr", "steps_to_50"] == 3000
    assert np.isnan(results.loc["buffer=hgr", "steps_to_95"])  # never reached
    assert "—" in (out / "results.md").read_text()
    assert r"\begin{tabular}" in (out / "results.tex").read_text()

    improvement = pd.read_csv(out / "probability_of_improvement.csv")
    her_over_hgr = improvement[(improvement.variant_x == "buffer=her") & (improvement.variant_y == "buffer=hgr")]
    assert her_over_hgr.p_x_better.iloc[0] == 1.0

    summary = (out / "summary.md").read_text()
    assert "critic loss is nan" in summary and "FloatingPointError" in summary
    assert "hgr-3" in summary and "still running" in summary
    assert "hgr-4" in summary and "2 of 4 epochs" in summary
    assert "never" in summary and "no run.json" in summary


def test_band_and_axis_options(tmp_path):
    make_run(tmp_path, "a", [0.1, 0.5], seed=0)
    make_run(tmp_path, "b", [0.3, 0.7], seed=1)
    assert analysis_main([str(tmp_path), "--x", "epoch", "--band", "ci", "--out", str(tmp_path / "r")]) == 0
    assert (tmp_path / "r" / "learning_curves.png").stat().st_size > 10_000
    assert "mean, 95% bootstrap CI" in (tmp_path / "r" / "summary.md").read_text()


def test_bad_paths_are_refused_and_write_nothing(tmp_path):
    assert analysis_main([str(tmp_path / "missing")]) == 2
    assert analysis_main([str(tmp_path)]) == 2  # no run folders
    assert not (tmp_path / "report").exists()


def test_a_reader_that_stops_early_gets_no_traceback_and_the_report_stays(tmp_path):
    """`python -m analysis DIR | head -1`: the pipe is closed before the listing is printed (here, before the run
    starts), and the report is written, the exit code is the report's, and stderr holds no BrokenPipeError."""
    make_run(tmp_path, "a", [0.1, 0.5], seed=0)
    make_run(tmp_path, "b", [0.3, 0.7], seed=1, status="failed")
    read_end, write_end = os.pipe()
    os.close(read_end)
    try:
        analysis = subprocess.run([sys.executable, "-m", "analysis", str(tmp_path)], cwd=REPO, stdout=write_end,
                                  stderr=subprocess.PIPE, text=True, timeout=300)
    finally:
        os.close(write_end)
    assert "Error" not in analysis.stderr and "Traceback" not in analysis.stderr, analysis.stderr
    assert analysis.returncode == 1  # one run left out, as without the pipe
    assert (tmp_path / "report" / "summary.md").is_file()


def test_tiny_real_sweep_end_to_end(tmp_path):
    sweep = tmp_path / "sweep"
    result = run_cli(["-m", "budget=tiny", "buffer=uniform,her", "seed=0,1", f"hydra.sweep.dir={sweep}"],
                     cwd=tmp_path, timeout=600)
    assert result.returncode == 0, result.stderr[-2000:]
    analysis = subprocess.run([sys.executable, "-m", "analysis", str(sweep)], cwd=REPO, capture_output=True,
                              text=True, timeout=300)
    assert analysis.returncode == 0, analysis.stderr
    assert "4 of 4 runs included" in analysis.stdout
    results = pd.read_csv(sweep / "report" / "results.csv")
    assert sorted(results.variant) == ["buffer=her", "buffer=uniform"] and (results.seeds == 2).all()
    assert (sweep / "report" / "learning_curves.pdf").exists()


def test_many_variants_get_a_taller_legend_row_not_an_overlap(tmp_path):
    from matplotlib.image import imread

    from analysis.figures import plot_learning_curves, variant_styles

    def curves(n):
        return {("fetch_push", f"k={i}"): {"x": np.arange(1, 4) * 1000.0, "success": np.full((2, 3), i / n)}
                for i in range(n)}

    few = plot_learning_curves(curves(2), tmp_path / "few", "env_steps", "iqr")[0]
    many = plot_learning_curves(curves(30), tmp_path / "many", "env_steps", "iqr")[0]
    assert imread(many).shape[0] > imread(few).shape[0] + 200  # the legend's row grows with the variants
    styles = variant_styles([f"k={i}" for i in range(30)])
    assert len({(s["color"], s["linestyle"]) for s in styles.values()}) == 30  # all told apart


def test_probability_of_improvement_leaves_nan_scores_out():
    """A NaN score is no result: P(X > Y) is computed from the numbers alone, as if the NaN run were not there."""
    assert probability_of_improvement([[0.5, float("nan")]], [[0.4]]) == 1.0
    assert probability_of_improvement([[0.5]], [[0.4, float("nan")]]) == 1.0
    assert np.isnan(probability_of_improvement([[float("nan")]], [[0.4]]))
