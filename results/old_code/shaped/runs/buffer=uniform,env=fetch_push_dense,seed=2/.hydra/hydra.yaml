hydra:
  run:
    dir: outputs/${now:%Y-%m-%d}/${now:%H-%M-%S}/${herlab_run_name:${hydra.job.override_dirname},${seed}}
  sweep:
    dir: /work/campaign/shaped
    subdir: ${herlab_run_name:${hydra.job.override_dirname},${seed}}
  launcher:
    _target_: hydra._internal.core_plugins.basic_launcher.BasicLauncher
  sweeper:
    _target_: hydra._internal.core_plugins.basic_sweeper.BasicSweeper
    max_batch_size: null
    params:
      env: fetch_push,fetch_push_dense
      buffer: uniform,her
      seed: 0,1,2
  help:
    app_name: ${hydra.job.name}
    header: '${hydra.help.app_name} is powered by Hydra.

      '
    footer: 'Powered by Hydra (https://hydra.cc)

      Use --hydra-help to view Hydra specific help

      '
    template: '${hydra.help.header}

      == Configuration groups ==

      Compose your configuration from those groups (group=option)


      $APP_CONFIG_GROUPS


      == Config ==

      Override anything in the config (foo.bar=value)


      $CONFIG


      ${hydra.help.footer}

      '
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
    - hydra.sweep.dir=/work/campaign/shaped
    task:
    - env=fetch_push_dense
    - buffer=uniform
    - seed=2
    - +sweep=shaped
    - budget.epochs=10
    - progress=False
    - torch_threads=1
  job:
    name: herlab
    chdir: null
    override_dirname: buffer=uniform,env=fetch_push_dense
    id: '2'
    num: 2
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
    cwd: /work/campaign_c03f58a
    config_sources:
    - path: hydra.conf
      schema: pkg
      provider: hydra
    - path: /work/campaign_c03f58a/conf
      schema: file
      provider: main
    - path: ''
      schema: structured
      provider: schema
    output_dir: /work/campaign/shaped/buffer=uniform,env=fetch_push_dense,seed=2
    choices:
      sweep: shaped
      logger: none
      budget: paper
      env: fetch_push_dense
      strategy: future
      buffer: uniform
      algo: ddpg
      noise: gaussian
      preset_task@_global_: shaped
      preset_task/shaped/env@env: fetch_push_dense
      preset_task/her_paper_precision@algo: paper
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
