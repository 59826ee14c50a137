# The HER paper's Figure 6 (Andrychowicz et al. 2017, section 4.5), which seed 000 shows ("Choosing different
# goals", "Sampling goals differently"): the highest (and the average) test success over training for each
# strategy and k, on pushing, sliding and pick-and-place, 200 epochs of the paper's schedule with 8 workers (budget
# her_2017). It gives curves, no table: the rows below are herlab's reading of the figure and its text.
source: the HER paper's Figure 6 (in seed 000), pushing
rows:
  - env: fetch_push
    variant: {strategy: future}
    claim: "solves pushing almost perfectly, whatever k; future with k = 4 or 8 is the best strategy"
    paraphrase: true
    measure: highest
    epochs: 200
    workers: 8
    task: the paper's pushing (7 cm threshold, initial states at the goal discarded)
  - env: fetch_push
    variant: {strategy: episode}
    claim: "every strategy but random solves pushing almost perfectly"
    paraphrase: true
    measure: highest
    epochs: 200
    workers: 8
    task: the paper's pushing (7 cm threshold, initial states at the goal discarded)
  - env: fetch_push
    variant: {strategy: final}
    claim: "every strategy but random solves pushing almost perfectly"
    paraphrase: true
    measure: highest
    epochs: 200
    workers: 8
    task: the paper's pushing (7 cm threshold, initial states at the goal discarded)
  - env: fetch_push
    variant: {strategy: random}
    claim: "random is the one strategy that does not solve pushing"
    paraphrase: true
    measure: highest
    epochs: 200
    workers: 8
    task: the paper's pushing (7 cm threshold, initial states at the goal discarded)
