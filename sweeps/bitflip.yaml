# @package _global_
# Question: how far does plain replay get on bit flipping as n grows, and does HER keep solving it up to 50 bits?
# Source: the HER lecture (seed 000), the bit-flipping example (DQN, random goal per episode, episode length n).
# Precision: float32 (algo.precision's default).
# Run: python -m herlab +sweep=bitflip
defaults:
  - override /algo: dqn
  - override /env: bit_flip
  - override /noise: none
  - override /budget: bitflip

hydra:
  mode: MULTIRUN
  sweep:
    dir: multirun/bitflip/${now:%Y-%m-%d_%H-%M-%S}
  sweeper:
    params:
      env.n_bits: 5,10,20,30,40,50
      buffer: uniform,her
      seed: 0,1,2
