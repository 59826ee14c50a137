# Seed 004 (the robot-grasping report), "Experiments" and its Figure 6: DDPG with and without HER on the four Fetch
# tasks, FetchReach in one thread, the others in eight ("each epoch contains 8 episodes"); it gives no number and no
# number of epochs, only the curves and these words.
source: seed 004 (the robot-grasping report), Experiments and Figure 6
rows:
  - env: fetch_reach
    variant: {buffer: her}
    claim: "even though the reaching is only trained in single thread, the agent learned in a epoch"
    measure: last
    workers: 1
  - env: fetch_push
    variant: {buffer: uniform}
    claim: "without using HER, push, slide, and pick & place barely learn nothing in the first epoch"
    measure: last
    workers: 8
  - env: fetch_push
    variant: {buffer: her}
    claim: "by adding HER into DDPG, an obvious rising the learning curve"
    measure: last
    workers: 8
  - env: fetch_slide
    variant: {buffer: uniform}
    claim: "without using HER, push, slide, and pick & place barely learn nothing in the first epoch"
    measure: last
    workers: 8
  - env: fetch_slide
    variant: {buffer: her}
    claim: "sliding task is more difficult to learn than the pushing and pick & place task"
    measure: last
    workers: 8
  - env: fetch_pick_and_place
    variant: {buffer: uniform}
    claim: "without using HER, push, slide, and pick & place barely learn nothing in the first epoch"
    measure: last
    workers: 8
  - env: fetch_pick_and_place
    variant: {buffer: her}
    claim: "the rest tasks are gradually learn something but in a very slow process"
    measure: last
    workers: 8
