# 8 workers (seed 004: "Others are trained in eight threads"); 30 epochs, past Push's plateau with HER (a peer
# reproduction of baselines' HER reaches about 1.0 from epoch 22 with 8 workers: analysis/references/peers/her_pytorch.yaml).
# The final policy over 50 test episodes after the last epoch (run.json final_test).
workers: 8
epochs: 30
final_test_episodes: 50
