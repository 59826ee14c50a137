# the next state of any transition in the buffer
name: random
