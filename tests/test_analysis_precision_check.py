"""analysis.precision_check: the registered bfloat16 equality test's verdict, on hand-built runs with known answers."""

from __future__ import annotations

import numpy as np
import pytest
import yaml

from analysis.precision_check import Verdict, difference_interval, epochs_to, main

from test_analysis import make_run


def arm_runs(root, precision, curves):
    for seed, curve in enumerate(curves):
        folder = make_run(root, f"{precision}-{seed}", list(curve), seed=seed)
        config = yaml.safe_load((folder / ".hydra" / "config.yaml").read_text())
        config["algo"]["precision"] = precision
        (folder / ".hydra" / "config.yaml").write_text(yaml.safe_dump(config))


def verdict(tmp_path, float32, bfloat16, *args):
    arm_runs(tmp_path / "runs", "float32", float32)
    arm_runs(tmp_path / "runs", "bfloat16", bfloat16)
    code = main([str(tmp_path / "runs"), "--epochs", str(len(float32[0])), *args])
    return code, (tmp_path / "verdict.md").read_text() if code == 0 else ""


def test_epochs_to_a_threshold_count_from_one_and_censor_at_budget_plus_one():
    assert epochs_to(np.array([0.1, 0.5, 0.9]), 0.5) == 2
    assert epochs_to(np.array([0.1, 0.49999999999999994, 0.9]), 0.5) == 2  # a mean at 0.5 in floating point
    assert epochs_to(np.array([0.1, 0.2, 0.3]), 0.9) == 4


def test_the_interval_of_constant_arms_is_their_difference():
    low, high = difference_interval(np.full(5, 0.4), np.full(5, 0.43))
    assert low == pytest.approx(0.03) and high == pytest.approx(0.03)
    # resampled apart: the spread of both arms widens it; the same seed gives the same interval
    x, y = np.array([0.2, 0.4, 0.6, 0.8, 0.5]), np.array([0.5, 0.5, 0.5, 0.5, 0.5])
    assert difference_interval(x, y) == difference_interval(x, y)
    low, high = difference_interval(x, y)
    assert low < 0.0 < high and high - low > 0.2


def test_arms_that_learn_alike_are_equal(tmp_path):
    curve = [0.1, 0.3, 0.6, 0.8, 0.95]
    float32 = [np.array(curve) + d for d in (0.0, 0.01, -0.01, 0.02, 0.0)]
    bfloat16 = [np.array(curve) + d for d in (0.01, 0.0, 0.0, -0.01, 0.01)]
    code, text = verdict(tmp_path, float32, bfloat16)
    assert code == 0 and "**Verdict: equal.**" in text
    assert "Median epochs to 0.5: float32 3, bfloat16 3" in text and "Median epochs to 0.9: float32 5" in text


def test_a_slower_arm_is_not_equal_even_when_its_mean_is_close(tmp_path):
    float32 = [np.array([0.0, 0.5, 0.9, 0.9, 0.9, 0.9])] * 5
    bfloat16 = [np.array([0.3, 0.6, 0.7, 0.8, 0.9, 0.8])] * 5  # the same mean; 0.9 two epochs later
    code, text = verdict(tmp_path, float32, bfloat16)
    assert "D = bfloat16 − float32 = +0.000" in text and "inside ±0.05" in text
    assert "Median epochs to 0.9: float32 3, bfloat16 5" in text and "**Verdict: not equal.**" in text


def test_a_wide_interval_asks_for_more_seeds_then_decides_at_ten(tmp_path):
    rng = np.random.default_rng(0)
    spread = [np.full(4, v) for v in (0.1, 0.9, 0.2, 0.8, 0.5)]
    code, text = verdict(tmp_path, spread, [c + rng.normal(0, 0.01) for c in spread])
    assert code == 0 and "**Verdict: add seeds.**" in text
    ten = [np.full(4, v) for v in (0.1, 0.9, 0.2, 0.8, 0.5) * 2]
    code, text = verdict(tmp_path / "ten", ten, [c + 0.01 for c in ten])
    assert "**Verdict: not equal.**" in text  # as wide at 10 seeds: decided, not shown equal


def test_seeds_added_by_the_rule_decide_only_at_ten_and_five_narrow_seeds_decide_alone(tmp_path):
    """The registered rule decides at 5 seeds an arm or, where their interval is too wide, at 10: with seeds 5-9
    partly run there is no verdict yet, and runs beyond what decided (an 11th seed, or a 6th after a narrow 5)
    change nothing."""
    wide = [np.full(4, v) for v in (0.1, 0.9, 0.2, 0.8, 0.5)]
    six = wide + [np.full(4, 0.5)]
    code, text = verdict(tmp_path, six, [c + 0.02 for c in six])
    assert code == 0 and "**Verdict: none yet: the interval on seeds 0-4 was wider than the margin, so the test " \
        "decides on 10 seeds an arm (6 so far).**" in text
    assert "| float32 | 0, 1, 2, 3, 4, 5 |" in text and "On seeds 0-4 the interval was [" in text
    # however narrow the interval on 6 seeds, it decides nothing once seeds were added
    pending = Verdict(difference=0.0, interval=(-0.02, 0.02), medians={0.5: {"float32": 3, "bfloat16": 3}},
                      seeds={"float32": list(range(6)), "bfloat16": list(range(6))}, margin=0.05, epochs=4,
                      first_interval=(-0.08, 0.03))
    assert pending.decision.startswith("none yet") and pending.interval_inside
    eleven = wide * 2 + [np.full(4, 0.0)]  # the 11th seed of float32 would move D by 0.05
    code, text = verdict(tmp_path / "eleven", eleven, [c + 0.01 for c in wide * 2] + [np.full(4, 0.9)])
    assert "| float32 | 0, 1, 2, 3, 4, 5, 6, 7, 8, 9 |" in text and "D = bfloat16 − float32 = +0.010" in text
    assert "**Verdict: not equal.**" in text  # as wide at 10 seeds: decided, not equal
    narrow = [np.array([0.1, 0.3, 0.6, 0.8])] * 5
    code, text = verdict(tmp_path / "narrow", narrow + [np.full(4, 0.0)], narrow + [np.full(4, 1.0)])
    assert "| float32 | 0, 1, 2, 3, 4 |" in text and "**Verdict: equal.**" in text  # decided on the first 5


def test_fewer_than_five_seeds_an_arm_decide_nothing(tmp_path):
    curve = np.array([0.1, 0.5, 0.9])
    code, text = verdict(tmp_path, [curve] * 4, [curve] * 5)
    assert code == 0 and "**Verdict: none yet: fewer than 5 seeds in an arm.**" in text


def test_bad_input_is_refused_before_a_verdict_is_written(tmp_path, capsys):
    arm_runs(tmp_path / "runs", "float32", [np.array([0.1, 0.2])])
    assert main([str(tmp_path / "runs"), "--epochs", "2"]) == 2
    assert "no bfloat16 run" in capsys.readouterr().err
    arm_runs(tmp_path / "runs", "bfloat16", [np.array([0.1, 0.2])])
    assert main([str(tmp_path / "runs"), "--epochs", "3"]) == 2
    assert "fewer than --epochs=3" in capsys.readouterr().err
    assert main([str(tmp_path / "nowhere")]) == 2
    assert not (tmp_path / "verdict.md").exists()
