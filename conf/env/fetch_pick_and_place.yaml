# gymnasium-robotics FetchPickAndPlace, sparse reward: -1 until the goal is within 0.05, then 0.
defaults:
  - fetch_schema
  - _self_

name: fetch_pick_and_place
id: FetchPickAndPlace-v4
sparse: true
fixed_goal: false  # true: one goal for every episode, drawn by reset(seed=fixed_goal_seed)
fixed_goal_seed: 0
