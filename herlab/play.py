"""``python -m herlab.play RUN_DIR``: watch a trained policy.

    python -m herlab.play outputs/2026-12-14/10-00-00/seed=0                  # 10 test episodes, success rate
    python -m herlab.play RUN_DIR --episodes 20 --seed 3                       # other episodes
    python -m herlab.play RUN_DIR --episodes 3 --video reach.gif --size 240    # and record them (GIF or MP4)

It loads the run's last checkpoint (the last completed epoch: a run still training can be watched, the checkpoint
is replaced whole after each epoch) into the run's own config (its ``config.yaml``, not today's conf/), runs
deterministic test episodes as the trainer's evaluation does, and prints the success rate, the mean final
distance to the goal (metres for Fetch, wrong bits for bit flipping) and how far the achieved goal moved (the object
on Push, Slide and PickAndPlace: a policy that never touches it scores only the episodes that start solved).
Episodes are played one after another in one env seeded with ``--seed``, so a video shows them in order.

Fetch videos render offscreen through MuJoCo's EGL backend (``MUJOCO_GL=egl``, set here unless you set another);
MP4 needs the ``video`` extra (``pip install -e ".[video]"``: imageio's ffmpeg). Bit flipping frames are drawn
from the state: one row of bits, the goal below it.
"""

from __future__ import annotations

import argparse
import os
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import List, Optional, Sequence

import numpy as np

VIDEO_SUFFIXES = (".gif", ".mp4")
# distance unit -> (moved beyond this counts, the unit of the moved distance, the same in words): 1 cm is a fifth of
# Fetch's 5 cm success radius
MOVED_AT = {"m": (0.01, "m", "more than 1 cm"), "wrong bits": (0.5, "bits", "at least one bit")}


class PlayError(Exception):
    """What herlab.play cannot do, in one line that says what to do instead."""


@dataclass
class PlayResult:
    episodes: int
    success_rate: float
    final_distance: float
    # How far the achieved goal moved from an episode's start to its end (the object on Push, Slide and
    # PickAndPlace, the gripper on Reach, the bits changed for bit flipping): a policy that never touches the
    # object scores exactly the episodes that start solved, and this tells it from one that tries.
    moved: float
    moved_share: float  # the share of episodes in which it moved more than MOVED_AT
    epoch: int  # epochs the checkpoint had trained
    distance_unit: str  # "m" (Fetch) or "wrong bits" (bit flipping)
    frames: Optional[List[np.ndarray]] = None


def parse_args(argv: Optional[Sequence[str]]) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="python -m herlab.play", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("run_dir", type=Path, help="a run folder (with config.yaml and checkpoint.pt)")
    parser.add_argument("--episodes", type=int, default=10, help="test episodes to play (default 10)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the env the episodes are drawn from")
    parser.add_argument("--video", type=Path, help="record the episodes to PATH.gif or PATH.mp4")
    parser.add_argument("--fps", type=int, default=25, help="frames per second of the video (default 25)")
    parser.add_argument("--size", type=int, default=480, help="Fetch frame width and height in pixels (default 480)")
    args = parser.parse_args(argv)
    if args.episodes < 1:
        parser.error(f"--episodes={args.episodes}: give an integer >= 1")
    if not 0 <= args.seed < 2**32:
        parser.error(f"--seed={args.seed}: give an integer in [0, 2^32)")
    if args.fps < 1 or args.size < 16:
        parser.error(f"--fps={args.fps} --size={args.size}: give --fps >= 1 and --size >= 16")
    if args.video is not None and args.video.suffix.lower() not in VIDEO_SUFFIXES:
        parser.error(f"--video={args.video}: the file must end in .gif or .mp4")
    return args


def check_video_writer(path: Path) -> None:
    """Refuse an MP4 before any work when imageio's ffmpeg is missing."""
    if path.suffix.lower() == ".mp4":
        try:
            import imageio_ffmpeg  # noqa: F401
        except ImportError:
            raise PlayError(f"--video={path}: MP4 needs imageio-ffmpeg: pip install -e \".[video]\" (or record a "
                            ".gif, which needs nothing more)") from None


def load_run(run_dir: Path):
    """The run's typed config and its checkpoint's state, or :class:`PlayError` saying what is missing."""
    from omegaconf import OmegaConf

    from herlab.config import ConfigError, from_saved, register
    from herlab.run_folder import CONFIG_COPY
    from herlab.trainer import CHECKPOINT

    register()
    if not run_dir.is_dir():
        raise PlayError(f"{run_dir} is not a folder")
    config_path, checkpoint_path = run_dir / CONFIG_COPY, run_dir / CHECKPOINT
    if not config_path.exists():
        raise PlayError(f"{run_dir} is not a herlab run folder: it has no {CONFIG_COPY}")
    if not checkpoint_path.exists():
        raise PlayError(f"{run_dir} has no {CHECKPOINT}: the run ran with checkpoint=false, or has not finished "
                        "its first epoch yet")
    try:
        cfg = from_saved(OmegaConf.to_container(OmegaConf.load(config_path)))
    except ConfigError as err:
        raise PlayError(f"{config_path}: {err}") from None
    import torch as th

    try:
        # mmap: only the agent's tensors are read, not the replay buffer saved beside them
        state = th.load(checkpoint_path, weights_only=False, mmap=True, map_location="cpu")
    except Exception as err:  # torch raises several types for a damaged file
        raise PlayError(f"{checkpoint_path} cannot be read ({type(err).__name__}: {err})") from None
    if not isinstance(state, dict) or "agent" not in state:
        raise PlayError(f"{checkpoint_path} is not a herlab checkpoint")
    return cfg, state


