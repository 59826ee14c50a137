# any state the episode reached
name: episode
