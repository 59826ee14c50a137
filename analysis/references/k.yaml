# The HER paper's Figure 6 (Andrychowicz et al. 2017, section 4.5), in seed 000: the highest (and the average) test
# success over training for each k with the future strategy, 200 epochs of the paper's schedule with 8 workers
# (budget her_2017). Curves, no table: herlab's reading of the figure and its text.
source: the HER paper's Figure 6 (in seed 000), pushing, future strategy
rows:
  - env: fetch_push
    variant: {k: 1}
    claim: "pushing solved almost perfectly whatever k"
    paraphrase: true
    measure: highest
    epochs: 200
    workers: 8
  - env: fetch_push
    variant: {k: 2}
    claim: "pushing solved almost perfectly whatever k"
    paraphrase: true
    measure: highest
    epochs: 200
    workers: 8
  - env: fetch_push
    variant: {k: 4}
    claim: "k = 4 or 8 best"
    paraphrase: true
    measure: highest
    epochs: 200
    workers: 8
  - env: fetch_push
    variant: {k: 8}
    claim: "k = 4 or 8 best"
    paraphrase: true
    measure: highest
    epochs: 200
    workers: 8
  - env: fetch_push
    variant: {k: 16}
    claim: "k above 8 does worse (too little real-goal data in a batch)"
    paraphrase: true
    measure: highest
    epochs: 200
    workers: 8
