# Seed 002, section 6.1: "I train on 200 epochs. Each epoch runs for 50 cycles and each cycle has 2 roll-outs with
# each roll-out being 50 timestamps long" (one worker; budget=paper's 40 batches of 256 per cycle). Section 5.4: the
# trained model is "evaluated for 50 episodes": the final policy's 50 test episodes, run.json's final_test.
epochs: 200
final_test_episodes: 50
