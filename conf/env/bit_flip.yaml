# Bit flipping (HER paper): n bits, one action flips one bit, reward 0 only when state == goal.
# Actions are discrete for dqn and continuous (flip where a > 0) for ddpg/td3.
defaults:
  - bit_flip_schema
  - _self_

name: bit_flip
id: BitFlipping
n_bits: 10
max_steps: null
fixed_goal: false  # true: all ones in every episode (SB3's own env)
continuous: null
