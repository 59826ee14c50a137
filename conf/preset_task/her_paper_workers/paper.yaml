# The HER paper's Push runs: 8 MPI workers of OpenAI baselines (GUIDE; seed 004 likewise), emulated by
# budget.workers (herlab/README.md, workers): 16 episodes per cycle, gradient steps on 2048 transitions, 160 test
# episodes an epoch. 30 epochs, past Push's plateau with HER (as her_vs_ddpg's Push, whose runs these presets'
# arms of the same config are), and the final policy over 50 test episodes after the last epoch.
workers: 8
epochs: 30
final_test_episodes: 50
