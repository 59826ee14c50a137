# gymnasium-robotics FetchPickAndPlace, sparse reward: -1 until the goal is within 0.05, then 0.
name: fetch_pick_and_place
id: FetchPickAndPlace-v4
sparse: true
