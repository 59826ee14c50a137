# No action noise; random_eps is still the probability of a uniform random action (epsilon for DQN).
defaults:
  - none_schema
  - _self_

name: none
random_eps: 0.3
