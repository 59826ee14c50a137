"""Build a report folder from run folders: runs.csv, learning curves, results and improvement tables, summary.md.

Exit codes of ``python -m analysis``: 0 when every run found is in the report; 1 when the report was written but
runs were left out (failed, still running, incomplete or damaged: each is named with why in summary.md and on
stdout; a duplicate dropped because its run is counted through another folder is not left out); 2 for bad
arguments, a path that does not exist, no run folder found, or a report folder that cannot be written.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Tuple

from analysis.figures import BAND_LABELS, RUN_VIEWS, X_LABELS, plot_learning_curves
from analysis.runs import PRECISION_KEY, RunSet, load_runs, long_table, variant_keys
from analysis.stats import FINAL_PERCENT, MEASURES, Final
from analysis.tables import (budget_warnings, curves, display_results, final_success_display, improvement_table,
                             results_table, to_latex, to_markdown)


def parse_args(argv: Optional[Sequence[str]]) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="python -m analysis", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("paths", nargs="+", type=Path, help="sweep folders or run folders")
    parser.add_argument("--out", type=Path, default=None, help="report folder (default: FIRST_PATH/report)")
    parser.add_argument("--x", choices=sorted(X_LABELS), default="env_steps", help="x axis of the curves")
    parser.add_argument("--band", choices=sorted(BAND_LABELS), default="iqr",
                        help="iqr: median with 25-75%% band (default); ci: mean with 95%% bootstrap CI")
    parser.add_argument("--measure", choices=MEASURES, default="last",
                        help="how each run is scored: last (default): the mean of its last evaluations, the end of "
                             "training; highest, average: over all its evaluations (the HER paper's Figure 6); "
                             "final_test: its final policy's test (budget.final_test_episodes; seed 002's Table 1)")
    parser.add_argument("--last", type=int, default=None,
                        help=f"with --measure last: the mean of each run's last N evaluations (the HGR authors' "
                             f"measure; all of them where a run has fewer); default: its last {FINAL_PERCENT}%% "
                             "(at least one)")
    parser.add_argument("--vs", action="append", default=[], metavar="KEY",
                        help="also draw and tabulate final success against KEY, a numeric key that tells variants "
                             "apart (env.n_bits: the HER paper's bit-flipping figure; k); repeatable")
    parser.add_argument("--reference", type=Path, default=None, metavar="FILE.yaml",
                        help="a seed's own numbers (analysis/references/PRESET.yaml): reference.md puts herlab's "
                             "runs beside them, each scored by the seed's measure, with the share of its budget")
    parser.add_argument("--peer", type=Path, default=None, metavar="FILE.yaml",
                        help="a peer reproduction's epochs to success thresholds, read off its figure "
                             "(analysis/references/peers/her_pytorch.yaml): peer.md puts herlab's median curve's epochs and "
                             "env steps to the same thresholds beside them")
    parser.add_argument("--paper-measures", action="store_true",
                        help="also tabulate the HER paper's two measures, each run's highest and average test "
                             "success over training (paper_measures.md), and with --vs KEY draw both against KEY "
                             "as the paper's Figure 6 does (paper_measures_vs_KEY.png)")
    parser.add_argument("--mixed-precision", action="store_true",
                        help="compare arms whose runs trained in different algo.precision values (refused without "
                             "it); every arm's label then names its precision")
    add_figure_arguments(parser)
    args = parser.parse_args(argv)
    if args.last is not None and args.last < 1:
        parser.error(f"--last={args.last} is not allowed: an integer >= 1")
    if args.last is not None and args.measure != "last":
        parser.error(f"--last={args.last} is not allowed with --measure {args.measure}: it is the window of "
                     "--measure last")
    args.final = Final(args.measure, args.last)
    if args.reference is not None:
        from analysis.reference import ReferenceError, load_reference

        try:
            args.reference = load_reference(args.reference)
        except ReferenceError as err:
            parser.error(str(err))
    if args.peer is not None:
        from analysis.peer import load_peer
        from analysis.reference import ReferenceError

        try:
            args.peer = load_peer(args.peer)
        except ReferenceError as err:
            parser.error(str(err))
    return args


def add_figure_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of the figures and aggregates: --smooth, --labels, --bootstrap-reps (validated as parsed)."""
    from analysis.aggregate import DEFAULT_REPS
    from analysis.figures import load_labels

    def at_least(minimum: int):
        def parse(text: str) -> int:
            try:
                value = int(text)
            except ValueError:
                raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
            if value < minimum:
                raise argparse.ArgumentTypeError(f"{value} is not allowed: an integer >= {minimum}")
            return value
        return parse

    def labels_file(text: str) -> Path:
        path = Path(text)
        try:
            load_labels(path)
        except (OSError, ValueError) as err:
            raise argparse.ArgumentTypeError(str(err)) from None
        except Exception as err:  # a YAML syntax error
            raise argparse.ArgumentTypeError(f"{path}: not YAML: {str(err).splitlines()[0]}") from None
        return path

    parser.add_argument("--smooth", type=at_least(1), default=1, metavar="N",
                        help="learning curves: each run's moving average over N evaluations (default 1: none)")
    parser.add_argument("--runs", choices=RUN_VIEWS, default="lines",
                        help="learning curves: lines (default): each run as a thin line for a variant of <= 3 "
                             "seeds; band: every variant as its centre and band, so arms whose runs cross stay "
                             "apart")
    parser.add_argument("--labels", type=labels_file, default=None, metavar="LABELS.yaml",
                        help="display names: a YAML mapping from raw env names, variant labels or key=value parts "
                             "(fetch_push: Push, \"buffer=her\": HER) to the text figures and tables show")
    parser.add_argument("--bootstrap-reps", type=at_least(100), default=DEFAULT_REPS, metavar="N",
                        help=f"stratified bootstrap repetitions of the aggregate CIs (default {DEFAULT_REPS:,}, "
                             "rliable's)")


