# FetchReach under the hgr preset, every buffer (tunglm2203/hgr, baselines/baselines/her/):
epochs: 10  # README.md: `python her.py --env=FetchReach-v1 --n_epochs 10`
cycles: 10  # experiment/config.py line 10: 'n_cycles': 10
batches_per_cycle: 50  # experiment/config.py line 11: 'n_batches': 50
