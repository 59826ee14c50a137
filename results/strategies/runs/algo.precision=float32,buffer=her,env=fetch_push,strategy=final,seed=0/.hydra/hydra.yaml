hydra:
  run:
    dir: outputs/${now:%Y-%m-%d}/${now:%H-%M-%S}/${herlab_run_name:${hydra.job.override_dirname},${seed}}
  sweep:
    dir: strategies
    subdir: ${herlab_run_name:${hydra.job.override_dirname},${seed}}
  launcher:
    _target_: hydra._internal.core_plugins.basic_launcher.BasicLauncher
  sweeper:
    _target_: hydra._internal.core_plugins.basic_sweeper.BasicSweeper
    max_batch_size: null
    params:
      env: fetch_push
      buffer: her
      strategy: final,future,episode,random
      seed: 0,1,2
  help:
    app_name: herlab
    header: '${hydra.help.app_name} is powered by Hydra.

      '
    footer: 'Powered by Hydra (https://hydra.cc)

      Use --hydra-help to view Hydra specific help

      '
    template: 'herlab: goal-conditioned RL with hindsight experience replay (README.md;
      every key: conf/README.md).


      == Config groups (group=option) ==

      algo: ddpg, dqn, td3

      buffer: her, hgr, per, uniform

      strategy: episode, final, future, random

      noise: gaussian, none, ou

      env: bit_flip, fetch_pick_and_place, fetch_pick_and_place_dense, fetch_push,
      fetch_push_dense, fetch_reach, fetch_reach_dense, fetch_slide, fetch_slide_dense

      budget: bitflip, default, her_2017, hgr, paper, tiny

      logger: none, tensorboard, wandb

      +search: ddpg_fetch_push

      +sweep: bitflip, ci_tiny, ci_tiny_uniform, her_vs_ddpg, hgr, k, noise_algo,
      per_vs_her, shaped, single_goal, strategies


      == Config ==

      Override anything in the config (foo.bar=value)


      $CONFIG


      Hydra''s own options: python -m herlab --hydra-help'
  hydra_help:
    template: 'Hydra (${hydra.runtime.version})

      See https://hydra.cc for more info.


      == Flags ==

      $FLAGS_HELP


      == Configuration groups ==

      Compose your configuration from those groups (For example, append hydra/job_logging=disabled
      to command line)


      $HYDRA_CONFIG_GROUPS


      Use ''--cfg hydra'' to Show the Hydra config.

      '
    hydra_help: ???
  hydra_logging:
    version: 1
    formatters:
      simple:
        format: '[%(asctime)s][HYDRA] %(message)s'
    handlers:
      console:
        class: logging.StreamHandler
        formatter: simple
        stream: ext://sys.stdout
    root:
      level: INFO
      handlers:
      - console
    loggers:
      logging_example:
        level: DEBUG
    disable_existing_loggers: false
  job_logging:
    version: 1
    formatters:
      simple:
        format: '[%(asctime)s][%(name)s][%(levelname)s] - %(message)s'
    handlers:
      console:
        class: logging.StreamHandler
        formatter: simple
        stream: ext://sys.stdout
      file:
        class: logging.FileHandler
        formatter: simple
        filename: ${hydra.runtime.output_dir}/${hydra.job.name}.log
    root:
      level: INFO
      handlers:
      - console
      - file
    disable_existing_loggers: false
  env: {}
  mode: MULTIRUN
  searchpath: []
  callbacks:
    sweep_summary:
      _target_: herlab.callbacks.SweepSummary
  output_subdir: .hydra
  overrides:
    hydra:
    - hydra.job.config.override_dirname.exclude_keys=[seed,sweep,budget.epochs,progress,torch_threads,checkpoint,vector_env,restart,logger,device,objective_epochs]
    - hydra.sweep.dir=strategies
    task:
    - env=fetch_push
    - buffer=her
    - strategy=final
    - seed=0
    - +sweep=strategies
    - algo.precision=float32
    - progress=False
    - torch_threads=1
  job:
    name: herlab
    chdir: null
    override_dirname: algo.precision=float32,buffer=her,env=fetch_push,strategy=final
    id: '0'
    num: 0
    config_name: config
    env_set: {}
    env_copy: []
    config:
      override_dirname:
        kv_sep: '='
        item_sep: ','
        exclude_keys:
        - seed
        - sweep
        - budget.epochs
        - progress
        - torch_threads
        - checkpoint
        - vector_env
        - restart
        - logger
        - device
        - objective_epochs
  runtime:
    version: 1.3.8
    version_base: '1.3'
    cwd: /work/campaign
    config_sources:
    - path: hydra.conf
      schema: pkg
      provider: hydra
    - path: /work/src-46/conf
      schema: file
      provider: main
    - path: ''
      schema: structured
      provider: schema
    output_dir: /work/campaign/strategies/algo.precision=float32,buffer=her,env=fetch_push,strategy=final,seed=0
    choices:
      sweep: strategies
      logger: none
      budget: paper
      env: fetch_push
      strategy: final
      buffer: her
      algo: ddpg
      noise: gaussian
      preset_task@_global_: strategies
      preset_task/her_paper_workers@budget: paper
      hydra/env: default
      hydra/callbacks: null
      hydra/job_logging: default
      hydra/hydra_logging: default
      hydra/hydra_help: default
      hydra/help: default
      hydra/sweeper: basic
      hydra/launcher: basic
      hydra/output: default
  verbose: false
