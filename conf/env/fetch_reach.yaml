# gymnasium-robotics FetchReach, sparse reward: -1 until the goal is within 0.05, then 0.
name: fetch_reach
id: FetchReach-v4
sparse: true
