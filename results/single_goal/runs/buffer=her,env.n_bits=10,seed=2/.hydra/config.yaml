algo:
  name: dqn
  learning_rate: 0.001
  gamma: 0.98
  polyak: 0.95
  net_arch:
  - 256
  clip_obs: 200.0
  norm_clip: 5.0
  norm_eps: 0.01
  normalize: true
  normalizer_update: relabeled
  clip_target: true
  precision: float32
  max_grad_norm: 10.0
buffer:
  name: her
  size: 1000000
strategy:
  name: future
noise:
  name: none
  random_eps: 0.3
env:
  name: bit_flip
  id: BitFlipping
  fixed_goal: true
  n_bits: 10
  max_steps: null
  continuous: null
budget:
  epochs: 50
  cycles: 50
  episodes_per_cycle: 2
  batches_per_cycle: 40
  batch_size: 128
  eval_episodes: 10
  workers: 8
logger:
  name: none
k: 4
seed: 2
seeding: shared
torch_threads: 1
device: auto
progress: false
checkpoint: true
restart: false
n_envs: null
vector_env: sync
objective_epochs: 1
