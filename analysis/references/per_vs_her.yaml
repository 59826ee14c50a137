# Seed 002's Table 1, as the report gives it (section 5.4): "The model was evaluated for 50 episodes with 50
# timestamps per episodes", after 200 epochs of 50 cycles x 2 roll-outs (section 6.1), on the gym v1 tasks (herlab
# runs gymnasium-robotics' v4: the same 5 cm threshold, MuJoCo bindings and simulator version differ). The seed names
# no worker count: 1 is herlab's inference from its schedule (2 roll-outs a cycle, one worker's baselines default),
# marked `inferred`. Nor does it say how many runs each cell averages, nor k, gamma, the batches per cycle and their
# size, PER's alpha and beta, or the buffer's size.
source: seed 002 (the HER+PER report), Table 1
rows:
  - env: fetch_slide
    variant: {buffer: her, seeding: shared}
    value: 0.315
    measure: final_test
    epochs: 200
    workers: 1
    inferred: [workers]
    task: FetchSlide-v1
  - env: fetch_slide
    variant: {buffer: per, seeding: shared}
    value: 0.426
    measure: final_test
    epochs: 200
    workers: 1
    inferred: [workers]
    task: FetchSlide-v1
  - env: fetch_slide
    variant: {buffer: per, seeding: independent}
    value: 0.40
    measure: final_test
    epochs: 200
    workers: 1
    inferred: [workers]
    task: FetchSlide-v1
  - env: fetch_pick_and_place
    variant: {buffer: her, seeding: shared}
    value: 0.776
    measure: final_test
    epochs: 200
    workers: 1
    inferred: [workers]
    task: FetchPickAndPlace-v1
  - env: fetch_pick_and_place
    variant: {buffer: per, seeding: shared}
    value: 0.778
    measure: final_test
    epochs: 200
    workers: 1
    inferred: [workers]
    task: FetchPickAndPlace-v1
