# herlab's default experiment: DDPG + HER (future, k = 4) on FetchReach, seed 0.
# Each group below is one folder of conf/ and one module of herlab/.
defaults:
  - herlab_schema
  - noise: gaussian
  - algo: ddpg
  - buffer: her
  - strategy: future
  - env: fetch_reach
  - budget: default
  - logger: none
  # a sweep preset's per-task settings, conf/preset_task/<preset>.yaml (hgr, her_vs_ddpg, strategies, k, shaped,
  # per_vs_her, noise_algo); nothing without one
  - optional preset_task@_global_: ${oc.select:sweep,none}
  - _self_

k: 4
seed: 0
seeding: shared
torch_threads: null  # null: all cores when one run trains at a time, cores / jobs with hydra/launcher=joblib
device: auto  # auto: CUDA when torch sees a GPU, else cpu; or cpu, cuda, cuda:N
checkpoint: true
n_envs: null  # null: one env per episode of a cycle (budget.workers x budget.episodes_per_cycle)
vector_env: sync
progress: true
objective_epochs: 1  # what a run returns to an optimizing sweeper: mean test success of its last N epochs

hydra:
  help:
    app_name: herlab
    # The user's groups and options only: Hydra's own listing ($APP_CONFIG_GROUPS) would add every option's schema
    # (ddpg_schema, ...) and the presets' plumbing (preset_task/...). tests/test_config.py keeps this list equal to
    # conf/ and sweeps/.
    template: |-
      herlab: goal-conditioned RL with hindsight experience replay (README.md; every key: conf/README.md).

      == Config groups (group=option) ==
      algo: ddpg, dqn, td3
      buffer: her, hgr, per, uniform
      strategy: episode, final, future, random
      noise: gaussian, none, ou
      env: bit_flip, fetch_pick_and_place, fetch_pick_and_place_dense, fetch_push, fetch_push_dense, fetch_reach, fetch_reach_dense, fetch_slide, fetch_slide_dense
      budget: bitflip, default, her_2017, hgr, paper, tiny
      logger: none, tensorboard, wandb
      +search: ddpg_fetch_push
      +sweep: bitflip, ci_tiny, ci_tiny_uniform, her_vs_ddpg, hgr, k, noise_algo, per_vs_her, shaped, single_goal, strategies

      == Config ==
      Override anything in the config (foo.bar=value)

      $CONFIG

      Hydra's own options: python -m herlab --hydra-help
  callbacks:
    sweep_summary:
      _target_: herlab.callbacks.SweepSummary
  job:
    name: herlab  # the job log is herlab.log
    config:
      override_dirname:
        kv_sep: "="
        item_sep: ","
        # the seed is appended by herlab_run_name, so it is always in the folder name; keys that never change results
        # (herlab.config.NON_RESULT_KEYS) stay out of it, so that `restart=true` or `torch_threads=2` on a sweep's
        # command line finds the runs it had, instead of new folders
        exclude_keys: [seed, sweep, progress, torch_threads, checkpoint, vector_env, restart, logger, device,
                       objective_epochs]
  run:
    dir: outputs/${now:%Y-%m-%d}/${now:%H-%M-%S}/${herlab_run_name:${hydra.job.override_dirname},${seed}}
  sweep:
    dir: multirun/${now:%Y-%m-%d}/${now:%H-%M-%S}
    subdir: ${herlab_run_name:${hydra.job.override_dirname},${seed}}
