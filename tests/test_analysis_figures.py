"""analysis figures and aggregate statistics: hand-computed values on tiny inputs, the stratified bootstrap, names a
reader understands, and the report's figure files (non-blank) and README."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from matplotlib.image import imread

from analysis import aggregate, figures
from analysis.figures import plot_final_against, uses_log_axis
from analysis.report import add_figure_arguments, write_report
from analysis.runs import load_runs, long_table
from analysis.stats import Final
from analysis.tables import final_against

from test_analysis import make_run

REPS = 2000  # tests only; the report's default is aggregate.DEFAULT_REPS


# --- statistics by hand -----------------------------------------------------------------------------------------------

A, B = np.array([0.1, 0.2, 0.3, 0.9]), np.array([0.5, 0.6, 0.7, 1.0])


def test_iqm_median_mean_and_optimality_gap_by_hand():
    # pooled, sorted: 0.1 0.2 | 0.3 0.5 0.6 0.7 | 0.9 1.0: the middle half is 0.3, 0.5, 0.6, 0.7
    assert aggregate.aggregate_iqm([A, B]) == pytest.approx(np.mean([0.3, 0.5, 0.6, 0.7]))
    assert aggregate.aggregate_median([A, B]) == pytest.approx(0.55)
    assert aggregate.aggregate_mean([A, B]) == pytest.approx((0.375 + 0.7) / 2)
    # gap: A falls short by 0.9, 0.8, 0.7, 0.1 (mean 0.625), B by 0.5, 0.4, 0.3, 0 (mean 0.3)
    assert aggregate.aggregate_optimality_gap([A, B]) == pytest.approx((0.625 + 0.3) / 2)
    # every env weighs the same in the mean, also with unequal seeds: (0.5 + 1) / 2, not the pooled 2/3
    assert aggregate.aggregate_mean([np.array([0.0, 1.0]), np.array([1.0])]) == pytest.approx(0.75)
    # IQM trims floor(n/4) each side, as scipy.stats.trim_mean(0.25) and rliable
    assert aggregate.iqm_along(np.array([0, 1, 2, 3, 4, 5, 6, 100.0])) == pytest.approx(3.5)
    assert aggregate.iqm_along(np.array([0.2, 0.4, 0.9])) == pytest.approx(0.5)  # n < 4: nothing trimmed


def test_interval_estimates_table_holds_the_hand_values_and_cis_contain_them():
    table = aggregate.interval_estimates({"her": [A, B]}, reps=REPS).set_index("variant")
    assert table.at["her", "iqm"] == pytest.approx(0.525)
    assert table.at["her", "median"] == pytest.approx(0.55)
    assert table.at["her", "runs"] == 8 and table.at["her", "envs"] == 2
    for metric in aggregate.METRICS:
        assert table.at["her", f"{metric}_low"] <= table.at["her", metric] <= table.at["her", f"{metric}_high"]
        assert table.at["her", f"{metric}_low"] < table.at["her", f"{metric}_high"]


def test_performance_profile_fractions_by_hand():
    tasks = [np.array([0.2, 0.6]), np.array([0.9])]
    taus = np.array([0.0, 0.2, 0.5, 0.6, 0.95])
    # tau 0: all; 0.2: A half (0.2 is not > 0.2), B all; 0.5: same; 0.6: A none, B all; 0.95: none
    assert aggregate.profile_fractions(tasks, taus) == pytest.approx([1.0, 0.75, 0.75, 0.5, 0.0])
    profile = aggregate.performance_profiles({"v": tasks}, taus=taus, reps=REPS)["v"]
    assert profile["fraction"] == pytest.approx([1.0, 0.75, 0.75, 0.5, 0.0])
    assert np.all(profile["low"] <= profile["fraction"] + 1e-12)
    assert np.all(profile["fraction"] <= profile["high"] + 1e-12)
    assert profile["low"][2] == pytest.approx(0.5) and profile["high"][2] == pytest.approx(1.0)  # A: 0, 1/2 or 1


def test_a_score_at_tau_does_not_exceed_it_whatever_its_last_bit():
    at_046 = np.mean([0.5, 0.4, 0.4, 0.4, 0.6])  # 0.4600000000000001
    assert at_046 > 0.46
    taus = np.array([0.45, 0.46])
    assert aggregate.profile_fractions([np.array([at_046])], taus) == pytest.approx([1.0, 0.0])
    profile = aggregate.performance_profiles({"v": [np.array([at_046, 0.2])]}, taus=taus, reps=REPS)["v"]
    assert profile["fraction"] == pytest.approx([0.5, 0.0]) and profile["high"][1] == 0.0


def test_probability_of_improvement_by_hand_with_ci():
    x, y = [0.9, 0.5], [0.5, 0.1]  # 0.9 beats both, 0.5 ties 0.5 and beats 0.1: (1 + 1 + 0.5 + 1) / 4
    p, low, high = aggregate.probability_of_improvement_ci([x], [y], reps=REPS)
    assert p == pytest.approx(0.875)
    assert 0.0 <= low <= p <= high <= 1.0 and low < high
    assert aggregate.probability_of_improvement_ci([[1.0], [0.0]], [[0.0], [1.0]], reps=REPS)[0] == 0.5


def test_improvement_table_has_both_directions_with_mirrored_cis():
    scores = {("push", "her"): np.array([0.9, 0.8, 0.7]), ("push", "uniform"): np.array([0.1, 0.75, 0.0]),
              ("slide", "her"): np.array([0.5, 0.6, 0.4]), ("slide", "uniform"): np.array([0.5, 0.0, 0.1])}
    table = aggregate.improvement_ci_table(scores, ["her", "uniform"], reps=REPS)
    assert set(table.env) == {"push", "slide", "all envs"}
    rows = table.set_index(["env", "variant_x", "variant_y"])
    forward, back = rows.loc[("push", "her", "uniform")], rows.loc[("push", "uniform", "her")]
    assert forward.p_x_better == pytest.approx(8 / 9)  # 0.7 loses only to 0.75
    assert back.p_x_better == pytest.approx(1 / 9)
    assert (back.low, back.high) == pytest.approx((1 - forward.high, 1 - forward.low))
    both = rows.loc[("all envs", "her", "uniform")]
    slide = rows.loc[("slide", "her", "uniform")].p_x_better
    assert both.p_x_better == pytest.approx((8 / 9 + slide) / 2)
    assert both.low <= both.p_x_better <= both.high


def test_counts_based_bootstraps_equal_the_index_resamples():
    """The fast paths (multiplicities, matrix products) compute the same statistic on the same resamples as
    drawing runs by index."""
    rng = np.random.default_rng(3)
    x, y = rng.uniform(size=4), rng.uniform(size=3)
    fast = aggregate._improvement_distribution(x, y, 500, np.random.default_rng(7))
    ix, iy = aggregate.stratified_indices([4, 3], 500, np.random.default_rng(7))
    slow = [aggregate.probability_of_improvement([x[a]], [y[b]]) for a, b in zip(ix, iy)]
    assert fast == pytest.approx(slow)

    pooled = rng.choice(np.linspace(0, 1, 11), size=(9, 6))  # 9 runs (envs of 4 and 5) x 6 evaluations
    fast = aggregate._bootstrap_iqm_curve(pooled, [4, 5], 300, np.random.default_rng(5))
    ia, ib = aggregate.stratified_indices([4, 5], 300, np.random.default_rng(5))
    resampled = np.concatenate([pooled[:4][ia], pooled[4:][ib]], axis=1)  # (300, 9, 6)
    assert fast == pytest.approx(aggregate.iqm_along(resampled, axis=1), abs=1e-6)

    for n in (1, 2, 3, 4, 5, 8, 9):
        values = np.sort(rng.uniform(size=n))
        idx = rng.integers(0, n, size=(200, n))
        assert aggregate.weighted_iqm(values, aggregate.counts_of(idx, n).astype(float)) == \
            pytest.approx(aggregate.iqm_along(values[idx], axis=1))


def test_the_bootstrap_is_stratified_resamples_never_mix_envs():
    rng = np.random.default_rng(0)
    indices = aggregate.stratified_indices([2, 5], 1000, rng)
    assert indices[0].shape == (1000, 2) and indices[1].shape == (1000, 5)
    assert indices[0].max() <= 1 and indices[1].max() <= 4  # each env draws from its own runs only
    counts = aggregate.stratified_counts([2, 5], 1000, rng)
    assert (counts[0].sum(axis=1) == 2).all() and (counts[1].sum(axis=1) == 5).all()  # env sizes kept

    # env A's runs are all low, B's all high: a resample keeps two of each, so its mean and median stay near 0.5
    # (pooled resampling would reach 0.05 or 0.95)
    low_env, high_env = np.array([0.0, 0.1]), np.array([0.9, 1.0])
    for statistic in (aggregate.aggregate_mean, aggregate.aggregate_median):
        values = aggregate.bootstrap_distribution([low_env, high_env], statistic, 5000, np.random.default_rng(1))
        assert values.min() >= 0.45 - 1e-12 and values.max() <= 0.55 + 1e-12
    profile = aggregate.performance_profiles({"v": [low_env, high_env]}, taus=np.array([0.5]), reps=5000)["v"]
    assert (profile["low"][0], profile["high"][0]) == (0.5, 0.5)  # half the runs above 0.5 in every resample
    curves = {"v": [(np.array([1.0]), low_env[:, None]), (np.array([3.0]), high_env[:, None])]}
    curve = aggregate.sample_efficiency(curves, reps=5000)["v"]
    assert curve["x"] == pytest.approx([2.0])  # mean env steps over the runs at that evaluation
    assert 0.45 - 1e-6 <= curve["low"][0] <= curve["iqm"][0] <= curve["high"][0] <= 0.55 + 1e-6  # float32 sums


def test_one_seed_per_env_gives_the_estimate_as_its_interval():
    table = aggregate.interval_estimates({"v": [[0.3], [0.7]]}, reps=REPS).iloc[0]
    assert table["mean"] == table["mean_low"] == table["mean_high"] == pytest.approx(0.5)
    assert aggregate.probability_of_improvement_ci([[0.3]], [[0.1]], reps=REPS) == (1.0, 1.0, 1.0)


def test_default_repetitions_give_bounds_stable_to_half_a_percent():
    """rliable's 50,000: the aggregate-metrics bounds of a realistic sweep (3 envs x 3 variants x 5 seeds, final
    scores in steps of 0.02) move by at most 0.005 between two bootstrap seeds."""
    rng = np.random.default_rng(0)
    scores = {f"v{v}": [np.clip(rng.normal(0.3 + 0.2 * v, 0.15, 5), 0, 1).round(2) for _ in range(3)]
              for v in range(3)}
    assert aggregate.DEFAULT_REPS == 50_000
    assert aggregate.bound_stability(scores, aggregate.DEFAULT_REPS) <= 0.005


def test_a_variants_interval_does_not_depend_on_the_others():
    alone = aggregate.interval_estimates({"her": [A, B]}, reps=REPS)
    beside = aggregate.interval_estimates({"uniform": [B, A], "her": [A, B]}, reps=REPS).set_index("variant")
    assert alone.set_index("variant").loc["her"].equals(beside.loc["her"])


# --- names, order, axes ----------------------------------------------------------------------------------------------

def test_display_names_of_envs_and_variants():
    assert figures.env_display("fetch_push") == "FetchPush"
    assert figures.env_display("fetch_push_dense") == "FetchPush (dense)"
    assert figures.env_display("fetch_pick_and_place") == "FetchPickAndPlace"
    assert figures.env_display("bit_flip") == "Bit flipping"
    assert figures.env_display("fetch_push", {"fetch_push": "Push"}) == "Push"
    assert figures.variant_display("buffer=her") == "HER"
    assert figures.variant_display("buffer=uniform") == "no HER (uniform replay)"
    assert figures.variant_display("algo=ddpg, buffer=her") == "DDPG+HER"
    assert figures.variant_display("algo=td3, buffer=uniform") == "TD3"
    assert figures.variant_display("ddpg+her") == "DDPG+HER"  # nothing varies
    assert figures.variant_display("k=4") == "k = 4"
    assert figures.variant_display("strategy=future") == "strategy: future"
    assert figures.variant_display("noise=ou, algo=td3") == "OU noise, TD3"
    assert figures.variant_display("env.n_bits=20, buffer=her") == "20 bits, HER"
    assert figures.variant_display("buffer=her, env.fixed_goal=True") == "HER, one goal"
    assert figures.variant_display("buffer=uniform, env.fixed_goal=False") == "no HER (uniform replay), random goals"
    assert figures.variant_display("algo.gamma=0.95") == "γ = 0.95"
    assert figures.variant_display("buffer=her", {"buffer=her": "ours"}) == "ours"  # a whole label
    assert figures.variant_display("buffer=her, k=4", {"k=4": "four goals"}) == "HER, four goals"  # a part
    names = figures.display_names(["buffer=her", "buffer=per"], {"buffer=per": "HER"})  # a clash stays apart
    assert len(set(names.values())) == 2


def test_labels_file_is_checked(tmp_path):
    good = tmp_path / "labels.yaml"
    good.write_text('fetch_push: Push\n"buffer=her": HER (ours)\n')
    assert figures.load_labels(good) == {"fetch_push": "Push", "buffer=her": "HER (ours)"}
    bad = tmp_path / "bad.yaml"
    bad.write_text("- a list\n- not a mapping\n")
    with pytest.raises(ValueError, match="mapping"):
        figures.load_labels(bad)


def test_variant_order_is_numeric_and_styles_are_stable_across_figures():
    assert figures.variant_order(["k=16", "k=2", "k=4", "k=1"]) == ["k=1", "k=2", "k=4", "k=16"]
    order = figures.variant_order(["buffer=per", "buffer=her", "buffer=uniform"])
    full = figures.variant_styles(order)
    again = figures.variant_styles(list(reversed(order)))
    assert all(full[v] == again[v] for v in order)


def test_step_ticks_read_in_thousands_and_millions():
    assert [figures.format_steps(v) for v in (0, 500, 250_000, 1_000_000, 1_500_000, 2_500_000_000)] == \
        ["0", "500", "250k", "1M", "1.5M", "2.5B"]


def test_moving_average_over_n_evaluations():
    success = np.array([[0.0, 1.0, 2.0, 3.0], [1.0, 1.0, 1.0, 1.0]])
    smoothed, xs = figures.moving_average(success, np.array([10.0, 20, 30, 40]), 2)
    assert smoothed == pytest.approx(np.array([[0.5, 1.5, 2.5], [1.0, 1.0, 1.0]]))
    assert xs == pytest.approx([20, 30, 40])
    same, _ = figures.moving_average(success, np.arange(4.0), 1)
    assert same is success


def test_caption_says_runs_are_drawn_for_few_seeds_and_a_band_for_more():
    two = {("push", "her"): {"x": np.arange(3.0), "success": np.zeros((2, 3))}}
    five = {("push", "her"): {"x": np.arange(3.0), "success": np.zeros((5, 3))}}
    one = {("push", "her"): {"x": np.arange(3.0), "success": np.zeros((1, 3))}}
    assert "thin lines: each run" in figures.learning_curve_caption(two, "iqr") and \
        "band" not in figures.learning_curve_caption(two, "iqr")
    assert "band: 25–75% of runs" in figures.learning_curve_caption(five, "iqr")
    assert "band: 95% bootstrap CI of the mean" in figures.learning_curve_caption(five, "ci")
    assert "only run" in figures.learning_curve_caption(one, "iqr")
    assert "moving average over 4 evaluations" in figures.learning_curve_caption(five, "iqr", smooth=4)


def test_legend_takes_one_row_when_it_fits_and_columns_otherwise():
    few = figures.LegendPlan(["HER (n = 3)", "HER+PER (n = 3)"], 8.8)
    assert few.ncol == 2 and few.rows == 1
    many = figures.LegendPlan([f"k = {i} (n = 3)" for i in range(30)], 4.4)
    assert many.rows <= 12 and many.ncol >= 3 and many.width > 4.4
    assert figures.coinciding({"a": (np.arange(2.0), np.zeros(2)), "b": (np.arange(2.0), np.zeros(2)),
                               "c": (np.arange(2.0), np.ones(2))}) == [["a", "b"]]


def test_figure_arguments():
    parser = argparse.ArgumentParser()
    add_figure_arguments(parser)
    args = parser.parse_args([])
    assert (args.smooth, args.labels, args.bootstrap_reps) == (1, None, aggregate.DEFAULT_REPS)
    assert parser.parse_args(["--smooth", "5"]).smooth == 5
    for bad in (["--smooth", "0"], ["--smooth", "x"], ["--labels", "/no/such/labels.yaml"], ["--bootstrap-reps", "5"]):
        with pytest.raises(SystemExit):
            parser.parse_args(bad)


# --- the report -----------------------------------------------------------------------------------------------------

def _sweep(root, envs=("fetch_push", "fetch_slide"), buffers=("uniform", "her", "per"), seeds=3, epochs=8):
    rng = np.random.default_rng(0)
    for e, env in enumerate(envs):
        for b, buffer in enumerate(buffers):
            for seed in range(seeds):
                curve = np.clip(np.linspace(0, 0.3 * b + 0.1 * e, epochs) + rng.normal(0, 0.05, epochs), 0, 1)
                make_run(root, f"env={env},buffer={buffer},seed={seed}", list(np.round(curve, 1)), env=env,
                         buffer=buffer, seed=seed, steps_per_epoch=125_000)
    return root


def _not_blank(path) -> bool:
    image = imread(path)[..., :3]
    return image.std() > 0.05 and (image < 0.5).mean() > 0.005  # ink on the page, not one colour


def test_report_writes_every_figure_as_png_and_pdf_and_a_readme(tmp_path):
    sweep = _sweep(tmp_path / "sweep")
    labels = tmp_path / "labels.yaml"
    labels.write_text('fetch_slide: Slide\n"buffer=per": PER\n')
    out = tmp_path / "report"
    written = write_report(load_runs([sweep]), out, "env_steps", "iqr", Final(), [sweep], smooth=2, labels=labels,
                           reps=REPS)
    stems = ("learning_curves", "aggregate_metrics", "performance_profile", "probability_of_improvement",
             "sample_efficiency")
    for stem in stems:
        assert (out / f"{stem}.png") in written and (out / f"{stem}.pdf") in written
        assert _not_blank(out / f"{stem}.png"), stem
        assert (out / f"{stem}.pdf").read_bytes().startswith(b"%PDF") and (out / f"{stem}.pdf").stat().st_size > 5000

    metrics = pd.read_csv(out / "aggregate_metrics.csv").set_index("variant")
    assert list(metrics.index) == ["buffer=her", "buffer=per", "buffer=uniform"]
    assert (metrics.runs == 6).all() and (metrics.envs == 2).all()
    assert list(metrics.display) == ["HER", "PER", "no HER (uniform replay)"]
    for metric in aggregate.METRICS:
        assert (metrics[f"{metric}_low"] <= metrics[metric] + 1e-12).all()
        assert (metrics[metric] <= metrics[f"{metric}_high"] + 1e-12).all()
    improvement = pd.read_csv(out / "probability_of_improvement_ci.csv")
    assert {"p_x_better", "low", "high", "display_x", "display_y"} <= set(improvement.columns)
    assert len(improvement) == 3 * 2 * 3  # 3 ordered pairs x 2 directions x (2 envs + all envs)

    readme = (out / "README.md").read_text()
    assert "--smooth 2" in readme and f"--labels {labels}" in readme and "--bootstrap-reps 2000" in readme
    for stem in stems:
        assert f"![" in readme and f"]({stem}.png)" in readme and f"({stem}.pdf)" in readme
    assert "18 found, 18 included" in readme and "[summary.md](summary.md)" in readme
    assert "Slide" in readme and "| PER |" in readme  # the labels file renames
    assert "### Results per env" in readme and "IQM [95% CI]" in readme  # results.md's table
    assert "### Aggregate metrics over envs" in readme and "Optimality gap" in readme
    assert "moving average over 2 evaluations" in readme


def test_report_with_one_seed_and_left_out_runs(tmp_path):
    sweep = _sweep(tmp_path / "sweep", envs=("bit_flip",), buffers=("uniform", "her"), seeds=1, epochs=2)
    make_run(sweep, "failed", [0.0], buffer="her", seed=5, env="bit_flip", status="failed")
    out = tmp_path / "report"
    write_report(load_runs([sweep]), out, "epoch", "ci", Final(last=1), [sweep], reps=REPS)
    readme = (out / "README.md").read_text()
    assert "3 found, 2 included" in readme and "1 left out (1 failed)" in readme
    assert "1 seed: no CI" in (out / "aggregate_metrics.md").read_text()
    for stem in ("learning_curves", "aggregate_metrics", "performance_profile", "probability_of_improvement",
                 "sample_efficiency"):
        assert _not_blank(out / f"{stem}.png"), stem


def test_report_with_no_completed_run_has_a_readme_and_no_figures(tmp_path):
    make_run(tmp_path / "sweep", "failed", [0.0], status="failed")
    out = tmp_path / "report"
    write_report(load_runs([tmp_path / "sweep"]), out, "env_steps", "iqr", Final(), [tmp_path / "sweep"], reps=REPS)
    assert "nothing to draw" in (out / "README.md").read_text()
    assert not list(out.glob("*.png"))


def test_final_against_a_key_is_drawn_on_a_log_axis_only_for_wide_positive_ranges(tmp_path):
    assert uses_log_axis([1, 2, 4, 8, 16]) and not uses_log_axis([5, 10, 20, 30, 40, 50])
    assert not uses_log_axis([0, 4, 16]) and not uses_log_axis([])
    for k in (1, 4, 16):
        for seed in range(3):
            make_run(tmp_path / "sweep", f"k={k},seed={seed}", [0.0, 0.05 * k + 0.02 * seed], k=k, seed=seed)
    frame = final_against(long_table(load_runs([tmp_path / "sweep"])), "k")
    for band in ("iqr", "ci"):
        written = plot_final_against(frame, "k", tmp_path / f"vs_{band}", band)
        assert [p.suffix for p in written] == [".png", ".pdf"] and _not_blank(written[0])
    again = plot_final_against(frame, "k", tmp_path / "again", "ci")
    assert [p.read_bytes() for p in again] == [p.read_bytes() for p in written]  # no date inside: same bytes


@pytest.mark.parametrize("labels", [
    [f"strategy: {s} (n = 3)" for s in ("episode", "final", "future", "random")],
    ["HER (n = 3)", "HER+PER (n = 3)"],
    [f"k = {k} (n = 3)" for k in (1, 2, 4, 8, 16)],
    [f"buffer=her, strategy=future, k = {i} (n = 3)" for i in range(7)],
    [f"k = {i} (n = 3)" for i in range(30)]])
def test_the_planned_legend_fits_inside_its_figure(labels):
    import matplotlib.pyplot as plt

    plan = figures.LegendPlan(labels, 5.2)
    fig = plt.figure(figsize=(plan.width, 3.0 + plan.extra_height), layout="constrained")
    fig.add_subplot().plot([0, 1])
    legend = plan.draw(fig, [plt.Line2D([], [], marker="o") for _ in labels])
    fig.canvas.draw()
    box, page = legend.get_window_extent(), fig.bbox
    plt.close(fig)
    assert page.x0 <= box.x0 and box.x1 <= page.x1, (box, page)
    assert page.y0 <= box.y0 and box.y1 <= page.y1, (box, page)


def drawn_panel(monkeypatch, curves, **kwargs):
    """The first panel of the learning-curve figure ``curves`` would be saved as."""
    kept = []
    monkeypatch.setattr(figures, "save", lambda fig, stem: kept.append(fig) or [])
    figures.plot_learning_curves(curves, Path("unused"), "env_steps", "iqr", **kwargs)
    return kept[0].axes[0]


def test_runs_band_draws_every_arm_as_centre_and_band_and_final_tests_as_diamonds(monkeypatch):
    """Three seeds of two arms whose runs cross read as one tangle of thin lines: --runs band draws each arm's
    median and 25-75% band instead. Each run's final policy test (run.json final_test) is a hollow diamond at its
    last x, so that a final-test table's measure is seen beside the curves' evaluations."""
    from matplotlib.collections import PolyCollection

    rng = np.random.default_rng(0)
    arms = {("fetch_slide", arm): {"x": np.arange(1, 6) * 1000.0, "success": rng.uniform(0, 1, (3, 5)),
                                   "final_tests": np.array([0.5, np.nan, 0.7]), "final_x": np.array([5e3, 5e3, 4e3])}
            for arm in ("buffer=her", "buffer=per")}
    lines = drawn_panel(monkeypatch, arms)
    assert len([line for line in lines.lines if line.get_linewidth() == 0.8]) == 6  # each run, thin
    assert not [c for c in lines.collections if isinstance(c, PolyCollection)]
    band = drawn_panel(monkeypatch, arms, runs="band")
    assert not [line for line in band.lines if line.get_linewidth() == 0.8]
    assert len([c for c in band.collections if isinstance(c, PolyCollection)]) == 2  # a band per arm
    diamonds = [line for line in band.lines if line.get_marker() == "D"]
    assert len(diamonds) == 2 and [list(d.get_xdata()) for d in diamonds] == [[5e3, 4e3]] * 2
    assert [list(d.get_ydata()) for d in diamonds] == [[0.5, 0.7]] * 2  # the run without a final test has none
    caption = figures.learning_curve_caption(arms, "iqr", runs="band")
    assert "band: 25–75% of runs" in caption and "thin lines" not in caption and "diamond: each run's final" \
        in caption
    assert "diamond" not in figures.learning_curve_caption(
        {key: {"x": c["x"], "success": c["success"]} for key, c in arms.items()}, "iqr")


def test_runs_takes_lines_or_band():
    parser = argparse.ArgumentParser()
    add_figure_arguments(parser)
    assert parser.parse_args(["--runs", "band"]).runs == "band" and parser.parse_args([]).runs == "lines"
    with pytest.raises(SystemExit):
        parser.parse_args(["--runs", "spaghetti"])