def check_vs_keys(run_set: RunSet, keys: Sequence[str]) -> Optional[str]:
    """Why a --vs key cannot be drawn (not a key that tells the included runs' variants apart, or not numeric),
    or None when every one can."""
    told_apart = variant_keys(run_set.included)
    for key in keys:
        if key not in told_apart:
            allowed = ", ".join(told_apart) if told_apart else "none: nothing but env and seed varies"
            return f"--vs {key}: not a key that tells these runs' variants apart; those keys are: {allowed}"
        values = sorted({str(run.config.get(key)) for run in run_set.included})
        try:
            [float(v) for v in values]
        except ValueError:
            return f"--vs {key}: its values ({', '.join(values)}) are not all numbers; --vs needs a numeric key"
    return None


def check_precision_mix(run_set: RunSet) -> Optional[str]:
    """Why the included runs cannot be compared in one table: within a task, their arms differ in
    ``algo.precision`` as well as in what tells them apart (a bfloat16 arm beside a float32 one would credit the
    precision's effect to the arm); None where each task's runs share one precision, or where the precision is all
    that varies (a precision check)."""
    others = [key for key in variant_keys(run_set.included) if key != PRECISION_KEY]
    by_env: Dict[str, set] = {}
    for run in run_set.included:
        by_env.setdefault(str(run.config.get("env")), set()).add(str(run.config.get(PRECISION_KEY) or "float32"))
    mixed = {env: precisions for env, precisions in by_env.items() if len(precisions) > 1}
    if not mixed or not others:
        return None
    env, precisions = sorted(mixed.items())[0]
    return (f"these runs of env={env} differ in algo.precision ({', '.join(sorted(precisions))}) as well as in "
            f"{', '.join(others)}: the arms of one comparison must share one precision; analyse each precision's "
            "runs apart, or add --mixed-precision to keep them together with algo.precision in every arm's label")


def write_final_against(included, key: str, out: Path, band: str, final: Final, names) -> Tuple[List[Path], str]:
    """The figure and tables of final success against ``key``: their paths, and the table in Markdown."""
    from analysis import figures
    from analysis.readme import vs_stem
    from analysis.tables import final_against, final_against_display

    frame = final_against(included, key, final)
    stem = out / vs_stem(key)
    frame.to_csv(stem.with_suffix(".csv"), index=False)
    shown = final_against_display(frame, figures.axis_name(key), figures.display_names(list(frame.series), names),
                                  {e: figures.env_display(str(e), names) for e in set(frame.env)})
    markdown = to_markdown(shown)
    stem.with_suffix(".md").write_text(markdown)
    written = figures.plot_final_against(frame, key, stem, band, labels=names)
    return written + [stem.with_suffix(".csv"), stem.with_suffix(".md")], markdown


