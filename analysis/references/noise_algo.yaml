# Seed 002 (the HER+PER report), section 3: it trains DDPG + HER on FetchSlide (200 epochs, 1 worker) and says it
# experiments with both noises; it reports no result of that comparison. TD3 is herlab's arm, not the seed's.
source: seed 002 (the HER+PER report), section 3
rows:
  - env: fetch_slide
    variant: {algo: ddpg, noise: gaussian}
    claim: "we experiment with Gaussian and Ornstein–Uhlenbeck ... noise terms"
    measure: last
    epochs: 200
    workers: 1
    task: FetchSlide-v1
  - env: fetch_slide
    variant: {algo: ddpg, noise: ou}
    claim: "we experiment with Gaussian and Ornstein–Uhlenbeck ... noise terms"
    measure: last
    epochs: 200
    workers: 1
    task: FetchSlide-v1
