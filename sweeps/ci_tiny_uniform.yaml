# @package _global_
# Question: does every algorithm run with plain (uniform) replay? (CI runs it beside ci_tiny; learns nothing.)
# Source: the DDPG-without-HER baseline of seeds 000 and 004, on 5-bit flipping (seed 000) for all three algorithms.
# Precision: float32 (algo.precision's default).
# Run: python -m herlab +sweep=ci_tiny_uniform hydra/launcher=joblib
defaults:
  - override /env: bit_flip
  - override /noise: none
  - override /budget: tiny
  - override /buffer: uniform

env:
  n_bits: 5

hydra:
  mode: MULTIRUN
  sweep:
    dir: multirun/ci_tiny_uniform/${now:%Y-%m-%d_%H-%M-%S}
  sweeper:
    params:
      algo: ddpg,td3,dqn
      seed: 0
