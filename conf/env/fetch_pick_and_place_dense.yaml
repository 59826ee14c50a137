# gymnasium-robotics FetchPickAndPlace with the dense reward: minus the distance to the goal.
defaults:
  - fetch_schema
  - _self_

name: fetch_pick_and_place_dense
id: FetchPickAndPlaceDense-v4
sparse: false
