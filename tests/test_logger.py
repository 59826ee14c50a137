"""The logger group: TensorBoard event files hold the run's epochs, cycles and config; metrics.csv is unchanged."""

from __future__ import annotations

import sys

import pandas as pd
import pytest
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator
from tensorboard.plugins.hparams import plugin_data_pb2

from herlab.config import ConfigError, LoggerConfig
from herlab.logger import TENSORBOARD_DIR, check_logger_config, flat_hparams
from herlab.run_folder import config_hash
from herlab.trainer import train

from conftest import run_cli, typed_cfg

TINY = ["algo=dqn", "env=bit_flip", "env.n_bits=4", "budget=tiny", "budget.epochs=3", "progress=false"]


def read_events(run_dir):
    events = EventAccumulator(str(run_dir / TENSORBOARD_DIR), size_guidance={"scalars": 0})
    events.Reload()
    return events


def test_tensorboard_holds_every_epoch_cycle_and_the_config(tmp_path):
    result = run_cli([*TINY, "logger=tensorboard", "seed=7", f"hydra.run.dir={tmp_path}/run"], cwd=tmp_path)
    assert result.returncode == 0, result.stderr[-3000:]
    run_dir = tmp_path / "run"
    metrics = pd.read_csv(run_dir / "metrics.csv")
    events = read_events(run_dir)
    success = events.Scalars("epoch/success_rate")
    assert [e.step for e in success] == list(metrics.env_steps)
    assert [e.value for e in success] == pytest.approx(list(metrics.success_rate))
    assert [e.value for e in events.Scalars("epoch/critic_loss")] == pytest.approx(list(metrics.critic_loss))
    cycles = events.Scalars("cycle/critic_loss")
    assert len(cycles) == 3 * 2  # 3 epochs x 2 cycles, each after its gradient steps
    assert len(events.Scalars("cycle/q_mean")) == 6
    assert [e.step for e in cycles] == sorted(e.step for e in cycles)
    # the config as hparams, with the final success rate as their metric
    start = plugin_data_pb2.HParamsPluginData.FromString(
        events.PluginTagToContent("hparams")["_hparams_/session_start_info"]).session_start_info
    assert start.hparams["seed"].number_value == 7 and start.hparams["algo.name"].string_value == "dqn"
    assert start.hparams["env.n_bits"].number_value == 4
    final = events.Scalars("hparam/final_success_rate")
    assert final[-1].value == pytest.approx(metrics.success_rate.iloc[-1])


def test_logger_changes_neither_the_hash_nor_the_results(tmp_path):
    plain, logged = typed_cfg(TINY), typed_cfg([*TINY, "logger=tensorboard"])
    assert config_hash(plain) == config_hash(logged)
    train(plain, tmp_path / "plain")
    train(logged, tmp_path / "logged")
    a, b = (pd.read_csv(tmp_path / name / "metrics.csv") for name in ("plain", "logged"))
    pd.testing.assert_frame_equal(a.drop(columns="wall_s"), b.drop(columns="wall_s"))
    assert not (tmp_path / "plain" / TENSORBOARD_DIR).exists() and (tmp_path / "logged" / TENSORBOARD_DIR).exists()


def test_a_missing_tensorboard_is_refused_before_any_work(monkeypatch):
    monkeypatch.setitem(sys.modules, "tensorboard", None)  # import tensorboard now raises ImportError
    with pytest.raises(ConfigError, match=r'pip install -e "\.\[tensorboard\]"'):
        check_logger_config(LoggerConfig(name="tensorboard"))
    with pytest.raises(ConfigError, match="logger='wandb' is not allowed"):
        check_logger_config(LoggerConfig(name="wandb"))


def test_hparams_are_flat_scalars():
    flat = flat_hparams({"algo": {"net_arch": [256, 256], "lr": 0.001}, "seed": 3, "n_envs": None, "ok": True})
    assert flat == {"algo.net_arch": "[256, 256]", "algo.lr": 0.001, "seed": 3, "n_envs": "None", "ok": True}
