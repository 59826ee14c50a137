# Seed 000's "Reward Shaping Performance", the HER paper's Figure 5: DDPG and DDPG + HER with the shaped reward
# -|g - s'_object|^2 on pushing, sliding and pick-and-place; learning curves over 200 epochs of the paper's schedule
# with 8 workers (budget her_2017), a 7 cm success threshold, initial states already at the goal discarded
# (gymnasium's FetchPush: 5 cm, none discarded, so its chance level is 6.7%).
source: seed 000, Figure 5 (the HER paper's), the shaped reward
rows:
  - env: fetch_push_dense
    variant: {buffer: her}
    claim: "Both algorithms fail on all tasks."
    measure: last
    epochs: 200
    workers: 8
    task: the paper's pushing (7 cm threshold, initial states at the goal discarded)
  - env: fetch_push_dense
    variant: {buffer: uniform}
    claim: "Both algorithms fail on all tasks."
    measure: last
    epochs: 200
    workers: 8
    task: the paper's pushing (7 cm threshold, initial states at the goal discarded)
