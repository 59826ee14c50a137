# gymnasium-robotics FetchPush with the dense reward: minus the distance to the goal.
defaults:
  - fetch_schema
  - _self_

name: fetch_push_dense
id: FetchPushDense-v4
sparse: false
