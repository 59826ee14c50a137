# Bit flipping with DQN (seed 000): 50 epochs of 10 cycles x (2 episodes, 40 batches of 128), 50 test episodes.
epochs: 50
cycles: 10
episodes_per_cycle: 2
batches_per_cycle: 40
batch_size: 128
eval_episodes: 50
