# @package _global_
# Question: does HER help when every episode has the same goal, the case DQN was made for?
# Source: the HER lecture (seed 000), "HER One Goal Performance" (the HER paper's single-goal figure: HER helps even
# with one goal), asked here on bit flipping with DQN, where plain DQN fails beyond a few bits: the goal is all ones
# in every episode (env.fixed_goal=true, SB3's own env). The seed's figure is on Push, Slide and PickAndPlace; there:
# python -m herlab -m env=fetch_push env.fixed_goal=true buffer=uniform,her budget=paper seed=0,1,2
# Precision: float32 (algo.precision's default).
# Run: python -m herlab +sweep=single_goal            (add budget=tiny seed=0 for a smoke test)
defaults:
  - override /algo: dqn
  - override /env: bit_flip
  - override /noise: none
  - override /budget: bitflip

env:
  fixed_goal: true

hydra:
  mode: MULTIRUN
  sweep:
    dir: multirun/single_goal/${now:%Y-%m-%d_%H-%M-%S}
  sweeper:
    params:
      env.n_bits: 10,20,30
      buffer: uniform,her
      seed: 0,1,2
