# The HGR authors' schedule (seed 001): the paper schedule with 50 gradient steps per cycle.
epochs: 50
cycles: 50
episodes_per_cycle: 2
batches_per_cycle: 50
batch_size: 256
eval_episodes: 10
