# @package _global_
# Question: does ranking episodes and hindsight goals (HGR) beat HER and PER in sample efficiency?
# Source: the HGR presentation (seed 001): HER vs PER vs HGR on Reach, Push and PickAndPlace; each task with the
# HGR authors' settings (github.com/tunglm2203/hgr, baselines/baselines/her/experiment/config.py and README.md).
# Per task, conf/preset_task/hgr.yaml refines budget=hgr (epochs, cycles, batches per cycle, for all three buffers)
# and buffer=hgr (alpha, beta0, alpha', weight_norm; FetchPush 0.8, 0.5, 0, global). The command line beats both.
# Precision: float32 (algo.precision's default).
# Run: python -m herlab +sweep=hgr   (FetchSlide too: python -m herlab +sweep=hgr hydra.sweeper.params.env=fetch_slide)
defaults:
  - override /budget: hgr

hydra:
  mode: MULTIRUN
  sweep:
    dir: multirun/hgr/${now:%Y-%m-%d_%H-%M-%S}
  sweeper:
    params:
      env: fetch_reach,fetch_push,fetch_pick_and_place
      buffer: her,per,hgr
      seed: 0,1,2
