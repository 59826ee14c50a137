# The HER paper's bit-flipping result (Andrychowicz et al. 2017, Figure 1; seed 000 presents the environment):
# DQN with and without HER as the number of bits n grows, a new goal every episode. A figure without its budget in
# epochs: herlab's reading of it. The one-goal arm (env.fixed_goal=true) is herlab's own: the HER paper's
# single-goal result (its Figure 4, in seed 000) is DDPG on the Fetch tasks. The rows: each side of DQN's 13 bits,
# and HER where DQN alone fails and at the paper's largest n.
source: the HER paper's Figure 1 (bit flipping, in seed 000)
rows:
  - env: bit_flip
    variant: {buffer: uniform, env.fixed_goal: false, env.n_bits: 10}
    claim: "DQN alone solves n up to about 13"
    paraphrase: true
    measure: last
  - env: bit_flip
    variant: {buffer: uniform, env.fixed_goal: false, env.n_bits: 20}
    claim: "DQN alone fails beyond about 13 bits"
    paraphrase: true
    measure: last
  - env: bit_flip
    variant: {buffer: her, env.fixed_goal: false, env.n_bits: 20}
    claim: "DQN + HER solves every n up to 50"
    paraphrase: true
    measure: last
  - env: bit_flip
    variant: {buffer: her, env.fixed_goal: false, env.n_bits: 50}
    claim: "DQN + HER solves every n up to 50"
    paraphrase: true
    measure: last
