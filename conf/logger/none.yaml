# metrics.csv only (every run writes it, whatever the logger)
defaults:
  - none_schema
  - _self_

name: none
