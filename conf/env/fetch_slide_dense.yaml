# gymnasium-robotics FetchSlide with the dense reward: minus the distance to the goal.
defaults:
  - fetch_schema
  - _self_

name: fetch_slide_dense
id: FetchSlideDense-v4
sparse: false
