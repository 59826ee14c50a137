# Seed 001 (the HGR presentation), its conclusions; its Reach, Push and Pick-and-Place results are figures without
# numbers, and it gives no epochs (the per-task epochs of the hgr preset come from the authors' repository). It
# gives no order of HER, PER and HGR on Reach.
source: seed 001 (the HGR presentation), Conclusions
rows:
  - env: fetch_push
    variant: {buffer: hgr}
    claim: "prioritizing episodes and goals makes sampling even more effective and thus significantly reduces training time and the amount of collected experience"
    measure: last
    workers: 1
  - env: fetch_pick_and_place
    variant: {buffer: hgr}
    claim: "prioritizing episodes and goals makes sampling even more effective and thus significantly reduces training time and the amount of collected experience"
    measure: last
    workers: 1
