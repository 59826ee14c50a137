# Hindsight goal ranking (Luu & Yoo 2021; seed 001): episodes sampled by (mean pair priority)^alpha (eq. 4), then
# (transition, hindsight goal) pairs within the episode by |delta|^alpha' (eq. 3); IS weights of eq. 5.
# Defaults: seed 001's training setup (alpha = alpha' = 0.6, beta0 = beta0' = 0.4), also the authors' default in
# tunglm2203/hgr baselines/baselines/her/experiment/config.py. Their per-task settings (FetchPush: alpha 0.8,
# beta0 0.5, alpha' 0, global weights; FetchSlide: global weights) are applied by the hgr preset through
# conf/preset_task/hgr.yaml; outside it: `buffer.alpha=0.8 buffer.beta0=0.5 buffer.alpha_pair=0 buffer.weight_norm=global`.
defaults:
  - hgr_schema
  - _self_

name: hgr
size: 1000000
alpha: 0.6
beta0: 0.4
alpha_pair: 0.6
beta0_pair: 0.4
eps: 1.0e-6
# pairs: samples that keep their original goal (1/(1+k) of them) still draw t from a ranked (j, i) pair, carry its
# IS term and update its priority (the authors' replay_buffer.py, _encode_sample); uniform: they draw t uniformly
# and update nothing
original_goal: pairs
# batch: IS weights divided by the batch maximum (seed 001); global: each level by its largest weight over the
# buffer (the authors' global_norm)
weight_norm: batch
