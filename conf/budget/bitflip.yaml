# Bit flipping with DQN, the HER paper's schedule: an epoch is 50 cycles, each of 16 episodes and then 40 gradient
# steps on minibatches of 128, the target network updated after every cycle (polyak 0.95). Read, as the paper's robot
# runs were, as 8 workers of 2 episodes whose 128-transition batches are averaged (budget.workers): 16 episodes per
# cycle, steps on 8 x 128 transitions, 8 x 10 test episodes per epoch. The single-process reading is
# budget.workers=1 budget.episodes_per_cycle=16 budget.eval_episodes=80 (steps on 128 transitions).
# Epochs: the paper does not state them for its bit-flipping figure. 50 here, because 50 bits is the slowest n: a
# DQN + HER run on 50 bits (seed 0) stays at 0.00 test success through epoch 11, reaches 0.93 at epoch 35 and 1.00
# at epoch 40 (results/bitflip_probe/README.md); 10 epochs, this budget's earlier length, leave 50 bits at 0.00 and
# 40 bits at 0.28-0.39 (results/bitflip: all 36 runs of the preset at 50 epochs, HER 1.00 at every n).
epochs: 50
cycles: 50
episodes_per_cycle: 2
batches_per_cycle: 40
batch_size: 128
eval_episodes: 10
workers: 8
