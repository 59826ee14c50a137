# Settings of the `strategies` preset (sweeps/strategies.yaml): the HER paper's 8 workers on Push (float32).
# Refines budget=paper only, so another budget on the command line (budget=tiny) skips it; budget.workers=N beats it.
defaults:
  - optional her_paper_workers@budget: ${budget}
