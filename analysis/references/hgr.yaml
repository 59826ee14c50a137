# Seed 001 (the HGR presentation), its conclusions; its Reach, Push and Pick-and-Place results are figures without
# numbers, and it gives no epochs: the 300 (Push) and 500 (PickAndPlace) epochs of 50 cycles x (2 episodes, 40
# batches), 1 worker, are the authors' repository's, as are the preset's per-task values. It gives no order of HER,
# PER and HGR on Reach.
source: seed 001 (the HGR presentation), Conclusions
rows:
  - env: fetch_push
    variant: {buffer: hgr}
    claim: "significantly reduces training time and the amount of collected experience"
    measure: last
    epochs: 300
    workers: 1
    note: epochs from the authors' repository, not the seed
  - env: fetch_pick_and_place
    variant: {buffer: hgr}
    claim: "significantly reduces training time and the amount of collected experience"
    measure: last
    workers: 1
    epochs: 500
    note: epochs from the authors' repository, not the seed
