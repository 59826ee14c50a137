# Hindsight experience replay: a fraction 1 - 1/(1+k) of sampled transitions gets a goal from the strategy.
defaults:
  - her_schema
  - _self_

name: her
size: 1000000
