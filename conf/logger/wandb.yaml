# Weights & Biases: every epoch's metrics row and every cycle's losses and Q values against env steps, the run's
# config, and the final success rate in the summary; files under the run folder's wandb/. Needs the wandb extra:
# pip install -e ".[wandb]". Offline by default (no account or network needed):
# `wandb sync RUN_DIR/wandb/offline-run-*` uploads a run later; logger.mode=online logs live after `wandb login`.
defaults:
  - wandb_schema
  - _self_

name: wandb
project: herlab
mode: offline
