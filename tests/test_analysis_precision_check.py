"""analysis.precision_check: the registered bfloat16 equality test's verdict, on hand-built runs with known answers."""

from __future__ import annotations

import numpy as np
import pytest
import yaml

from analysis.precision_check import difference_interval, epochs_to, main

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
