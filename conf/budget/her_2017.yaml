# The 2017 HER paper's schedule (Andrychowicz et al., appendix; the seeds' figures 000 and 004 come from it), for
# Push, Slide and PickAndPlace: 8 workers (MPI), each collecting 2 episodes per cycle, 50 cycles an epoch, 40 batches
# of 128 per worker per cycle, 200 epochs, 10 test episodes per worker. The paper's networks were smaller than
# baselines' 3 x 256 (3 x 64 in its appendix): set algo.net_arch=[64,64,64] to follow it there too.
epochs: 200
cycles: 50
episodes_per_cycle: 2
batches_per_cycle: 40
batch_size: 128
eval_episodes: 10
workers: 8
