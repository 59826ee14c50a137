# Hindsight goal ranking (Luu & Yoo 2021; seed 001): episodes sampled by (mean pair priority)^alpha, then
# (transition, hindsight goal) pairs within the episode by |delta|^alpha'. For FetchPush the authors used
# alpha 0.8, beta0 0.5, alpha' 0: `buffer.alpha=0.8 buffer.beta0=0.5 buffer.alpha_pair=0`.
name: hgr
size: 1000000
alpha: 0.6
beta0: 0.4
alpha_pair: 0.6
beta0_pair: 0.4
eps: 1.0e-6
