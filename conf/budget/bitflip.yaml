# Bit flipping with DQN, the HER paper's schedule: an epoch is 50 cycles, each of 16 episodes and then 40 gradient
# steps on minibatches of 128, the target network updated after every cycle (polyak 0.95). Read, as the paper's robot
# runs were, as 8 workers of 2 episodes whose 128-transition batches are averaged (budget.workers): 16 episodes per
# cycle, steps on 8 x 128 transitions, 8 x 10 test episodes per epoch. The single-process reading is
# budget.workers=1 budget.episodes_per_cycle=16 budget.eval_episodes=80 (steps on 128 transitions).
epochs: 10
cycles: 50
episodes_per_cycle: 2
batches_per_cycle: 40
batch_size: 128
eval_episodes: 10
workers: 8
