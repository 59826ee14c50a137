# Settings of the `per_vs_her` preset (sweeps/per_vs_her.yaml): the HER+PER report's (seed 002) budget.
# Refines budget=paper only, so another budget on the command line (budget=tiny) skips it.
defaults:
  - optional seed_002_budget@budget: ${budget}
