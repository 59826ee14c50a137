"""herlab.play: a trained run's policy, played from its checkpoint, with GIF and MP4 videos."""

from __future__ import annotations

import fcntl
import os
import subprocess
import sys

import imageio.v2 as imageio
import numpy as np
import pytest
import torch as th
from omegaconf import OmegaConf

from herlab.config import from_saved
from herlab.play import bit_frame, play
from herlab.trainer import Trainer, collect_episodes, make_vector_env

from conftest import run_cli


def run_play(args, cwd):
    env = dict(os.environ, OMP_NUM_THREADS="1")
    return subprocess.run([sys.executable, "-m", "herlab.play", *map(str, args)], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=300)


@pytest.fixture(scope="module")
def reach_run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("play") / "reach"
    result = run_cli(["budget=tiny", "env=fetch_reach", f"hydra.run.dir={folder}"], cwd=folder.parent)
    assert result.returncode == 0, result.stderr[-3000:]
    return folder


@pytest.fixture(scope="module")
def bit_flip_run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("play") / "bits"
    result = run_cli(["algo=dqn", "env=bit_flip", "env.n_bits=4", "budget=tiny", "budget.epochs=3",
                      f"hydra.run.dir={folder}"], cwd=folder.parent)
    assert result.returncode == 0, result.stderr[-3000:]
    return folder


def direct_evaluation(run_dir, episodes, seed):
    """The trainer's own restore path: a Trainer of the run's config, loaded with the whole checkpoint, evaluated
    on one env seeded like herlab.play's."""
    cfg = from_saved(OmegaConf.to_container(OmegaConf.load(run_dir / "config.yaml")))
    trainer = Trainer(cfg)
    trainer.load_state_dict(th.load(run_dir / "checkpoint.pt", weights_only=False))
    venv = make_vector_env(trainer.task, 1, "sync", [seed])
    played = collect_episodes(venv, trainer.agent, trainer.task, episodes, explore=False)
    venv.close()
    trainer.close()
    return played


def test_success_rate_and_distance_match_a_direct_evaluation(bit_flip_run):
    result = play(bit_flip_run, episodes=40, seed=5)
    played = direct_evaluation(bit_flip_run, 40, 5)
    assert result.success_rate == np.mean([e.success for e in played])
    assert 0.0 < result.success_rate < 1.0  # a half-trained policy: the comparison means something
    wrong_bits = np.mean([np.sum(e.achieved_goal[-1] != e.desired_goal[-1]) for e in played])
    assert result.final_distance == pytest.approx(wrong_bits)
    flipped = np.array([np.sum(e.achieved_goal[-1] != e.achieved_goal[0]) for e in played])
    assert result.moved == pytest.approx(flipped.mean()) and result.moved > 0
    assert result.moved_share == np.mean(flipped >= 1)
    assert result.epoch == 3 and result.distance_unit == "wrong bits"
    cli = run_play([bit_flip_run, "--episodes", 40, "--seed", 5], cwd=bit_flip_run)
    assert cli.returncode == 0, cli.stderr
    assert f"success rate: {result.success_rate:.3f}" in cli.stdout
    assert "checkpoint after epoch 3" in cli.stdout
    assert f"{result.moved:.4f} bits on average, at least one bit in {result.moved_share:.0%} of" in cli.stdout


@pytest.mark.parametrize("suffix", [".gif", ".mp4"])
def test_fetch_video_has_every_frame_and_they_are_not_blank(reach_run, tmp_path, suffix):
    video = tmp_path / f"reach{suffix}"
    result = run_play([reach_run, "--episodes", 2, "--video", video, "--size", 96], cwd=tmp_path)
    assert result.returncode == 0, result.stderr[-3000:]
    assert "success rate:" in result.stdout and f"video: {video} (102 frames)" in result.stdout
    assert "m on average, more than 1 cm in 100% of episodes" in result.stdout  # Reach's gripper moves every time
    frames = np.asarray(imageio.mimread(video))[..., :3]
    assert frames.shape == (102, 96, 96, 3)  # 2 episodes x (the reset + 50 steps)
    assert 20 < frames.mean() < 235 and frames.std() > 20  # a rendered scene, not a black or white image
    assert np.abs(np.diff(frames.astype(float), axis=0)).mean() > 0.1  # the arm moves: frames differ


def test_bit_flipping_video_draws_the_state_and_goal(bit_flip_run, tmp_path):
    video = tmp_path / "bits.gif"
    result = run_play([bit_flip_run, "--episodes", 3, "--video", video], cwd=tmp_path)
    assert result.returncode == 0, result.stderr[-3000:]
    frames = np.asarray(imageio.mimread(video))[..., :3]
    assert frames.shape[1:] == (36, 48, 3) and len(frames) >= 6  # 4 bits, episodes of 1-4 steps
    frame = bit_frame(np.array([1, 0, 1, 1.0]), np.array([1, 1, 1, 0.0]))
    assert tuple(frame[6, 6 + 12]) == (0, 0, 0) and tuple(frame[6, 6]) == (255, 255, 255)  # state row
    assert tuple(frame[18, 6 + 12]) == (200, 30, 30) and tuple(frame[18, 6]) == (128, 128, 128)  # wrong bit 1 marked
    assert tuple(frame[30, 6 + 3 * 12]) == (0, 0, 0)  # goal row


def test_a_run_still_training_can_be_played(bit_flip_run):
    """The trainer holds run.lock while it trains; play only reads the last checkpoint and does not wait for it."""
    with open(bit_flip_run / "run.lock", "a+") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        result = run_play([bit_flip_run, "--episodes", 2], cwd=bit_flip_run)
    assert result.returncode == 0, result.stderr


def test_a_folder_without_checkpoint_is_refused(tmp_path):
    folder = tmp_path / "nockpt"
    trained = run_cli(["algo=dqn", "env=bit_flip", "env.n_bits=3", "budget=tiny", "checkpoint=false",
                       f"hydra.run.dir={folder}"], cwd=tmp_path)
    assert trained.returncode == 0, trained.stderr[-3000:]
    result = run_play([folder], cwd=tmp_path)
    assert result.returncode == 1
    assert "has no checkpoint.pt" in result.stderr and "checkpoint=false" in result.stderr
    assert "Traceback" not in result.stderr
    result = run_play([tmp_path], cwd=tmp_path)
    assert result.returncode == 1 and "not a herlab run folder" in result.stderr


def test_bad_arguments_are_refused_before_any_work(tmp_path):
    result = run_play([tmp_path, "--video", tmp_path / "out.avi"], cwd=tmp_path)
    assert result.returncode == 2 and "must end in .gif or .mp4" in result.stderr
    result = run_play([tmp_path, "--episodes", 0], cwd=tmp_path)
    assert result.returncode == 2 and "--episodes=0" in result.stderr
    assert not (tmp_path / "out.avi").exists()
