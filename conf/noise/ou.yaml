# Ornstein-Uhlenbeck action noise plus a uniform random action with probability 0.3.
defaults:
  - ou_schema
  - _self_

name: ou
sigma: 0.2
theta: 0.15
dt: 0.01
random_eps: 0.3
