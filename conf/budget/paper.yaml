# The HER paper's schedule per worker (OpenAI baselines): 50 cycles x (2 episodes, 40 batches of 256), 10 test episodes.
epochs: 50
cycles: 50
episodes_per_cycle: 2
batches_per_cycle: 40
batch_size: 256
eval_episodes: 10
