# Settings of the `noise_algo` preset (sweeps/noise_algo.yaml): the HER+PER report's (seed 002) budget.
# Refines budget=paper only, so another budget on the command line (budget=tiny) skips it.
defaults:
  - optional seed_002_budget@budget: ${budget}
