"""Presets in sweeps/: each names its question and seed, composes, and runs with budget=tiny and one seed."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra

from conftest import CONF, REPO, run_cli

PRESETS = sorted(p.stem for p in (REPO / "sweeps").glob("*.yaml"))
EXPECTED = {"her_vs_ddpg", "strategies", "k", "per_vs_her", "hgr", "bitflip", "shaped", "noise_algo", "ci_tiny"}


def sweep_params(name: str, overrides=()) -> dict:
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose(config_name="config", overrides=[f"+sweep={name}", *overrides], return_hydra_config=True)
    return dict(cfg.hydra.sweeper.params), cfg


def test_every_preset_is_there():
    assert set(PRESETS) == EXPECTED


@pytest.mark.parametrize("name", PRESETS)
def test_preset_names_its_question_and_source(name):
    head = (REPO / "sweeps" / f"{name}.yaml").read_text().split("\n")[:8]
    text = "\n".join(head)
    assert text.startswith("# @package _global_")
    assert "# Question:" in text and "# Source:" in text and "seed 00" in text


@pytest.mark.parametrize("name", PRESETS)
def test_preset_composes_as_a_multirun(name):
    params, cfg = sweep_params(name)
    assert cfg.hydra.mode.name == "MULTIRUN" and params
    assert "seed" in params or name == "ci_tiny"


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
