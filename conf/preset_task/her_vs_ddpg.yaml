# Per-task settings of the `her_vs_ddpg` preset (sweeps/her_vs_ddpg.yaml): the robot-grasping report's workers.
# Source: seed 004, "Experiments": "FetchReach are non-parallel trained ... Others are trained in eight threads"
# (8 parallel workers of OpenAI baselines' HER code, emulated here by budget.workers; herlab/README.md, workers).
# It refines budget=paper for every buffer of a task, so uniform and her differ only in the buffer; another budget
# on the command line (budget=tiny) skips it, and budget.workers=N beats it.
defaults:
  - optional her_vs_ddpg/budget@budget: ${budget}_${env}
