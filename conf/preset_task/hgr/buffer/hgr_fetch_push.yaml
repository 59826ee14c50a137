# buffer=hgr on FetchPush under the hgr preset
# (tunglm2203/hgr, baselines/baselines/her/experiment/config.py, DEFAULT_ENV_PARAMS['FetchPush-v1']).
alpha: 0.8  # line 79: 'prioritized_replay_alpha': 0.8
beta0: 0.5  # line 80: 'prioritized_replay_beta0': 0.5
alpha_pair: 0.0  # line 82: 'prioritized_replay_alpha_prime': 0.0, pairs drawn uniformly within an episode
# line 83 sets 'prioritized_replay_beta0_prime': 0.0, but ddpg.py (sample_batch) anneals beta' on beta's own
# schedule, so beta' starts at 0.5; with alpha' = 0 every pair term is 1 and beta' has no effect, so it stays at
# its default (herlab refuses another beta0_pair with alpha_pair=0: it would change the config, not the run).
weight_norm: global  # line 88: 'global_norm': True
