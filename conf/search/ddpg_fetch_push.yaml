# @package _global_
# Hyperparameter search: DDPG + HER (future) on FetchPush with the HER paper's 8 workers, over the learning rate,
# polyak, the action L2 weight, k, the noise sigma and the per-worker batch size. Each trial is one run (10 epochs,
# 400k env steps, float32) whose objective is its mean test success over its last 3 epochs (objective_epochs).
# Run: python -m herlab +search=ddpg_fetch_push
# The study lives in the sqlite file below: the same command again adds n_trials more trials to it (README, search).
defaults:
  - override /env: fetch_push
  - override /budget: paper
  - override /hydra/sweeper: optuna

budget:
  epochs: 10
  workers: 8
objective_epochs: 3

hydra:
  mode: MULTIRUN
  sweep:
    dir: multirun/search/ddpg_fetch_push/${now:%Y-%m-%d_%H-%M-%S}
  sweeper:
    direction: maximize
    study_name: ddpg_fetch_push
    storage: sqlite:///multirun/search/ddpg_fetch_push.db
    n_trials: 20
    n_jobs: 1  # trials asked at a time: set it to the launcher's parallel jobs (hydra/launcher=joblib)
    sampler:
      seed: 0
    params:
      algo.learning_rate: tag(log, interval(0.0001, 0.003))
      algo.polyak: interval(0.9, 0.99)
      algo.action_l2: interval(0.0, 2.0)
      k: range(1, 9)
      noise.sigma: interval(0.05, 0.5)
      budget.batch_size: choice(128, 256, 512)
