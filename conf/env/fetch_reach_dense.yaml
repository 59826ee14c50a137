# gymnasium-robotics FetchReach with the dense reward: minus the distance to the goal.
defaults:
  - fetch_schema
  - _self_

name: fetch_reach_dense
id: FetchReachDense-v4
sparse: false
fixed_goal: false  # true: one goal for every episode, drawn by reset(seed=fixed_goal_seed)
fixed_goal_seed: 0
