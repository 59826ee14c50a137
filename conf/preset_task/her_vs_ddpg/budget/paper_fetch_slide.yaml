# 8 workers (seed 004: "Others are trained in eight threads"); 50 epochs, baselines' default n_epochs (the HER paper
# trained 200). The final policy over 50 test episodes after the last epoch (run.json final_test).
workers: 8
epochs: 50
final_test_episodes: 50
