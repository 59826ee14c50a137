# @package _global_
# DQN for discrete actions (bit flipping, HER paper): one hidden layer of 256, epsilon-greedy exploration.
# Discrete actions take no action noise, so algo=dqn selects noise=none (noise.random_eps is the epsilon); this file
# is in the global package so that its defaults list can choose the noise option.
defaults:
  - dqn_schema@algo
  - override /noise: none
  - _self_

algo:
  name: dqn
  net_arch: [256]
