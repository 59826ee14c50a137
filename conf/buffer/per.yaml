# Prioritized experience replay (Schaul et al. 2015) over stored transitions, with HER relabeling at sample time
# (the HER+PER report, seed 002): P(i) = p_i^alpha / sum p^alpha, p = |delta| + eps, IS weights (N P(i))^-beta.
defaults:
  - per_schema
  - _self_

name: per
size: 1000000
alpha: 0.6
beta0: 0.4
eps: 1.0e-6
# a new transition's priority: max, the largest seen (Schaul et al.; the report's Figure 2); td, its own |delta| with
# the goal it pursued, under the networks that collected it (the report's section 6.1)
new_priority: max
