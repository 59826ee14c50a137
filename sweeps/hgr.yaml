# @package _global_
# Question: does ranking episodes and hindsight goals (HGR) beat HER and PER in sample efficiency?
# Source: the HGR presentation (seed 001): HER vs PER vs HGR on Reach, Push and PickAndPlace, 50 gradient steps
# per cycle. The authors' FetchPush setting (alpha 0.8, beta0 0.5, alpha' 0) is one override away:
# buffer.alpha=0.8 buffer.beta0=0.5 buffer.alpha_pair=0.
# Run: python -m herlab +sweep=hgr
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
