# gymnasium-robotics FetchPickAndPlace with the dense reward: minus the distance to the goal.
name: fetch_pick_and_place_dense
id: FetchPickAndPlaceDense-v4
sparse: false
