# What `python -m herlab` uses: 10 epochs of 10 cycles (baselines' FetchReach epoch), about a minute here.
epochs: 10
cycles: 10
episodes_per_cycle: 2
batches_per_cycle: 40
batch_size: 256
eval_episodes: 10
