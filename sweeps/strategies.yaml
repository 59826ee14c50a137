# @package _global_
# Question: which goal strategy works best: final, future, episode or random?
# Source: the HER lecture (seed 000), "Choosing different goals" (the HER paper's strategy comparison), on Push.
# Precision: float32 (algo.precision's default): issue 45's registered test did not show bfloat16 equal to it
# (results/precision_check/registered). The old-code runs (results/old_code) trained in bfloat16 with a bfloat16 Q head.
# Run: python -m herlab +sweep=strategies
# Workers: 8, as the HER paper trained Push (the HER paper's strategy comparison); conf/preset_task/strategies.yaml sets budget.workers=8 on budget=paper.
defaults:
  - override /budget: paper

hydra:
  mode: MULTIRUN
  sweep:
    dir: multirun/strategies/${now:%Y-%m-%d_%H-%M-%S}
  sweeper:
    params:
      env: fetch_push
      buffer: her
      strategy: final,future,episode,random
      seed: 0,1,2
