# gymnasium-robotics FetchReach, sparse reward: -1 until the goal is within 0.05, then 0.
defaults:
  - fetch_schema
  - _self_

name: fetch_reach
id: FetchReach-v4
sparse: true
