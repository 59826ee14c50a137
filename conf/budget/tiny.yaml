# For CI and tests: a whole run in seconds. Learns nothing.
epochs: 2
cycles: 2
episodes_per_cycle: 1
batches_per_cycle: 4
batch_size: 32
eval_episodes: 2
