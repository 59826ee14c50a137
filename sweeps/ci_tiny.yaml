# @package _global_
# Question: does every algorithm run with every relabeling buffer and every strategy? (What CI runs; learns nothing.)
# Source: the algorithms, buffers and strategies of seeds 000 to 004, each run once on bit flipping (seed 000), the
# one task all three algorithms act in (continuous actions for ddpg/td3, discrete for dqn). buffer=uniform relabels
# no goal, so it takes no strategy: its three runs are the preset ci_tiny_uniform (CI runs both).
# Precision: float32 (algo.precision's default).
# Run: python -m herlab +sweep=ci_tiny hydra/launcher=joblib
defaults:
  - override /env: bit_flip
  - override /noise: none
  - override /budget: tiny

env:
  n_bits: 5

hydra:
  mode: MULTIRUN
  sweep:
    dir: multirun/ci_tiny/${now:%Y-%m-%d_%H-%M-%S}
  sweeper:
    params:
      algo: ddpg,td3,dqn
      buffer: her,per,hgr
      strategy: final,future,episode,random
      seed: 0
