# 8 workers (seed 004: "Others are trained in eight threads"); FetchReach keeps 1 ("non-parallel trained").
workers: 8
