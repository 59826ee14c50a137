# Bit flipping (HER paper): n bits, one action flips one bit, reward 0 only when state == goal.
# Actions are discrete for dqn and continuous (flip where a > 0) for ddpg/td3.
name: bit_flip
id: BitFlipping
sparse: true
n_bits: 10
max_steps: null
random_goal: true
continuous: null
