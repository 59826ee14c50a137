"""The logger group: TensorBoard event files and offline W&B runs hold the run's epochs, cycles and config;
metrics.csv is unchanged."""

from __future__ import annotations

import json
import sys

import pandas as pd
import pytest
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator
from tensorboard.plugins.hparams import plugin_data_pb2

from herlab.config import ConfigError, LoggerConfig, WandbLoggerConfig
from herlab.logger import TENSORBOARD_DIR, check_logger_config, flat_hparams
from herlab.run_folder import config_hash
from herlab.trainer import train

from conftest import run_cli, typed_cfg

TINY = ["algo=dqn", "env=bit_flip", "env.n_bits=4", "budget=tiny", "budget.epochs=3", "progress=false"]


def read_events(run_dir):
    events = EventAccumulator(str(run_dir / TENSORBOARD_DIR), size_guidance={"scalars": 0})
    events.Reload()
    return events


def logged_run(tmp_path, logger: str):
    """A tiny run (seed 7) trained through the CLI with ``logger``: its folder and its metrics.csv."""
    result = run_cli([*TINY, f"logger={logger}", "seed=7", f"hydra.run.dir={tmp_path}/run"], cwd=tmp_path)
    assert result.returncode == 0, result.stderr[-3000:]
    return tmp_path / "run", pd.read_csv(tmp_path / "run" / "metrics.csv")


def test_tensorboard_holds_every_epoch_cycle_and_the_config(tmp_path):
    run_dir, metrics = logged_run(tmp_path, "tensorboard")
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
    with pytest.raises(ConfigError, match="logger='nope' is not allowed"):
        check_logger_config(LoggerConfig(name="nope"))
    monkeypatch.setitem(sys.modules, "wandb", None)
    with pytest.raises(ConfigError, match=r'logger=wandb needs the wandb package: pip install -e "\.\[wandb\]"'):
        check_logger_config(WandbLoggerConfig())


def test_a_bad_wandb_mode_is_refused():
    with pytest.raises(ConfigError, match="logger.mode='cloud' is not allowed: one of offline, online, disabled"):
        check_logger_config(WandbLoggerConfig(mode="cloud"))


def wandb_records(run_dir):
    """The records of a run's offline W&B file, read as W&B writes it: a 7-byte header (":W&B", magic, version),
    then 32 KiB blocks of chunks, each a 7-byte header (crc32c 4, length 2 little-endian, type 1) and its bytes;
    type 1 is a whole record, 2/3/4 the first, middle and last part of one split across blocks."""
    from wandb.proto import wandb_internal_pb2

    (path,) = (run_dir / "wandb").glob("offline-run-*/run-*.wandb")
    data = path.read_bytes()
    assert data[:4] == b":W&B"
    block, records, pending, pos = 32768, [], b"", 7
    while pos + 7 <= len(data):
        if block - pos % block < 7:  # too little left in the block for a chunk header: padding
            pos += block - pos % block
            continue
        length, kind = int.from_bytes(data[pos + 4:pos + 6], "little"), data[pos + 6]
        pending += data[pos + 7:pos + 7 + length]
        pos += 7 + length
        if kind in (1, 4):
            records.append(wandb_internal_pb2.Record.FromString(pending))
            pending = b""
    return records


def test_wandb_offline_holds_every_epoch_cycle_and_the_config(tmp_path):
    run_dir, metrics = logged_run(tmp_path, "wandb")
    history, summary, config = {}, {}, {}

    def items(updates):  # W&B names an item by key or by nested_key
        return {item.key or "/".join(item.nested_key): json.loads(item.value_json) for item in updates}

    for record in wandb_records(run_dir):
        kind = record.WhichOneof("record_type")
        if kind == "history":  # one row per step: a cycle's values, and the epoch's with its last cycle's
            row = items(record.history.item)
            for key, value in row.items():
                history.setdefault(key, []).append((row["_step"], value))
        elif kind == "summary":
            summary.update(items(record.summary.update))
        elif kind == "run":
            config.update(items(record.run.config.update))
    assert [step for step, _ in history["epoch/success_rate"]] == list(metrics.env_steps)
    assert [value for _, value in history["epoch/success_rate"]] == pytest.approx(list(metrics.success_rate))
    assert [v for _, v in history["epoch/critic_loss"]] == pytest.approx(list(metrics.critic_loss))
    assert len(history["cycle/critic_loss"]) == len(history["cycle/q_mean"]) == 3 * 2  # 3 epochs x 2 cycles
    assert summary["final_success_rate"] == pytest.approx(metrics.success_rate.iloc[-1])
    assert config["seed"] == 7 and config["algo"]["name"] == "dqn" and config["env"]["n_bits"] == 4


def test_hparams_are_flat_scalars():
    flat = flat_hparams({"algo": {"net_arch": [256, 256], "lr": 0.001}, "seed": 3, "n_envs": None, "ok": True})
    assert flat == {"algo.net_arch": "[256, 256]", "algo.lr": 0.001, "seed": 3, "n_envs": "None", "ok": True}
