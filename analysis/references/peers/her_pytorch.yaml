# A peer's values, not a seed's: an independent PyTorch reproduction of OpenAI baselines' HER (DDPG + HER, future,
# k = 4, baselines' schedule: 50 cycles x 2 episodes per worker, 40 batches of 256, 10 test episodes per worker,
# success at an episode's last step), whose README publishes its learning curves as one figure: the median over 5
# seeds. It gives no numbers, so these are herlab's reading of that figure (figures/results.png at commit fff9994),
# by the pixel positions of the median line against the axes' grid lines: the first evaluation at or above each
# threshold, to about one epoch. The figure's x axis counts from 0 (its first test, after one epoch of training, is
# drawn at 0); `epochs_to` counts epochs trained, from 1, as herlab's tables do: the figure's x + 1.
# Its tasks are gym's v1 (gym 0.12.5, mujoco-py 1.50), herlab's gymnasium-robotics v4 (the same tasks, a newer
# MuJoCo binding). Workers are the README's mpirun -np; PickAndPlace ran 16, herlab's her_vs_ddpg 8, so compare its
# env steps, not its epochs. FetchReach ran 10 cycles an epoch (--n-cycles=10), a fifth of herlab's epoch.
source: "TianhongDai/hindsight-experience-replay, README 'Training Performance' (figures/results.png, commit fff9994): median of 5 seeds, read off the figure by herlab"
rows:
  - env: fetch_reach
    variant: {buffer: her}
    task: FetchReach-v1
    workers: 1
    cycles: 10
    epochs: 50
    seeds: 5
    epochs_to: {0.5: 3, 0.9: 4}
  - env: fetch_push
    variant: {buffer: her}
    task: FetchPush-v1
    workers: 8
    epochs: 50
    seeds: 5
    epochs_to: {0.5: 13, 0.9: 17}
    note: "about 0.99 from epoch 22 on"
  - env: fetch_pick_and_place
    variant: {buffer: her}
    task: FetchPickAndPlace-v1
    workers: 16
    epochs: 50
    seeds: 5
    epochs_to: {0.5: 13, 0.9: 37}
    note: "0.93 at epoch 49"
  - env: fetch_slide
    variant: {buffer: her}
    task: FetchSlide-v1
    workers: 8
    epochs: 200
    seeds: 5
    epochs_to: {0.5: 35, 0.9: null}
    note: "never 0.9: a plateau near 0.7 from about epoch 112"
