# Seed 002, section 4: "I train on 200 epochs. Each epoch runs for 50 cycles and each cycle has 2 roll-outs with
# each roll-out being 50 timestamps long" (one worker; budget=paper's 40 batches of 256 per cycle).
epochs: 200
