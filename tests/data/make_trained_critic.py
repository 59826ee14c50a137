"""Write tests/data/fetch_push_critic.pt, the trained critic that test_precision_on_a_trained_critic reads.

    python tests/data/make_trained_critic.py RUN_DIR [--rows 1024]

From a float32 FetchPush run's checkpoint (networks, normalizer, replay buffer): the critic, the target critic and
the target actor (float32 weights), and ``--rows`` transitions drawn from its buffer by the buffer's own sampler
(goals relabeled, rewards recomputed), normalized as the learner sees them. The file records the run folder, its
epochs and commit and this machine's CPU.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import torch as th

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO))

from herlab.algo import to_tensors  # noqa: E402
from herlab.play import load_run  # noqa: E402
from herlab.run_folder import cpu_model  # noqa: E402
from herlab.trainer import build_learner, derive_seeds  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("run_dir", type=Path)
    parser.add_argument("--rows", type=int, default=1024)
    args = parser.parse_args()
    cfg, state = load_run(args.run_dir)
    if cfg.algo.precision != "float32" or cfg.algo.name != "ddpg":
        raise SystemExit(f"{args.run_dir}: a float32 DDPG run is needed, not {cfg.algo.name} {cfg.algo.precision}")
    task, _, buffer, agent = build_learner(cfg, derive_seeds(cfg.seed, cfg.seeding))
    agent.load_state_dict(state["agent"])
    buffer.load_state_dict(state["buffer"])
    buffer.rng = np.random.default_rng(0)
    data = to_tensors([buffer.sample(args.rows)], agent.normalizer)
    model = agent.model
    info = json.loads((args.run_dir / "run.json").read_text())
    th.save({
        "critic": model.critic.q_networks[0].state_dict(),
        "critic_target": model.critic_target.q_networks[0].state_dict(),
        "actor_target": model.actor_target.mu.state_dict(),
        "batch": {"observation": data.observation, "next_observation": data.next_observation, "action": data.action,
                  "reward": data.reward},
        "gamma": model.gamma, "target_bounds": model.target_bounds,
        "source": {"run": args.run_dir.name, "epochs": state["epoch"], "commit": info.get("commit"),
                   "cpu": cpu_model(), "rows": args.rows},
    }, REPO / "tests" / "data" / "fetch_push_critic.pt")


if __name__ == "__main__":
    main()
