"""analysis: what the tables count and how, on hand-built run folders with known answers.

Thresholds reached exactly, keys that never change results, a run given twice, numeric variant order, one seed,
the final-success window and budgets, damaged run folders and the exit codes of ``python -m analysis``.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest
import yaml
from matplotlib.image import imread

from analysis.report import main as analysis_main
from analysis.runs import load_runs, long_table
from analysis.stats import Final, final_score, final_window, final_window_label, summarize_scores
from analysis.tables import final_against, final_against_display, improvement_table, variant_order

from conftest import REPO
from test_analysis import make_run


def report(sweep, *args, out=None):
    """Run the analysis on ``sweep``; returns (exit code, results.csv by variant, results.md, summary.md)."""
    out = out or sweep / "report"
    code = analysis_main([str(sweep), "--out", str(out), *map(str, args)])
    results = pd.read_csv(out / "results.csv") if (out / "results.csv").exists() else None
    markdown = (out / "results.md").read_text() if (out / "results.md").exists() else ""
    return code, results, markdown, (out / "summary.md").read_text()


# -- 1. steps to 50/75/95% --------------------------------------------------------------------------------------


def test_a_mean_curve_that_reaches_a_threshold_exactly_is_not_reported_late(tmp_path):
    # At epoch 1 (2000 steps) the mean of [0.0, 0.6, 0.7, 0.7] is 0.5, computed as 0.49999999999999994.
    for seed, second in enumerate([0.0, 0.6, 0.7, 0.7]):
        make_run(tmp_path / "a", f"her-{seed}", [0.0, second, 1.0], seed=seed)
    # Three seeds all at 0.95 from epoch 1: their mean is 0.9499999999999998.
    for seed in range(3):
        make_run(tmp_path / "b", f"her-{seed}", [0.5, 0.95, 0.95], seed=seed)
    code, results, markdown, _ = report(tmp_path / "a")
    assert code == 0
    assert results.steps_to_50.iloc[0] == 2000
    code, results, markdown, _ = report(tmp_path / "b")
    assert results.steps_to_95.iloc[0] == 2000
    assert "| 2,000 |" in markdown and "—" not in markdown
    assert "env steps to 95% (mean curve)" in markdown  # the statistic is named in the header


# -- 2. keys that never change results ---------------------------------------------------------------------------


def test_keys_that_never_change_results_do_not_split_variants(tmp_path):
    make_run(tmp_path, "a", [0.2, 0.4], seed=0, checkpoint=True, vector_env="sync", torch_threads=1)
    make_run(tmp_path, "b", [0.4, 0.6], seed=1, checkpoint=False, vector_env="async", torch_threads=4,
             restart=True, progress=True)
    code, results, _, _ = report(tmp_path)
    assert code == 0
    assert len(results) == 1 and results.seeds.iloc[0] == 2
    runs = pd.read_csv(tmp_path / "report" / "runs.csv")
    assert not {"checkpoint", "vector_env", "torch_threads", "restart", "progress"} & set(runs.columns)


# -- 3. the same run given twice ---------------------------------------------------------------------------------


def two_seeds(sweep):
    make_run(sweep, "her-0", [0.2, 0.6], seed=0)
    make_run(sweep, "her-1", [0.4, 0.8], seed=1)


def test_a_sweep_given_as_an_absolute_and_a_relative_path_is_counted_once(tmp_path, monkeypatch):
    two_seeds(tmp_path / "sweep")
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "report"
    assert analysis_main([str(tmp_path / "sweep"), "sweep", "--out", str(out)]) == 0
    results = pd.read_csv(out / "results.csv")
    assert results.seeds.tolist() == [2]
    summary = (out / "summary.md").read_text()
    assert "reached more than once, read once" in summary and f"sweep is {tmp_path / 'sweep'}" in summary
    assert len(pd.read_csv(out / "runs.csv")) == 4  # 2 runs x 2 epochs, not 8


def test_report_files_name_run_folders_relative_to_the_working_directory(tmp_path, monkeypatch):
    # a committed report regenerated from another checkout writes the same runs.csv and summary.md
    two_seeds(tmp_path / "sweep")
    make_run(tmp_path / "sweep", "her-2", [0.0], seed=2, status="failed")
    monkeypatch.chdir(tmp_path)
    assert analysis_main([str(tmp_path / "sweep"), "--out", "report"]) == 1  # a run left out
    assert sorted(set(pd.read_csv(tmp_path / "report" / "runs.csv").folder)) == ["sweep/her-0", "sweep/her-1",
                                                                                 "sweep/her-2"]
    assert "| failed | sweep/her-2 |" in (tmp_path / "report" / "summary.md").read_text()
    # a folder outside the working directory keeps its absolute path
    monkeypatch.chdir(tmp_path / "sweep" / "her-0")
    assert analysis_main([str(tmp_path / "sweep"), "--out", str(tmp_path / "outside")]) == 1
    assert str(tmp_path / "sweep" / "her-1") in set(pd.read_csv(tmp_path / "outside" / "runs.csv").folder)


def test_a_run_reached_through_a_symlink_is_counted_once(tmp_path):
    two_seeds(tmp_path / "sweep")
    (tmp_path / "gathered").mkdir()
    os.symlink(tmp_path / "sweep" / "her-0", tmp_path / "gathered" / "her-0")  # gathered by a link
    make_run(tmp_path / "gathered", "her-2", [0.6, 1.0], seed=2)
    os.symlink(tmp_path / "gathered", tmp_path / "gathered" / "loop")  # a link loop ends, read once
    out = tmp_path / "report"
    assert analysis_main([str(tmp_path / "sweep"), str(tmp_path / "gathered"), "--out", str(out)]) == 0
    assert pd.read_csv(out / "results.csv").seeds.tolist() == [3]  # her-0, her-1, her-2: her-0 once
    summary = (out / "summary.md").read_text()
    assert f"{tmp_path / 'gathered' / 'her-0'} is {tmp_path / 'sweep' / 'her-0'}" in summary


def test_a_copied_run_is_counted_once_and_named(tmp_path):
    sweep = tmp_path / "sweep"
    two_seeds(sweep)
    shutil.copytree(sweep / "her-0", sweep / "zz-copy-of-her-0")
    make_run(sweep, "her-0-again", [0.0, 0.0], seed=0, buffer="hgr")  # same seed, other config: not a copy
    code, results, _, summary = report(sweep)
    assert code == 0  # nothing left out: the copy's run is counted, once
    assert results.set_index("variant").seeds.to_dict() == {"buffer=her": 2, "buffer=hgr": 1}
    assert "## Duplicates, counted once" in summary
    row = next(line for line in summary.splitlines() if "zz-copy-of-her-0 |" in line)
    assert f"| {sweep / 'her-0'} |" in row and "same config and seed" in row and "same metrics" in row
    assert load_runs([sweep]).duplicates[0].duplicate_of == sweep / "her-0"
    shutil.copytree(sweep / "her-1", tmp_path / "first" / "her-1")
    kept = {r.folder.name: r.duplicate_of for r in load_runs([tmp_path / "first", sweep]).duplicates}
    assert kept["her-1"] == tmp_path / "first" / "her-1"  # the first path's copy is the one counted


# -- 4. numeric variant order -----------------------------------------------------------------------------------


def test_variants_sort_numerically(tmp_path):
    for k in (16, 2, 4):
        for seed in (0, 1):
            make_run(tmp_path, f"k{k}-{seed}", [0.1 * seed, 0.5], seed=seed, k=k)
    code, results, markdown, summary = report(tmp_path)
    assert results.variant.tolist() == ["k=2", "k=4", "k=16"]
    rows = [line.split(" | ")[1] for line in markdown.splitlines()[2:]]
    assert rows == ["k = 2", "k = 4", "k = 16"]  # results.md names variants as the figures do
    table = long_table(load_runs([tmp_path]))
    assert variant_order(table) == ["k=2", "k=4", "k=16"]
    assert variant_order(table[table.variant != "k=4"]) == ["k=2", "k=16"]
    assert variant_order(table.drop(columns="variant_rank")) == ["k=2", "k=4", "k=16"]  # labels alone
    assert improvement_table(table).variant_x.tolist()[:2] == ["k=2", "k=2"]


# -- 5. one seed, NaN scores ------------------------------------------------------------------------------------


def test_one_seed_shows_n_1_and_no_interval(tmp_path):
    make_run(tmp_path, "her", [0.5, 0.7], buffer="her")
    make_run(tmp_path, "hgr", [0.5, 0.9], buffer="hgr")
    code, results, markdown, _ = report(tmp_path)
    assert code == 0
    assert "0.700 (n = 1)" in markdown and "0.900 (n = 1)" in markdown
    body = "\n".join(markdown.splitlines()[2:])
    assert "±" not in body and "[" not in body  # no std, no CI
    assert results.set_index("variant")[["std", "iqm_low", "iqm_high"]].isna().all().all()
    assert np.isnan(summarize_scores([0.7])["std"]) and summarize_scores([0.7])["n"] == 1


def test_a_nan_score_is_left_out_of_p_x_better_not_a_tie():
    def run(variant, folder, success):
        return pd.DataFrame({"env": "fetch_push", "variant": variant, "folder": folder, "seed": 0, "epoch": [0],
                             "env_steps": [1000], "success_rate": [success]})

    table = pd.concat([run("a", "a0", float("nan")), run("a", "a1", 0.9), run("b", "b0", 0.5),
                       run("c", "c0", float("nan"))], ignore_index=True)
    p = improvement_table(table).set_index(["variant_x", "variant_y"])
    assert p.loc[("a", "b"), "p_x_better"] == 1.0 and p.loc[("a", "b"), "seeds_x"] == 1  # NaN left out, said
    assert np.isnan(p.loc[("c", "b"), "p_x_better"]) and p.loc[("c", "b"), "seeds_x"] == 0  # NaN stays NaN
    assert summarize_scores([float("nan"), 0.5])["n"] == 1


# -- 6. final success: end of training, window, budgets -------------------------------------------------------------


def test_final_success_is_the_last_tenth_of_the_evals_by_default(tmp_path):
    success = list(np.linspace(0.0, 0.5, 18)) + [0.8, 1.0]  # 20 evals: the last 10% are the last 2
    make_run(tmp_path, "a", success, seed=0)
    code, results, markdown, summary = report(tmp_path)
    assert results["mean"].iloc[0] == pytest.approx(0.9)
    assert "final success (last 10% of evals), mean ± sample std" in markdown
    assert "last 2 of 20 evals" in markdown
    assert "last 10% of each run's evaluations" in summary
    assert final_window(19) == 1 and final_window(20) == 2 and final_window(5) == 1  # at least one
    assert final_score([0.0, 0.5, 1.0], last=2) == 0.75  # --last N: the HGR authors' last N points
    assert final_window_label(2) == "last 2 evals" and final_window_label(1) == "last eval"


def test_last_n_says_what_was_used_and_budgets_that_differ_are_shown_and_warned(tmp_path):
    for seed in (0, 1):
        make_run(tmp_path, f"her-{seed}", [0.1, 0.2, 0.3, 0.4, 0.5, 0.6], buffer="her", seed=seed)
        make_run(tmp_path, f"hgr-{seed}", [0.1, 0.2, 0.3, 0.4], buffer="hgr", seed=seed)
    code, results, markdown, summary = report(tmp_path, "--last", 10)
    assert "final success (last 10 evals), mean ± sample std" in markdown
    her = next(line for line in markdown.splitlines() if "| HER |" in line)
    hgr = next(line for line in markdown.splitlines() if "| HGR |" in line)
    assert "last 6 of 6 evals" in her and "| 6,000 |" in her
    assert "last 4 of 4 evals" in hgr and "| 4,000 |" in hgr
    assert results.set_index("variant").loc["buffer=her", "mean"] == pytest.approx(0.35)
    assert "## Warnings" in summary and "different budgets" in summary
    assert "buffer=her at 6,000, buffer=hgr at 4,000" in summary
    assert "--last 10" in summary


# -- 7. completed runs with damaged metrics or run.json ------------------------------------------------------------


def test_completed_runs_with_damaged_metrics_are_left_out_with_the_reason(tmp_path):
    two_seeds(tmp_path)
    torn = make_run(tmp_path, "torn", [0.2, 0.8], seed=2)
    text = (torn / "metrics.csv").read_text()
    (torn / "metrics.csv").write_text(text[: text.rindex("0.8") + 2])  # "...,0." : the last row half-written
    empty = make_run(tmp_path, "empty-cell", [0.2, 0.8], seed=3)
    pd.read_csv(empty / "metrics.csv").assign(success_rate=[0.2, None]).to_csv(empty / "metrics.csv", index=False)
    text_cell = make_run(tmp_path, "text-cell", [0.2, 0.8], seed=4)
    pd.read_csv(text_cell / "metrics.csv").assign(success_rate=["0.2", "oops"]).to_csv(
        text_cell / "metrics.csv", index=False)
    no_column = make_run(tmp_path, "no-column", [0.2, 0.8], seed=5)
    pd.read_csv(no_column / "metrics.csv").drop(columns="success_rate").to_csv(
        no_column / "metrics.csv", index=False)
    no_status = make_run(tmp_path, "no-status", [0.2, 0.8], seed=6)
    (no_status / "run.json").write_text(json.dumps({"epochs_completed": 2}))

    code, results, markdown, summary = report(tmp_path)
    assert code == 1
    assert results.seeds.tolist() == [2]  # only her-0 and her-1
    assert results["mean"].iloc[0] == pytest.approx(0.7) and "nan" not in markdown
    reasons = {line.split(" | ")[1].rsplit("/", 1)[-1]: line.split(" | ")[2] for line in summary.splitlines()
               if line.startswith("| damaged |")}
    assert "last line is cut off" in reasons["torn"]
    assert "success_rate is empty, nan or infinite in row 2" in reasons["empty-cell"]
    assert "success_rate is not a number in row 2 ('oops')" in reasons["text-cell"]
    assert "no column success_rate" in reasons["no-column"]
    assert "run.json has no status" in reasons["no-status"]


# -- 8. damaged run folders: no traceback, the report is written, exit codes --------------------------------------


def damaged_sweep(sweep):
    """Two good runs and a folder for each kind of damage; returns {folder name: what summary.md must say}."""
    two_seeds(sweep)
    cases = {}

    def broken(name, file, content, says):
        folder = make_run(sweep, name, [0.2, 0.8], seed=10 + len(cases))
        path = folder / file
        if content is None:
            path.unlink()
            path.mkdir()  # a folder where a file should be: reading it fails
        elif isinstance(content, bytes):
            path.write_bytes(content)
        else:
            path.write_text(content)
        cases[name] = says

    broken("json-cut", "run.json", '{"status": "compl', "run.json is not valid JSON")
    broken("json-null", "run.json", "null", "run.json holds null, not an object")
    broken("json-list", "run.json", "[1, 2]", "run.json holds [1, 2], not an object")
    broken("json-bytes", "run.json", b"\xff\xfe\x00garbage", "run.json cannot be read")
    broken("yaml-bad", "config.yaml", "algo: [unclosed\n  - : :", "config.yaml is not YAML")
    broken("yaml-list", "config.yaml", "- 1\n- 2\n", "config.yaml holds a list, not a mapping")
    broken("hydra-yaml-bad", ".hydra/config.yaml", "{{{", ".hydra/config.yaml is not YAML")
    broken("cell", "metrics.csv", "epoch,env_steps,success_rate\n0,1000,0.2\n1,two thousand,0.8\n",
           "env_steps is not a number in row 2")
    broken("unreadable", "metrics.csv", None, "metrics.csv cannot be read")
    return cases


def test_damaged_run_folders_cost_only_themselves(tmp_path):
    cases = damaged_sweep(tmp_path)
    code, results, markdown, summary = report(tmp_path)
    assert code == 1
    assert results.seeds.tolist() == [2] and results["mean"].iloc[0] == pytest.approx(0.7)
    for name, says in cases.items():
        row = next((line for line in summary.splitlines() if f"/{name} |" in line), "")
        assert row.startswith("| damaged |") and says in row, (name, row)


def test_exit_codes_of_python_m_analysis(tmp_path):
    def analysis(*paths):
        return subprocess.run([sys.executable, "-m", "analysis", *map(str, paths)], cwd=REPO, capture_output=True,
                              text=True, timeout=300)

    damaged = tmp_path / "damaged"
    cases = damaged_sweep(damaged)
    result = analysis(damaged)
    assert result.returncode == 1, result.stderr
    assert "Traceback" not in result.stderr + result.stdout
    assert f"{len(cases)} run(s) left out" in result.stdout
    assert all(f"/{name}: " in result.stdout for name in cases)
    assert (damaged / "report" / "summary.md").exists() and (damaged / "report" / "results.md").exists()

    good = tmp_path / "good"
    two_seeds(good)
    shutil.copytree(good / "her-0", good / "copy")  # a duplicate is counted once, not left out
    result = analysis(good)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "duplicate, counted once" in result.stdout

    (tmp_path / "empty").mkdir()
    assert analysis(tmp_path / "empty").returncode == 2  # nothing found


# -- 9. final success against a numeric key (--vs) ------------------------------------------------------------------


def k_sweep(root):
    """HER at k = 1, 4, 16 and plain replay at k = 1, 4 (no k = 16 run), 2 seeds each, known last evaluations."""
    finals = {("her", 1): [0.2, 0.4], ("her", 4): [0.6, 0.8], ("her", 16): [1.0, 0.9],
              ("uniform", 1): [0.0, 0.1], ("uniform", 4): [0.1, 0.1]}
    for (buffer, k), values in finals.items():
        for seed, final in enumerate(values):
            make_run(root, f"buffer={buffer},k={k},seed={seed}", [0.0, 0.5 * final, final], buffer=buffer, k=k,
                     seed=seed)
    return finals


def test_final_against_a_numeric_key_by_hand(tmp_path):
    finals = k_sweep(tmp_path)
    table = long_table(load_runs([tmp_path]))
    frame = final_against(table, "k", Final(last=1))
    assert list(zip(frame.series, frame.value)) == [("buffer=her", 1), ("buffer=her", 4), ("buffer=her", 16),
                                                    ("buffer=uniform", 1), ("buffer=uniform", 4)]
    for row in frame.itertuples():
        values = np.array(finals[(row.series.removeprefix("buffer="), int(row.value))])
        assert row.seeds == 2 and row.finals == ";".join(f"{v:g}" for v in values)
        assert row.mean == pytest.approx(values.mean()) and row.std == pytest.approx(values.std(ddof=1))
        assert row.median == pytest.approx(np.median(values))
        assert values.min() - 1e-12 <= row.ci_low <= row.mean <= row.ci_high <= values.max() + 1e-12
    shown = final_against_display(frame, "k", {"buffer=her": "HER", "buffer=uniform": "plain"}, {"fetch_push": "Push"})
    assert shown.k.tolist() == ["1", "4", "16"]
    assert shown["HER (final success, mean ± sample std)"].tolist() == ["0.300 ± 0.141", "0.700 ± 0.141", "0.950 ± 0.071"]
    assert shown["plain (final success, mean ± sample std)"].tolist() == ["0.050 ± 0.071", "0.100 ± 0.000", "—"]


def test_final_against_the_only_varying_key_names_the_runs_algorithm(tmp_path):
    for k, final in ((2, 0.5), (8, 0.9)):
        make_run(tmp_path, f"k={k}", [0.0, final], k=k)
    frame = final_against(long_table(load_runs([tmp_path])), "k")
    assert frame.series.tolist() == ["ddpg+her", "ddpg+her"] and frame.seeds.tolist() == [1, 1]
    assert frame["mean"].tolist() == [0.5, 0.9] and frame["std"].isna().all() and frame.ci_low.isna().all()


def test_vs_writes_its_figure_and_tables_and_the_readme_shows_them(tmp_path):
    k_sweep(tmp_path / "sweep")
    code, *_ = report(tmp_path / "sweep", "--vs", "k", "--last", "1", "--bootstrap-reps", "200", out=tmp_path / "r")
    assert code == 0
    out = tmp_path / "r"
    for suffix in (".png", ".pdf", ".csv", ".md"):
        assert (out / f"final_vs_k{suffix}").stat().st_size > 100
    readme = (out / "README.md").read_text()
    assert "--vs k" in readme and "(final_vs_k.png)" in readme and "### Final success against k" in readme
    assert "| 16 | 0.950 ± 0.071 | — |" in readme
    assert "--vs k" in (out / "summary.md").read_text()


@pytest.mark.parametrize("key, says", [
    ("buffer", "--vs buffer: its values (her, uniform) are not all numbers"),
    ("noise", "--vs noise: not a key that tells these runs' variants apart; those keys are: buffer, k"),
])
def test_vs_refuses_a_key_it_cannot_draw_before_writing_anything(tmp_path, capsys, key, says):
    k_sweep(tmp_path / "sweep")
    assert analysis_main([str(tmp_path / "sweep"), "--out", str(tmp_path / "r"), "--vs", key]) == 2
    assert says in capsys.readouterr().err
    assert not (tmp_path / "r").exists()


def precision_run(root, name, buffer, precision, seed):
    folder = make_run(root, name, [0.2, 0.6], buffer=buffer, seed=seed)
    config = yaml.safe_load((folder / ".hydra" / "config.yaml").read_text())
    config["algo"]["precision"] = precision
    (folder / ".hydra" / "config.yaml").write_text(yaml.safe_dump(config))


def test_arms_that_differ_in_precision_as_well_are_refused_or_labelled(tmp_path, capsys):
    """her in bfloat16 beside uniform in float32 would credit bfloat16's effect to HER: refused before anything is
    written, unless --mixed-precision asks for it, when each arm's label names its precision."""
    for seed in range(2):
        precision_run(tmp_path / "sweep", f"her-{seed}", "her", "bfloat16", seed)
        precision_run(tmp_path / "sweep", f"uniform-{seed}", "uniform", "float32", seed)
    assert analysis_main([str(tmp_path / "sweep"), "--out", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err
    assert "env=fetch_push differ in algo.precision (bfloat16, float32) as well as in buffer" in err and "--mixed-precision" in err
    assert not (tmp_path / "r").exists()
    code, results, markdown, _ = report(tmp_path / "sweep", "--mixed-precision", "--bootstrap-reps", "200",
                                        out=tmp_path / "r")
    assert code == 0 and "bfloat16" in markdown and "float32" in markdown


def test_tasks_of_different_precisions_are_compared_within_each_task(tmp_path):
    """her_vs_ddpg's 1-worker Reach in float32 beside 8-worker Push in bfloat16: each panel shares a precision."""
    for seed in range(2):
        for buffer in ("her", "uniform"):
            precision_run(tmp_path / "sweep", f"push-{buffer}-{seed}", buffer, "bfloat16", seed)
            folder = make_run(tmp_path / "sweep", f"reach-{buffer}-{seed}", [0.5, 0.9], env="fetch_reach",
                              buffer=buffer, seed=seed)
            assert "precision" not in (folder / ".hydra" / "config.yaml").read_text()  # float32, its default
    code, results, *_ = report(tmp_path / "sweep", "--bootstrap-reps", "200")
    assert code == 0 and set(results.variant) == {"buffer=her", "buffer=uniform"}  # no precision in a label


def test_runs_that_differ_only_in_precision_are_a_precision_check(tmp_path):
    for seed in range(2):
        for precision in ("float32", "bfloat16"):
            precision_run(tmp_path / "sweep", f"{precision}-{seed}", "her", precision, seed)
    code, results, markdown, _ = report(tmp_path / "sweep", "--bootstrap-reps", "200")
    assert code == 0 and len(results) == 2


# -- 10. the final-success table (a row per variant, a column per env) ----------------------------------------------


def test_final_success_table_by_hand(tmp_path):
    """Two envs of different budgets, one variant missing from one env: the cells are mean ± std over seeds of the
    last evaluations, each env's column names the env steps its finals are taken at, and the missing cell is "—"."""
    finals = {("fetch_push", "her"): [0.6, 0.8], ("fetch_push", "uniform"): [0.0, 0.1],
              ("fetch_reach", "her"): [1.0, 0.9]}
    for (env, buffer), values in finals.items():
        for seed, final in enumerate(values):
            make_run(tmp_path / "sweep", f"env={env},buffer={buffer},seed={seed}", [0.0, final], env=env,
                     buffer=buffer, seed=seed, steps_per_epoch=2000 if env == "fetch_push" else 500)
    code, *_ = report(tmp_path / "sweep", "--last", "1", "--bootstrap-reps", "200", out=tmp_path / "r")
    assert code == 0
    lines = (tmp_path / "r" / "final_success.md").read_text().splitlines()
    assert lines[0] == ("| final success (last eval), mean ± sample std | FetchPush at 4,000 env steps "
                        "| FetchReach at 1,000 env steps |")  # the measure named
    assert lines[2:] == ["| HER | 0.700 ± 0.141 | 0.950 ± 0.071 |", "| no HER (uniform replay) | 0.050 ± 0.071 | — |"]
    tex = (tmp_path / "r" / "final_success.tex").read_text()
    assert tex.startswith(r"\begin{tabular}{lrr}") and r"HER & 0.700 $\pm$ 0.141 & 0.950 $\pm$ 0.071 \\" in tex
    readme = (tmp_path / "r" / "README.md").read_text()
    assert "### Final success per variant and env" in readme and lines[3] in readme


# -- measures as the seeds measured ------------------------------------------------------------------------------


def test_highest_and_average_over_training_have_known_answers(tmp_path):
    """The HER paper's Figure 6 measures: the highest and the mean test success over all of a run's evaluations."""
    make_run(tmp_path, "her-0", [0.2, 0.9, 0.4, 0.5], seed=0)
    make_run(tmp_path, "her-1", [0.0, 0.3, 0.6, 0.3], seed=1)
    code, results, markdown, summary = report(tmp_path, "--measure", "highest")
    assert code == 0 and results["mean"].iloc[0] == pytest.approx((0.9 + 0.6) / 2)
    assert "final success (highest over training), mean ± sample std" in markdown and "all 4 evals" in markdown
    assert "the highest test success over each run's evaluations" in summary and "--measure highest" in summary
    code, results, markdown, _ = report(tmp_path, "--measure", "average", out=tmp_path / "average")
    assert results["mean"].iloc[0] == pytest.approx((0.5 + 0.3) / 2)
    assert "final success (average over training), mean ± sample std" in markdown
    code, results, _, _ = report(tmp_path, out=tmp_path / "last")  # the default is unchanged: the last evaluation
    assert results["mean"].iloc[0] == pytest.approx((0.5 + 0.3) / 2) and Final().measure == "last"
    assert Final("highest").score([0.1, 0.7, 0.2]) == 0.7 and Final("average").score([0.1, 0.7, 0.1]) == 0.3


def test_final_test_is_each_runs_final_policy_from_run_json(tmp_path):
    """seed 002's Table 1 measure: run.json's final_test (budget.final_test_episodes); runs.csv gains the column
    only where a run has one."""
    for seed, rate in enumerate([0.42, 0.5]):
        folder = make_run(tmp_path, f"per-{seed}", [0.1, 0.2], seed=seed)
        info = json.loads((folder / "run.json").read_text())
        info["final_test"] = {"episodes": 50, "success_rate": rate, "after_epochs": 2}
        (folder / "run.json").write_text(json.dumps(info))
    code, results, markdown, summary = report(tmp_path, "--measure", "final_test")
    assert code == 0 and results["mean"].iloc[0] == pytest.approx(0.46)
    assert "the final policy's test" in markdown and "final_test" in pd.read_csv(tmp_path / "report" / "runs.csv")
    plain = tmp_path / "plain"
    make_run(plain, "her-0", [0.1, 0.2])
    code, results, _, _ = report(plain, "--measure", "final_test")
    assert np.isnan(results["mean"].iloc[0])  # no final test: no score, never a 0
    assert "final_test" not in pd.read_csv(plain / "report" / "runs.csv").columns


def test_last_n_is_refused_with_another_measure(tmp_path, capsys):
    make_run(tmp_path, "her-0", [0.1, 0.2])
    with pytest.raises(SystemExit) as err:
        analysis_main([str(tmp_path), "--measure", "highest", "--last", "2"])
    assert err.value.code == 2
    assert "--last=2 is not allowed with --measure highest" in capsys.readouterr().err
    assert not (tmp_path / "report").exists()


def test_the_her_papers_two_measures_by_hand_and_against_k(tmp_path):
    """--paper-measures: each run's highest and mean test success over training (the HER paper's Figure 6), as
    mean ± std over seeds, and with --vs k both against k in one figure (a row per measure)."""
    from analysis.tables import paper_measures_table

    sweep = tmp_path / "sweep"
    for k, curves in {1: ([0.0, 0.6, 0.4], [0.2, 0.2, 0.2]), 4: ([0.5, 1.0, 1.0], [0.0, 0.5, 1.0])}.items():
        for seed, success in enumerate(curves):
            make_run(sweep, f"k={k},seed={seed}", list(success), k=k, seed=seed)
    frame = paper_measures_table(long_table(load_runs([sweep]))).set_index("variant")
    assert frame.loc["k=1", "highest_mean"] == pytest.approx((0.6 + 0.2) / 2)
    assert frame.loc["k=1", "average_mean"] == pytest.approx((1.0 / 3 + 0.2) / 2)
    assert frame.loc["k=4", "highest_mean"] == 1.0 and frame.loc["k=4", "highest_std"] == 0.0
    assert frame.loc["k=4", "average_mean"] == pytest.approx((2.5 / 3 + 0.5) / 2)
    assert list(frame.epochs) == [3, 3] and list(frame.seeds) == [2, 2]
    out = tmp_path / "report"
    assert analysis_main([str(sweep), "--out", str(out), "--vs", "k", "--paper-measures",
                          "--bootstrap-reps", "200"]) == 0
    shown = (out / "paper_measures.md").read_text()
    assert "highest test success over training" in shown and "| 1.000 ± 0.000 |" in shown, shown
    assert imread(out / "paper_measures_vs_k.png").shape[0] > 400
    readme = (out / "README.md").read_text()
    assert "The HER paper's two measures" in readme and "paper_measures_vs_k.png" in readme
    assert "--paper-measures" in readme
