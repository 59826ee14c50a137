# @package _global_
# Question: how many relabeled goals per real one? k in {1, 2, 4, 8, 16} with future (relabel probability k/(1+k)).
# Source: the HER lecture (seed 000), the HER paper's k ablation, on Push.
# Precision: float32 (algo.precision's default): issue 45's registered test did not show bfloat16 equal to it
# (results/precision_check/registered). The old-code runs (results/old_code) trained in bfloat16 with a bfloat16 Q head.
# Run: python -m herlab +sweep=k
# Workers: 8, as the HER paper trained Push (the HER paper's k ablation); conf/preset_task/k.yaml sets budget.workers=8 on budget=paper.
defaults:
  - override /budget: paper

hydra:
  mode: MULTIRUN
  sweep:
    dir: multirun/k/${now:%Y-%m-%d_%H-%M-%S}
  sweeper:
    params:
      env: fetch_push
      buffer: her
      strategy: future
      k: 1,2,4,8,16
      seed: 0,1,2
