algo:
  name: ddpg
  learning_rate: 0.001
  gamma: 0.98
  polyak: 0.95
  net_arch:
  - 256
  - 256
  - 256
  clip_obs: 200.0
  norm_clip: 5.0
  norm_eps: 0.01
  normalize: true
  normalizer_update: relabeled
  clip_target: true
  precision: float32
  action_l2: 1.0
  update_order: simultaneous
  init: xavier
buffer:
  name: her
  size: 1000000
  overwrite: random
strategy:
  name: final
noise:
  name: gaussian
  random_eps: 0.3
  sigma: 0.2
env:
  name: fetch_push
  id: FetchPush-v4
  fixed_goal: false
  sparse: true
  dense_reward: distance
  fixed_goal_seed: 0
budget:
  epochs: 30
  cycles: 50
  episodes_per_cycle: 2
  batches_per_cycle: 40
  batch_size: 256
  eval_episodes: 20
  workers: 8
  final_test_episodes: 50
logger:
  name: none
k: 4
seed: 0
seeding: shared
torch_threads: 1
device: auto
progress: false
checkpoint: true
restart: 'false'
n_envs: null
vector_env: sync
objective_epochs: 1
