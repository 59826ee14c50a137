"""How fast N FetchPush envs step with random actions, three ways, in one command (env stepping alone: no policy,
no buffer, no updates):

    python benchmarks/env_stepping.py                 # 16 envs (the 8-worker schedule's), 600 steps each, 2 rounds
    python benchmarks/env_stepping.py --envs 16 --steps 600 --rounds 3 --processes 2

- ``sync``: gymnasium's SyncVectorEnv, every env in this process (herlab's ``vector_env=sync``);
- ``async``: gymnasium's AsyncVectorEnv, one subprocess per env (herlab's ``vector_env=async``);
- ``pool``: a minimal pool of ``--processes`` subprocesses, each stepping its share of the envs in a loop and
  sending back their observations in one message. herlab has no such vector env: this row measures what one
  would gain over the other two before anyone writes it.

Each round runs the three once, in the same process, so machine drift shows in every row alike; the table shows
the median over rounds (each round's value is printed as it comes) and the ratio to ``sync``. Run it with nothing else on the machine: the point is how the
envs share the cores.
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import os
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import gymnasium as gym  # noqa: E402
import gymnasium_robotics  # noqa: E402
import numpy as np  # noqa: E402

from throughput import ENV_ID, interleaved_medians  # noqa: E402

KINDS = ("sync", "async", "pool")
EPISODE = 50  # FetchPush's time limit: every env is reset together after it, as herlab's collection does


def _pool_worker(connection, seeds) -> None:
    gym.register_envs(gymnasium_robotics)
    envs = [gym.make(ENV_ID) for _ in seeds]
    for env, seed in zip(envs, seeds):
        env.reset(seed=seed)
    while True:
        command, actions = connection.recv()
        if command == "step":
            connection.send(np.stack([env.step(a)[0]["observation"] for env, a in zip(envs, actions)]))
        elif command == "reset":
            connection.send(np.stack([env.reset()[0]["observation"] for env in envs]))
        else:
            connection.close()
            return


class Pool:
    """``processes`` subprocesses stepping ``n_envs`` envs between them, each its contiguous share."""

    def __init__(self, n_envs: int, processes: int) -> None:
        context = mp.get_context("forkserver")
        self.shares = np.array_split(np.arange(n_envs), processes)
        self.connections, self.processes = [], []
        for share in self.shares:
            ours, theirs = context.Pipe()
            process = context.Process(target=_pool_worker, args=(theirs, [int(i) for i in share]), daemon=True)
            process.start()
            self.connections.append(ours)
            self.processes.append(process)

    def _all(self, command: str, actions=None) -> np.ndarray:
        for connection, share in zip(self.connections, self.shares):
            connection.send((command, None if actions is None else actions[share]))
        return np.concatenate([connection.recv() for connection in self.connections])

    def step(self, actions: np.ndarray) -> np.ndarray:
        return self._all("step", actions)

    def reset(self) -> np.ndarray:
        return self._all("reset")

    def close(self) -> None:
        for connection in self.connections:
            connection.send(("close", None))
        for process in self.processes:
            process.join()


def steps_per_second(kind: str, n_envs: int, steps: int, processes: int) -> float:
    if kind == "pool":
        venv = Pool(n_envs, processes)
        venv.reset()
    else:
        vector_class = gym.vector.SyncVectorEnv if kind == "sync" else gym.vector.AsyncVectorEnv
        venv = vector_class(
            [lambda: gym.make(ENV_ID)] * n_envs, copy=False, autoreset_mode=gym.vector.AutoresetMode.DISABLED
        )
        venv.reset(seed=list(range(n_envs)))
    rng = np.random.default_rng(0)
    start = time.perf_counter()
    for t in range(steps):
        venv.step(rng.uniform(-1.0, 1.0, (n_envs, 4)).astype(np.float32))
        if t % EPISODE == EPISODE - 1:
            venv.reset()
    rate = n_envs * steps / (time.perf_counter() - start)
    venv.close()
    return rate


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--envs", type=int, default=16)
    parser.add_argument("--steps", type=int, default=600, help="steps of every env per run")
    parser.add_argument("--rounds", type=int, default=2)
    parser.add_argument("--processes", type=int, default=os.cpu_count() or 1, help="the pool's subprocesses")
    args = parser.parse_args()
    gym.register_envs(gymnasium_robotics)
    runs = {kind: lambda k=kind: steps_per_second(k, args.envs, args.steps, args.processes) for kind in KINDS}
    median = interleaved_medians(runs, args.rounds)
    print(f"\n{args.envs} x {ENV_ID}, {args.steps} steps each, {os.cpu_count()} cores; pool: {args.processes} processes")
    print("| stepping | env steps/s (median) | ratio to sync |")
    print("| --- | ---: | ---: |")
    for kind, value in median.items():
        print(f"| {kind} | {value:.0f} | {value / median['sync']:.2f}x |")


if __name__ == "__main__":
    main()
