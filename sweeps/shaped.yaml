# @package _global_
# Question: does a shaped (dense) reward help, with or without HER? The HER paper found shaping hurt on Fetch.
# Source: the HER lecture (seed 000), "Reward shaping performance" (Figure 5), on Push.
# Reward: the dense arm's is the seed's -|g - s'_object|^2 (env.dense_reward=squared_distance, set in
# conf/preset_task/shaped/env); env.dense_reward=distance gives gymnasium's FetchPushDense reward, -|g - s'|.
# Precision: float32 (algo.precision's default): issue 45's registered test did not show bfloat16 equal to it
# (results/precision_check/registered). The old-code runs (results/old_code) trained in bfloat16 with a bfloat16 Q head.
# Run: python -m herlab +sweep=shaped
# Workers: 8, as the HER paper trained Push (the HER paper's reward-shaping figure); conf/preset_task/shaped.yaml sets budget.workers=8 on budget=paper.
defaults:
  - override /budget: paper

hydra:
  mode: MULTIRUN
  sweep:
    dir: multirun/shaped/${now:%Y-%m-%d_%H-%M-%S}
  sweeper:
    params:
      env: fetch_push,fetch_push_dense
      buffer: uniform,her
      seed: 0,1,2