def bit_frame(state: np.ndarray, goal: np.ndarray, cell: int = 12) -> np.ndarray:
    """An RGB frame of a bit flipping state: its bits in a row (white 1, black 0), the goal's below, a red mark
    over each wrong bit."""
    n = len(state)
    frame = np.full((3 * cell, n * cell, 3), 128, np.uint8)
    for row, bits in ((0, state), (2, goal)):
        values = (np.asarray(bits) > 0.5).astype(np.uint8) * 255
        frame[row * cell:(row + 1) * cell] = np.repeat(values, cell)[None, :, None]
    wrong = np.repeat((np.asarray(state) > 0.5) != (np.asarray(goal) > 0.5), cell)
    frame[cell:2 * cell, wrong] = (200, 30, 30)
    frame[:, ::cell] = 90  # cell borders
    return frame


class FrameRecorder:
    """Wraps one env and keeps a frame after its reset and every step."""

    def __init__(self, env, bit_flipping: bool) -> None:
        import gymnasium as gym

        class Recording(gym.Wrapper):
            def reset(inner, **kwargs):
                obs, info = inner.env.reset(**kwargs)
                self.capture(inner.env, obs)
                return obs, info

            def step(inner, action):
                result = inner.env.step(action)
                self.capture(inner.env, result[0])
                return result

        self.frames: List[np.ndarray] = []
        self.bit_flipping = bit_flipping
        self.env = Recording(env)

    def capture(self, env, obs) -> None:
        if self.bit_flipping:
            self.frames.append(bit_frame(obs["achieved_goal"], obs["desired_goal"]))
        else:
            self.frames.append(np.asarray(env.render()))


def play(run_dir: Path, episodes: int = 10, seed: int = 0, record: bool = False, size: int = 480) -> PlayResult:
    """Play ``episodes`` deterministic test episodes of the run's last checkpoint; ``record`` keeps the frames."""
    cfg, state = load_run(run_dir)
    from herlab.config import BitFlipConfig
    from herlab.trainer import build_learner, collect_episodes, derive_seeds, make_vector_env

    bit_flipping = isinstance(cfg.env, BitFlipConfig)
    task, _, _, agent = build_learner(cfg, derive_seeds(cfg.seed, cfg.seeding))
    agent.load_state_dict(state["agent"])
    recorder = None
    if record:
        make_env = task.make

        def make_recorded(**_):
            nonlocal recorder
            recorder = FrameRecorder(make_env(render_mode="rgb_array", width=size, height=size), bit_flipping)
            return recorder.env

        task.make = make_recorded
    venv = make_vector_env(task, 1, "sync", [seed])
    try:
        if recorder is not None:
            recorder.frames.clear()  # the frame of make_vector_env's own seeding reset
        played = collect_episodes(venv, agent, task, episodes, explore=False)
    finally:
        venv.close()
    unit = "wrong bits" if bit_flipping else "m"

    def distance(a: np.ndarray, b: np.ndarray) -> float:
        return float(np.sum(np.abs(a - b) > 0.5)) if bit_flipping else float(np.linalg.norm(a - b))

    moved = np.array([distance(e.achieved_goal[-1], e.achieved_goal[0]) for e in played])
    return PlayResult(
        episodes=len(played),
        success_rate=float(np.mean([e.success for e in played])),
        final_distance=float(np.mean([distance(e.achieved_goal[-1], e.desired_goal[-1]) for e in played])),
        moved=float(moved.mean()),
        moved_share=float(np.mean(moved > MOVED_AT[unit][0])),
        epoch=int(state["epoch"]),
        distance_unit=unit,
        frames=recorder.frames if recorder is not None else None,
    )


def write_video(frames: Sequence[np.ndarray], path: Path, fps: int) -> None:
    import imageio.v2 as imageio

    path.parent.mkdir(parents=True, exist_ok=True)
    if path.suffix.lower() == ".gif":
        imageio.mimwrite(path, list(frames), duration=1000 / fps, loop=0)
    else:
        imageio.mimwrite(path, list(frames), fps=fps, macro_block_size=1)


def main(argv: Optional[Sequence[str]] = None) -> int:
    args = parse_args(argv)
    try:
        if args.video is not None:
            check_video_writer(args.video)
            # before gymnasium-robotics imports mujoco, which reads it once
            os.environ.setdefault("MUJOCO_GL", "egl")
        try:
            result = play(args.run_dir, args.episodes, args.seed, record=args.video is not None, size=args.size)
        except PlayError:
            raise
        except Exception as err:
            if args.video is None or "GL" not in f"{type(err).__name__}{err}".upper():
                raise
            raise PlayError(
                f"cannot render with MUJOCO_GL={os.environ.get('MUJOCO_GL')} ({type(err).__name__}: {err}). "
                "Offscreen rendering needs EGL (libEGL and a GPU or Mesa driver; on Debian: apt-get install "
                "libegl1 libgl1) or OSMesa (MUJOCO_GL=osmesa, apt-get install libosmesa6)"
            ) from None
    except PlayError as err:
        print(f"herlab.play: {err}", file=sys.stderr)
        return 1
    print(f"{args.run_dir}: checkpoint after epoch {result.epoch}, {result.episodes} test episodes (seed {args.seed})")
    print(f"success rate: {result.success_rate:.3f}")
    print(f"mean final distance to goal: {result.final_distance:.4f} {result.distance_unit}")
    _, unit, beyond = MOVED_AT[result.distance_unit]
    print(f"achieved goal moved from start to end: {result.moved:.4f} {unit} on average, {beyond} in "
          f"{result.moved_share:.0%} of episodes")
    if args.video is not None:
        write_video(result.frames, args.video, args.fps)
        print(f"video: {args.video} ({len(result.frames)} frames)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
