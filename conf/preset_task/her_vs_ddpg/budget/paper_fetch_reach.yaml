# FetchReach in one worker (seed 004: "FetchReach are non-parallel trained"), 10 epochs: it is solved within 2-3.
# The final policy over 50 test episodes after the last epoch (run.json final_test), as every her_vs_ddpg task.
workers: 1
epochs: 10
final_test_episodes: 50