def write_paper_measures(included, vs: Sequence[str], out: Path, band: str, names) -> Tuple[List[Path], str]:
    """The HER paper's two measures (highest and average test success over training): their table, and for each
    ``vs`` key the paper's Figure 6 against it; the paths written and the table in Markdown."""
    from analysis import figures
    from analysis.readme import PAPER_STEM
    from analysis.tables import PAPER_MEASURES, final_against, paper_measures_display, paper_measures_table

    frame = paper_measures_table(included)
    frame.to_csv(out / f"{PAPER_STEM}.csv", index=False)
    markdown = to_markdown(paper_measures_display(
        frame, {e: figures.env_display(str(e), names) for e in set(frame.env)},
        figures.display_names(list(dict.fromkeys(frame.variant)), names)))
    (out / f"{PAPER_STEM}.md").write_text(markdown)
    written = [out / f"{PAPER_STEM}.csv", out / f"{PAPER_STEM}.md"]
    for key in vs:
        frames = {measure: final_against(included, key, Final(measure)) for measure in PAPER_MEASURES}
        written += figures.plot_paper_measures(frames, key, out / f"{PAPER_STEM}_vs_{key.replace('.', '_')}", band,
                                               labels=names)
    return written, markdown


def write_report(run_set: RunSet, out: Path, x: str, band: str, final: Final, inputs: Sequence[Path],
                 smooth: int = 1, labels=None, reps: Optional[int] = None, seed: int = 0,
                 vs: Sequence[str] = (), reference=None, peer=None, runs: str = "lines",
                 paper_measures: bool = False) -> List[Path]:
    """Write the report folder; returns the files written. ``labels``: a --labels path or a mapping of display
    names; ``reps``: bootstrap repetitions of the aggregates (default aggregate.DEFAULT_REPS); ``vs``: keys to draw
    final success against (checked first with :func:`check_vs_keys`)."""
    from collections.abc import Mapping

    from analysis import figures
    from analysis.aggregate import DEFAULT_REPS, write_aggregates
    from analysis.readme import command_text, display_named, readme_text
    from analysis.tables import variant_order

    reps = DEFAULT_REPS if reps is None else reps
    labels_path = None if labels is None or isinstance(labels, Mapping) else Path(labels)
    names = dict(labels) if isinstance(labels, Mapping) else figures.load_labels(labels_path)
    out.mkdir(parents=True, exist_ok=True)
    written: List[Path] = []
    table = long_table(run_set)
    table.assign(folder=table.folder.map(shown_folder)).to_csv(out / "runs.csv", index=False)
    written.append(out / "runs.csv")

    included = table[table.status == "completed"]
    results = shown = improvement = aggregate = final_markdown = reference_markdown = peer_markdown = None
    paper_markdown = None
    order: List[str] = []
    against: Dict[str, str] = {}  # --vs key -> its table in Markdown
    curve_caption = ""
    if not included.empty:
        order = variant_order(included)
        styles = figures.variant_styles(order)
        env_curves = curves(included, x)
        marks: List[dict] = []
        if reference is not None:
            from analysis.tables import reference_marks, reference_table

            configs = {str(run.folder): run.config for run in run_set.included}
            reference_frame = reference_table(included, configs, reference)
            marks = reference_marks(included, configs, reference, reference_frame, x)
        written += plot_learning_curves(env_curves, out / "learning_curves", x, band, smooth=smooth, labels=names,
                                        order=order, styles=styles, marks=marks, runs=runs)
        curve_caption = figures.learning_curve_caption(env_curves, band, smooth, marks, runs)
        results = results_table(included, final)
        results.to_csv(out / "results.csv", index=False)
        shown = display_named(display_results(results, final), names)
        (out / "results.md").write_text(to_markdown(shown))
        (out / "results.tex").write_text(to_latex(shown))
        written += [out / "results.csv", out / "results.md", out / "results.tex"]
        final_shown = final_success_display(results, {e: figures.env_display(str(e), names) for e in set(results.env)},
                                            figures.display_names(order, names), final.label())
        final_markdown = to_markdown(final_shown)
        (out / "final_success.md").write_text(final_markdown)
        (out / "final_success.tex").write_text(to_latex(final_shown, text_columns=1))
        written += [out / "final_success.md", out / "final_success.tex"]
        improvement = improvement_table(included, final)
        if not improvement.empty:
            improvement.to_csv(out / "probability_of_improvement.csv", index=False)
            shown_pi = improvement.assign(p_x_better=improvement.p_x_better.map("{:.2f}".format))
            (out / "probability_of_improvement.md").write_text(to_markdown(shown_pi))
            written += [out / "probability_of_improvement.csv", out / "probability_of_improvement.md"]
        aggregate = write_aggregates(included, out, final, order, styles, names, reps=reps, seed=seed)
        written += aggregate.written
        for key in vs:
            files, against[key] = write_final_against(included, key, out, band, final, names)
            written += files
        if reference is not None:
            from analysis.tables import reference_display

            reference_frame.to_csv(out / "reference.csv", index=False)
            reference_markdown = to_markdown(reference_display(
                reference_frame, {e: figures.env_display(str(e), names) for e in set(reference_frame.env)},
                figures.display_names(list(reference_frame.variant), names)))
            (out / "reference.md").write_text(reference_markdown)
            written += [out / "reference.csv", out / "reference.md"]
        if paper_measures:
            files, paper_markdown = write_paper_measures(included, vs, out, band, names)
            written += files
        if peer is not None:
            from analysis.peer import peer_display, peer_table

            peer_frame = peer_table(included, {str(run.folder): run.config for run in run_set.included}, peer)
            peer_frame.to_csv(out / "peer.csv", index=False)
            peer_markdown = to_markdown(peer_display(
                peer_frame, {e: figures.env_display(str(e), names) for e in set(peer_frame.env)},
                figures.display_names(list(dict.fromkeys(peer_frame.variant)), names)))
            (out / "peer.md").write_text(peer_markdown)
            written += [out / "peer.csv", out / "peer.md"]
    summary = out / "summary.md"
    command = command_text(inputs, x, band, final, smooth, labels_path, reps, DEFAULT_REPS, vs,
                           reference.path if reference is not None else None,
                           peer.path if peer is not None else None, runs, paper_measures)
    summary.write_text(summary_text(run_set, command, x, band, final, results, shown, written + [summary]))
    written.append(summary)

    readme = out / "README.md"
    envs = sorted({str(e) for e in included.env}, key=figures.natural_sort_key) if not included.empty else []
    seeds = {v: figures.seeds_text([len(set(g.folder)) for _, g in included[included.variant == v].groupby("env")])
             .removeprefix("n = ") for v in order}
    readme.write_text(readme_text(
        out, command, run_set,
        variant_keys(run_set.included or run_set.runs), {e: figures.env_display(e, names) for e in envs},
        figures.display_names(order, names), seeds, final_description(final), curve_caption, aggregate,
        to_markdown(shown) if shown is not None else None,
        written + [readme], against=against, against_caption=figures.final_against_subtitle(band),
        final_markdown=final_markdown, reference_markdown=reference_markdown,
        reference_source=reference.source if reference is not None else None, peer_markdown=peer_markdown,
        peer_source=peer.source if peer is not None else None, paper_markdown=paper_markdown))
    written.append(readme)
    return written


