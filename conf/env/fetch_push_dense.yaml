# gymnasium-robotics FetchPush with the dense reward: minus the distance to the goal.
name: fetch_push_dense
id: FetchPushDense-v4
sparse: false
