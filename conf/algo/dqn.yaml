# DQN for discrete actions (bit flipping, HER paper): one hidden layer of 256, no action L2.
name: dqn
net_arch: [256]
action_l2: 0.0
