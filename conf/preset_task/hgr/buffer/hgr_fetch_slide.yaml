# buffer=hgr on FetchSlide under the hgr preset
# (tunglm2203/hgr, baselines/baselines/her/experiment/config.py, DEFAULT_ENV_PARAMS['FetchSlide-v1']).
alpha: 0.6  # line 105: 'prioritized_replay_alpha': 0.6
beta0: 0.4  # line 106: 'prioritized_replay_beta0': 0.4
alpha_pair: 0.6  # line 108: 'prioritized_replay_alpha_prime': 0.6
beta0_pair: 0.4  # line 109: 'prioritized_replay_beta0_prime': 0.4 (ddpg.py anneals beta' on beta's schedule)
weight_norm: global  # line 114: 'global_norm': True
