# FetchPickAndPlace under the hgr preset, every buffer (tunglm2203/hgr, baselines/baselines/her/):
epochs: 500  # README.md: `python her.py --env=FetchPickAndPlace-v1 --n_epochs=500 --demo_file=...`
cycles: 50  # experiment/config.py line 39: 'n_cycles': 50 (the README's prose says 20; the code runs 50)
batches_per_cycle: 40  # experiment/config.py line 40: 'n_batches': 40
