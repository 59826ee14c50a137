# OpenAI baselines' HER defaults (Plappert et al. 2018, the code of the HER paper), per worker: an epoch is 50 cycles
# (n_cycles) x (2 episodes (rollout_batch_size), then 40 batches (n_batches) of 256 (batch_size)), and 20 test
# episodes (n_test_rollouts 10 x rollout_batch_size 2). 50 epochs is baselines' default n_epochs for one worker.
# This is not the 2017 HER paper's own schedule (budget=her_2017: 200 epochs, 8 workers, batches of 128).
epochs: 50
cycles: 50
episodes_per_cycle: 2
batches_per_cycle: 40
batch_size: 256
eval_episodes: 20
