# gymnasium-robotics FetchPush, sparse reward: -1 until the goal is within 0.05, then 0.
name: fetch_push
id: FetchPush-v4
sparse: true
