# the achieved goal of the episode's last state
name: final
