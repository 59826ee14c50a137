# The HGR authors' schedule (seed 001's code, a fork of baselines: tunglm2203/hgr) before per-task settings: the
# baselines schedule with 50 gradient steps per cycle and baselines' 20 test episodes per epoch. Under +sweep=hgr,
# conf/preset_task/hgr/budget/ sets each Fetch task's epochs, cycles and batches from their code.
epochs: 50
cycles: 50
episodes_per_cycle: 2
batches_per_cycle: 50
batch_size: 256
eval_episodes: 20
