# Per-task settings of the `hgr` preset (sweeps/hgr.yaml): the HGR authors' settings for each Fetch task.
# conf/config.yaml picks this file as preset_task=<the sweep preset's name>, so it applies only under +sweep=hgr.
# Source: the authors' code, github.com/tunglm2203/hgr (their fork of OpenAI baselines):
#   baselines/baselines/her/experiment/config.py (commit 743e96bb), DEFAULT_ENV_PARAMS: cycles, batches, alpha,
#   beta0, alpha', global_norm; baselines/baselines/her/README.md (commit b213ee9b): each task's --n_epochs.
#
#   task            epochs  cycles  batches   alpha  beta0  alpha'  weight_norm
#   FetchReach          10      10       50     0.6    0.4     0.6  batch
#   FetchPush          300      50       40     0.8    0.5     0.0  global
#   FetchPickAndPlace  500      50       40     0.6    0.4     0.6  batch
#   FetchSlide         300      50       40     0.6    0.4     0.6  global
#
# Two parts, each a refinement of the option the preset runs with, so the command line still beats both:
# - the budget (epochs, cycles, batches per cycle) applies to every buffer of a task, so that her, per and hgr
#   differ only in the buffer; it refines budget=hgr, so `budget=tiny` (or any other budget) skips it;
# - the buffer values apply only with buffer=hgr (buffer=her or per have no alpha' and no weight_norm, and the
#   schemas refuse keys an option lacks); `buffer.alpha=0.7` on the command line is applied after it.
# A task with no file here (a dense task, bit_flip) keeps budget/hgr.yaml and buffer/hgr.yaml unchanged.
defaults:
  - optional hgr/budget@budget: ${budget}_${env}
  - optional hgr/buffer@buffer: ${buffer}_${env}
