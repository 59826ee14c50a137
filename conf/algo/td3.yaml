# TD3 (Fujimoto et al. 2018) with the DDPG+HER defaults: twin critics, target smoothing, delayed actor.
defaults:
  - td3_schema
  - _self_

name: td3
policy_delay: 2
target_policy_noise: 0.2
target_noise_clip: 0.5
