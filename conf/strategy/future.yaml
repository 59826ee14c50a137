# a state of the same episode after the transition (its own next state included)
name: future
