"""herlab's analysis: sweep and run folders -> a long table, learning curves, a results table and statistics.

    python -m analysis multirun/2026-12-13/10-00-00 [more paths] [--out DIR] [--x epoch] [--band ci] [--last 10]
"""
