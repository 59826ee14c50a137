# buffer=hgr on FetchPickAndPlace under the hgr preset: the defaults of buffer/hgr.yaml, written out to show the
# source (tunglm2203/hgr, baselines/baselines/her/experiment/config.py, DEFAULT_ENV_PARAMS['FetchPickAndPlace-v1']).
alpha: 0.6  # line 53: 'prioritized_replay_alpha': 0.6
beta0: 0.4  # line 54: 'prioritized_replay_beta0': 0.4
alpha_pair: 0.6  # line 56: 'prioritized_replay_alpha_prime': 0.6
beta0_pair: 0.4  # line 57: 'prioritized_replay_beta0_prime': 0.4 (ddpg.py anneals beta' on beta's schedule)
weight_norm: batch  # line 62: 'global_norm': False
