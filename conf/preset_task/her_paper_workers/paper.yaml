# The HER paper's Push, Slide and PickAndPlace runs: 8 MPI workers of OpenAI baselines (GUIDE; seed 004 likewise),
# emulated by budget.workers (herlab/README.md, workers): 16 episodes per cycle, gradient steps on 2048 transitions,
# 80 tests.
workers: 8
