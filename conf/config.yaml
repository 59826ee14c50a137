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
