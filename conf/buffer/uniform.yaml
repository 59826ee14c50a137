# Plain experience replay: transitions replayed with the goal they were collected with.
name: uniform
size: 1000000