def final_description(final: Final) -> str:
    """What "final success" means in this report, in one sentence."""
    if final.measure == "highest":
        return "the highest test success over each run's evaluations, the whole of training (the HER paper's Figure 6)"
    if final.measure == "average":
        return "the mean test success over each run's evaluations, the whole of training (the HER paper's Figure 6)"
    if final.measure == "final_test":
        return ("each run's final policy over its final test episodes (run.json's final_test, seed 002's Table 1); "
                "a run without one has no score")
    if final.last is None:
        return (f"the mean of the last {FINAL_PERCENT}% of each run's evaluations (rounded down, at least one), so "
                "at the end of training")
    return f"the mean of the last {final.last} evaluations of each run (all of them where a run has fewer)"


def summary_text(run_set, command, x, band, final, results, shown, written) -> str:
    """summary.md: the command, what was counted and how, warnings, every run left out or dropped with why, the
    results table and the files written."""
    keys = variant_keys(run_set.included or run_set.runs)
    lines = ["# herlab report", "", f"Command: `{command}`", ""]
    lines.append(f"Runs found: {len(run_set.runs)}; included (completed): {len(run_set.included)}; "
                 f"not included: {len(run_set.excluded)}; duplicates counted once: {len(run_set.duplicates)}.")
    lines.append(f"Variants are told apart by: {', '.join(keys) if keys else '(nothing varies but env and seed)'}.")
    lines.append(f"Curves: {BAND_LABELS[band]}, against {X_LABELS[x]}. Final success: {final_description(final)}; "
                 "\"final over\" and \"final at\" say per row how many evaluations and which budget that is. "
                 "Steps to 50/75/95%: the first evaluation at which the mean curve over seeds reaches it.")
    if run_set.excluded:
        lines.append(f"Runs were left out ({len(run_set.excluded)}, listed below): `python -m analysis` exits "
                     "with 1.")
    warnings = budget_warnings(results)
    if warnings:
        lines += ["", "## Warnings", ""] + [f"- {w}" for w in warnings]
    lines += ["", "## Runs not included", ""]
    if run_set.excluded:
        lines += ["| status | folder | why |", "| --- | --- | --- |"]
        lines += [f"| {r.status} | {shown_folder(r.folder)} | {_cell(r.reason)} |" for r in run_set.excluded]
    else:
        lines.append("None: every run found completed.")
    if run_set.duplicates:
        lines += ["", "## Duplicates, counted once", "",
                  "A run with the same config and seed as another (a copied run folder) is counted once: "
                  "counted twice, one run would weigh as two seeds.", "",
                  "| dropped | duplicate of (counted) | why |", "| --- | --- | --- |"]
        lines += [f"| {shown_folder(r.folder)} | {shown_folder(r.duplicate_of)} | {_cell(r.reason)} |"
                  for r in run_set.duplicates]
    if run_set.aliases:
        lines += ["", "## Folders reached more than once, read once", ""]
        lines += [f"- {alias} is {real}" for alias, real in run_set.aliases]
    if shown is not None:
        lines += ["", "## Results", "", to_markdown(shown)]
    lines += ["", "## Files", ""] + [f"- {p.name}" for p in written]
    return "\n".join(lines) + "\n"


