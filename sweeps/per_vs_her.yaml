# @package _global_
# Question: does prioritized replay help HER on Slide and PickAndPlace, and does seeding env/numpy/torch with one
# seed or with independent seeds change the result?
# Source: the HER+PER report (seed 002), Table 1 and section 5.3.
# Precision: float32 (algo.precision's default).
# Run: python -m herlab +sweep=per_vs_her
# Budget: seed 002's, one worker (conf/preset_task/per_vs_her.yaml on budget=paper): 200 epochs of 50 cycles x 2 roll-outs of 50 steps (and budget=paper's 40 batches: the seed gives none).
defaults:
  - override /budget: paper

hydra:
  mode: MULTIRUN
  sweep:
    dir: multirun/per_vs_her/${now:%Y-%m-%d_%H-%M-%S}
  sweeper:
    params:
      env: fetch_slide,fetch_pick_and_place
      buffer: her,per
      seeding: shared,independent
      seed: 0,1,2
