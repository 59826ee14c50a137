# Gaussian action noise (sigma 0.2) plus a uniform random action with probability 0.3 (baselines HER).
defaults:
  - gaussian_schema
  - _self_

name: gaussian
sigma: 0.2
random_eps: 0.3
