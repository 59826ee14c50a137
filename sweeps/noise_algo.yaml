# @package _global_
# Question: Gaussian or Ornstein-Uhlenbeck exploration noise, with DDPG or TD3?
# Source: the HER+PER report (seed 002), which tried both noise processes with DDPG+HER on Slide.
# Precision: float32 (algo.precision's default).
# Run: python -m herlab +sweep=noise_algo
# Budget: seed 002's, one worker (conf/preset_task/noise_algo.yaml on budget=paper): 200 epochs of 50 cycles x 2 roll-outs of 50 steps (and budget=paper's 40 batches: the seed gives none).
defaults:
  - override /budget: paper

hydra:
  mode: MULTIRUN
  sweep:
    dir: multirun/noise_algo/${now:%Y-%m-%d_%H-%M-%S}
  sweeper:
    params:
      env: fetch_slide
      buffer: her
      noise: gaussian,ou
      algo: ddpg,td3
      seed: 0,1,2
