# TensorBoard event files under the run folder's tensorboard/: every epoch's metrics row, every cycle's losses and
# Q values, and the run's config as hparams. Needs the tensorboard extra: pip install -e ".[tensorboard]".
# Watch: tensorboard --logdir multirun/   (or the run folder)
defaults:
  - tensorboard_schema
  - _self_

name: tensorboard
