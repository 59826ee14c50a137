# DDPG as in OpenAI baselines HER (Andrychowicz et al. 2017): 3x256 ReLU, Adam 1e-3, gamma 0.98, polyak 0.95.
defaults:
  - ddpg_schema
  - _self_

name: ddpg
