# Plain experience replay: transitions replayed with the goal they were collected with.
defaults:
  - uniform_schema
  - _self_

name: uniform
size: 1000000
