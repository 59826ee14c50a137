# gymnasium-robotics FetchReach with the dense reward: minus the distance to the goal.
name: fetch_reach_dense
id: FetchReachDense-v4
sparse: false
