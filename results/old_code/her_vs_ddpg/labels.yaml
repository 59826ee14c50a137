# display names for the her_vs_ddpg report (python -m analysis ... --labels results/her_vs_ddpg/labels.yaml)
buffer=uniform: DDPG alone
buffer=her: DDPG + HER
