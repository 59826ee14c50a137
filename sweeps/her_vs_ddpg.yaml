# @package _global_
# Question: does hindsight relabeling make DDPG learn the Fetch tasks from sparse rewards at all?
# Source: the robot-grasping report (seed 004): DDPG vs DDPG+HER on Reach, Push, Slide and PickAndPlace.
# Workers: 8 for Push, Slide and PickAndPlace, 1 for Reach, as seed 004 trained them (conf/preset_task/her_vs_ddpg.yaml).
# Precision: float32 (algo.precision's default): issue 45's registered test did not show bfloat16 equal to it
# (results/precision_check/registered). The old-code runs (results/old_code) trained in bfloat16 with a bfloat16 Q head.
# Run: python -m herlab +sweep=her_vs_ddpg            (add budget=tiny seed=0 for a smoke test)
defaults:
  - override /budget: paper

hydra:
  mode: MULTIRUN
  sweep:
    dir: multirun/her_vs_ddpg/${now:%Y-%m-%d_%H-%M-%S}
  sweeper:
    params:
      env: fetch_reach,fetch_push,fetch_slide,fetch_pick_and_place
      buffer: uniform,her
      seed: 0,1,2
