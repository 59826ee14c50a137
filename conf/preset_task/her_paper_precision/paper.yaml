# The presets' 8-worker Push runs train their gradient steps in bfloat16 (about 1.4x faster here): on exactly this
# schedule (FetchPush, 8 workers, 10 epochs, 3 seeds each) float32 and bfloat16 learned alike, mean test success
# 0.51 and 0.49 at 400k env steps, mean curves within 0.07 of each other at every epoch (results/precision_check).
# algo.precision=float32 on the command line beats it.
precision: bfloat16
