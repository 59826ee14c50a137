# metrics.csv only (every run writes it, whatever the logger)
name: none
