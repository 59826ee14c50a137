# FetchPush under the hgr preset, every buffer (tunglm2203/hgr, baselines/baselines/her/):
epochs: 300  # README.md: `python her.py --env=FetchPush-v1 --n_epochs=300`
cycles: 50  # experiment/config.py line 65: 'n_cycles': 50
batches_per_cycle: 40  # experiment/config.py line 66: 'n_batches': 40
