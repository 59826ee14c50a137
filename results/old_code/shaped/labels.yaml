# display names for the shaped report (python -m analysis ... --labels results/shaped/labels.yaml)
buffer=uniform: DDPG alone
buffer=her: DDPG + HER
fetch_push: "FetchPush, sparse −1/0"
fetch_push_dense: "FetchPush, shaped −‖g − s′_object‖²"
