# Seed 004 (the robot-grasping report), "Experiments" and its Figure 6: DDPG with and without HER on the four Fetch
# tasks, FetchReach in one thread, the others in eight ("each epoch contains 8 episodes"); it gives no number and no
# number of epochs, only the curves and these words.
source: seed 004 (the robot-grasping report), Experiments and Figure 6
rows:
  - env: fetch_reach
    variant: {buffer: her}
    claim: "the agent learned in a epoch"
    measure: last
    workers: 1
  - env: fetch_push
    variant: {buffer: uniform}
    claim: "barely learn nothing in the first epoch"
    measure: last
    workers: 8
  - env: fetch_push
    variant: {buffer: her}
    claim: "an obvious rising the learning curve"
    measure: last
    workers: 8
  - env: fetch_slide
    variant: {buffer: uniform}
    claim: "barely learn nothing in the first epoch"
    measure: last
    workers: 8
  - env: fetch_slide
    variant: {buffer: her}
    claim: "sliding task is more difficult to learn"
    measure: last
    workers: 8
  - env: fetch_pick_and_place
    variant: {buffer: uniform}
    claim: "barely learn nothing in the first epoch"
    measure: last
    workers: 8
  - env: fetch_pick_and_place
    variant: {buffer: her}
    claim: "gradually learn something but in a very slow process"
    measure: last
    workers: 8
