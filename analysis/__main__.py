"""``python -m analysis PATH [PATH ...]``: write a report of the runs found under the paths (see analysis/report.py)."""

from analysis.report import main

if __name__ == "__main__":
    raise SystemExit(main())
