# What `python -m herlab` uses: baselines' FetchReach epoch (10 cycles of 2 episodes and 40 batches of 256, 20 test
# episodes), 10 epochs of it; about a minute on a fast machine, two on a slow one.
epochs: 10
cycles: 10
episodes_per_cycle: 2
batches_per_cycle: 40
batch_size: 256
eval_episodes: 20
