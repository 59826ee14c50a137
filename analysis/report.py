"""Build a report folder from run folders: runs.csv, learning curves, results and improvement tables, summary.md."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import List, Optional, Sequence

from analysis.figures import BAND_LABELS, X_LABELS, plot_learning_curves
from analysis.runs import RunSet, load_runs, long_table, variant_keys
from analysis.tables import curves, display_results, improvement_table, results_table, to_latex, to_markdown


def parse_args(argv: Optional[Sequence[str]]) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="python -m analysis", description=__doc__)
    parser.add_argument("paths", nargs="+", type=Path, help="sweep folders or run folders")
    parser.add_argument("--out", type=Path, default=None, help="report folder (default: FIRST_PATH/report)")
    parser.add_argument("--x", choices=sorted(X_LABELS), default="env_steps", help="x axis of the curves")
    parser.add_argument("--band", choices=sorted(BAND_LABELS), default="iqr",
                        help="iqr: median with 25-75%% band (default); ci: mean with 95%% bootstrap CI")
    parser.add_argument("--last", type=int, default=10, help="final success = mean of the last N evaluations")
    args = parser.parse_args(argv)
    if args.last < 1:
        parser.error(f"--last={args.last} is not allowed: an integer >= 1")
    return args


def write_report(run_set: RunSet, out: Path, x: str, band: str, last: int, inputs: Sequence[Path]) -> List[Path]:
    out.mkdir(parents=True, exist_ok=True)
    written: List[Path] = []
    table = long_table(run_set)
    table.to_csv(out / "runs.csv", index=False)
    written.append(out / "runs.csv")

    included = table[table.status == "completed"]
    results = improvement = None
    if not included.empty:
        written += plot_learning_curves(curves(included, x), out / "learning_curves", x, band)
        results = results_table(included, last=last)
        results.to_csv(out / "results.csv", index=False)
        shown = display_results(results, last)
        (out / "results.md").write_text(to_markdown(shown))
        (out / "results.tex").write_text(to_latex(shown))
        written += [out / "results.csv", out / "results.md", out / "results.tex"]
        improvement = improvement_table(included, last=last)
        if not improvement.empty:
            improvement.to_csv(out / "probability_of_improvement.csv", index=False)
            shown_pi = improvement.assign(p_x_better=improvement.p_x_better.map("{:.2f}".format))
            (out / "probability_of_improvement.md").write_text(to_markdown(shown_pi))
            written += [out / "probability_of_improvement.csv", out / "probability_of_improvement.md"]
    summary = out / "summary.md"
    summary.write_text(summary_text(run_set, inputs, x, band, last, results, written + [summary]))
    written.append(summary)
    return written


def summary_text(run_set, inputs, x, band, last, results, written) -> str:
    keys = variant_keys(run_set.included or run_set.runs)
    lines = ["# herlab report", "", "Command: `python -m analysis " + " ".join(map(str, inputs)) + f" --x {x} --band {band} --last {last}`", ""]
    lines.append(f"Runs found: {len(run_set.runs)}; included (completed): {len(run_set.included)}; "
                 f"not included: {len(run_set.excluded)}.")
    lines.append(f"Variants are told apart by: {', '.join(keys) if keys else '(nothing varies but env and seed)'}.")
    lines.append(f"Curves: {BAND_LABELS[band]}, against {X_LABELS[x]}. Final success: mean of the last {last} "
                 "evaluations of each run.")
    lines += ["", "## Runs not included", ""]
    if run_set.excluded:
        lines += ["| status | folder | why |", "| --- | --- | --- |"]
        lines += [f"| {r.status} | {r.folder} | {r.reason} |" for r in run_set.excluded]
    else:
        lines.append("None: every run found completed.")
    if results is not None:
        lines += ["", "## Results", "", to_markdown(display_results(results, last))]
    lines += ["", "## Files", ""] + [f"- {p.name}" for p in written]
    return "\n".join(lines) + "\n"


def main(argv: Optional[Sequence[str]] = None) -> int:
    args = parse_args(argv)
    missing = [p for p in args.paths if not p.exists()]
    if missing:
        print(f"analysis: path not found: {', '.join(map(str, missing))}", file=sys.stderr)
        return 2
    run_set = load_runs(args.paths)
    if not run_set.runs:
        print(f"analysis: no run folders (with .hydra/config.yaml) under {', '.join(map(str, args.paths))}",
              file=sys.stderr)
        return 2
    out = args.out or args.paths[0] / "report"
    written = write_report(run_set, out, args.x, args.band, args.last, args.paths)
    print(f"{len(run_set.included)} of {len(run_set.runs)} runs included; report in {out}")
    for run in run_set.excluded:
        print(f"  not included ({run.status}): {run.folder}: {run.reason}")
    for path in written:
        print(f"  {path}")
    return 0
