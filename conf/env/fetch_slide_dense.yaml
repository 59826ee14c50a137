# gymnasium-robotics FetchSlide with the dense reward: minus the distance to the goal.
name: fetch_slide_dense
id: FetchSlideDense-v4
sparse: false