def shown_folder(folder) -> str:
    """A run folder as the report files write it: relative to the working directory when it lies under it (a report
    regenerated from another checkout, `python -m analysis results/...` from its root, is then byte-identical),
    else its absolute path."""
    path = Path(folder)
    try:
        return path.relative_to(Path.cwd().resolve()).as_posix()
    except ValueError:
        return str(path)


def _cell(text: str) -> str:
    """Text that stays inside one Markdown table cell."""
    return str(text).replace("|", "\\|").replace("\n", " ")


def main(argv: Optional[Sequence[str]] = None) -> int:
    """``python -m analysis``: write the report; the exit code says whether runs were left out (module docstring)."""
    args = parse_args(argv)
    missing = [p for p in args.paths if not p.exists()]
    if missing:
        print(f"analysis: path not found: {', '.join(map(str, missing))}", file=sys.stderr)
        return 2
    run_set = load_runs(args.paths)
    if not run_set.runs:
        print(f"analysis: no run folders (with run.json, .hydra/config.yaml, or config.yaml beside metrics.csv) "
              f"under {', '.join(map(str, args.paths))}", file=sys.stderr)
        return 2
    problem = check_vs_keys(run_set, args.vs) or (None if args.mixed_precision else check_precision_mix(run_set))
    if problem:
        print(f"analysis: {problem}", file=sys.stderr)
        return 2
    out = args.out or args.paths[0] / "report"
    try:
        written = write_report(run_set, out, args.x, args.band, args.final, args.paths, smooth=args.smooth,
                               labels=args.labels, reps=args.bootstrap_reps, vs=args.vs, reference=args.reference,
                               peer=args.peer, runs=args.runs, paper_measures=args.paper_measures)
    except OSError as err:  # the report folder, not a run: a bad --out (or the first path) is a bad argument
        print(f"analysis: cannot write the report in {out}: {err}", file=sys.stderr)
        return 2
    lines = [f"{len(run_set.included)} of {len(run_set.runs)} runs included; report in {out}"]
    lines += [f"  not included ({run.status}): {run.folder}: {run.reason}" for run in run_set.excluded]
    lines += [f"  duplicate, counted once: {run.folder}: {run.reason}" for run in run_set.duplicates]
    lines += [f"  reached more than once, read once: {alias} is {real}" for alias, real in run_set.aliases]
    lines += [f"  {path}" for path in written]
    if run_set.excluded:
        lines.append(f"analysis: {len(run_set.excluded)} run(s) left out of the report (why: above and in "
                     f"{out / 'summary.md'}); exit code 1")
    print_listing(lines)
    return 1 if run_set.excluded else 0


def print_listing(lines: Sequence[str]) -> None:
    """Print the report's listing on stdout.

    A reader that stops early (``python -m analysis DIR | head -1``) closes the pipe: the report is already written
    by then, so the rest of the listing is dropped quietly and the exit code stays the report's.
    """
    try:
        print("\n".join(lines), flush=True)
    except BrokenPipeError:
        # Python flushes stdout again at exit and would print a second BrokenPipeError there: point it at devnull.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
