"""report/README.md: the report to read (GitHub renders it): the command, which runs it counts, every figure with a
one-line caption, and the tables. summary.md keeps the details of every run left out."""

from __future__ import annotations

from pathlib import Path
from typing import Dict, Mapping, Optional, Sequence

from analysis.aggregate import AggregateFiles
from analysis.stats import Final

FIGURE_TITLES = {
    "learning_curves": "Learning curves",
    "aggregate_metrics": "Aggregate metrics",
    "performance_profile": "Performance profile",
    "probability_of_improvement": "Probability of improvement",
    "sample_efficiency": "Sample efficiency",
}
VS_PREFIX = "final_vs_"  # the figure and tables of --vs KEY: see vs_stem
FILE_NOTES = {
    "runs.csv": "every run × evaluation with its config, variant, status and folder",
    "results.csv": "per env × variant: seeds, final success (mean ± std, IQM with CI), steps to 50/75/95%",
    "results.md": "the results table (Markdown, display names)",
    "results.tex": "the results table (LaTeX, booktabs)",
    "final_success.md": "final success only, a row per variant and a column per env (display names)",
    "final_success.tex": "the same (LaTeX, booktabs)",
    "probability_of_improvement.csv": "P(X > Y) of final success per env and over all envs",
    "probability_of_improvement.md": "the same (Markdown)",
    "probability_of_improvement_ci.csv": "P(X > Y) with 95% stratified bootstrap CIs, every ordered pair",
    "probability_of_improvement_ci.md": "the same over all envs, each pair once (Markdown)",
    "aggregate_metrics.csv": "median, IQM, mean, optimality gap of final success with 95% CIs, per variant",
    "aggregate_metrics.md": "the same (Markdown)",
    "reference.csv": "herlab beside the seed's own numbers (--reference), each scored by the seed's measure",
    "reference.md": "the same (Markdown, display names)",
    "paper_measures.csv": "the HER paper's two measures per env and variant: highest and average test success "
                          "over training (--paper-measures)",
    "paper_measures.md": "the same (Markdown, display names)",
    "peer.csv": "herlab's epochs and env steps to each threshold beside a peer's read off its figure (--peer)",
    "peer.md": "the same (Markdown, display names)",
    "summary.md": "the command, and every run left out (failed, running, incomplete) or counted once, with why",
    "README.md": "this page",
}


def display_named(shown, labels: Mapping[str, str] = ()):
    """A results table (tables.display_results) with its env and variant columns in the display names the figures
    and final_success.md use ("HER", "FetchPush"); results.csv keeps the raw ones."""
    from analysis import figures

    shown = shown.copy()
    shown["env"] = [e if e == "all envs" else figures.env_display(str(e), labels) for e in shown.env]
    variants = figures.display_names(list(dict.fromkeys(shown.variant)), labels)
    shown["variant"] = [variants[v] for v in shown.variant]
    return shown


def command_text(inputs: Sequence[Path], x: str, band: str, final: Final, smooth: int,
                 labels_path: Optional[Path], reps: int, default_reps: int, vs: Sequence[str] = (),
                 reference_path: Optional[Path] = None, peer_path: Optional[Path] = None,
                 runs: str = "lines", paper_measures: bool = False) -> str:
    """The command that writes this report again (options left at their defaults are not repeated, but --x and
    --band are always said)."""
    parts = ["python -m analysis", *map(str, inputs), f"--x {x}", f"--band {band}"]
    if final.measure != "last":
        parts.append(f"--measure {final.measure}")
    if final.last is not None:
        parts.append(f"--last {final.last}")
    if smooth > 1:
        parts.append(f"--smooth {smooth}")
    if runs != "lines":
        parts.append(f"--runs {runs}")
    if paper_measures:
        parts.append("--paper-measures")
    if labels_path is not None:
        parts.append(f"--labels {labels_path}")
    if reps != default_reps:
        parts.append(f"--bootstrap-reps {reps}")
    parts += [f"--vs {key}" for key in vs]
    if reference_path is not None:
        parts.append(f"--reference {reference_path}")
    if peer_path is not None:
        parts.append(f"--peer {peer_path}")
    return " ".join(parts)


PAPER_STEM = "paper_measures"


def vs_stem(key: str) -> str:
    """The file name stem of the figure and tables against ``key`` (no dots: they would read as a suffix)."""
    return VS_PREFIX + key.replace(".", "_")


def figure_title(stem: str) -> str:
    if stem.startswith(VS_PREFIX):
        return f"Final success against {stem[len(VS_PREFIX):]}"
    if stem.startswith(PAPER_STEM + "_vs_"):
        return f"The HER paper's two measures against {stem[len(PAPER_STEM) + 4:]}"
    return FIGURE_TITLES.get(stem, stem)


def _figure(stem: str, caption: str, out: Path) -> list:
    if not (out / f"{stem}.png").exists():
        return []
    return [f"### {figure_title(stem)}", "", f"![{figure_title(stem)}]({stem}.png)", "",
            f"*{caption}* ([PDF]({stem}.pdf))", ""]


def readme_text(out: Path, command: str, run_set, variant_keys: Sequence[str], env_names: Mapping[str, str],
                variant_names: Mapping[str, str], seeds: Mapping[str, str], final: str, curve_caption: str,
                aggregate: Optional[AggregateFiles], results_markdown: Optional[str],
                written: Sequence[Path], against: Mapping[str, str] = (), against_caption: str = "",
                final_markdown: Optional[str] = None, reference_markdown: Optional[str] = None,
                reference_source: Optional[str] = None, peer_markdown: Optional[str] = None,
                peer_source: Optional[str] = None, paper_markdown: Optional[str] = None) -> str:
    """``against``: each --vs key's table in Markdown (its figure is in ``out``); ``final_markdown``: the
    final_success table."""
    left_out: Dict[str, int] = {}
    for run in run_set.excluded:
        left_out[run.status] = left_out.get(run.status, 0) + 1
    duplicates = len(getattr(run_set, "duplicates", []))
    lines = ["# herlab report", "", "```bash", command, "```", ""]
    runs = (f"**Runs**: {len(run_set.runs)} found, {len(run_set.included)} included (completed), "
            f"{len(run_set.excluded)} left out")
    if left_out:
        runs += " (" + ", ".join(f"{n} {status}" for status, n in sorted(left_out.items())) + ")"
    if duplicates:
        runs += f", {duplicates} duplicate{'s' if duplicates > 1 else ''} counted once"
    lines += [runs + ". Every run left out or counted once, with why: [summary.md](summary.md).", ""]
    if env_names:
        lines.append("- **Envs**: " + ", ".join(f"{name} (`{raw}`)" for raw, name in env_names.items()) + ".")
    if variant_names:
        told = ", ".join(f"`{k}`" for k in variant_keys) if variant_keys else "nothing but env and seed"
        lines.append(f"- **Variants** (told apart by {told}): "
                     + "; ".join(f"{name} (`{raw}`, {seeds[raw]} seed{'' if seeds[raw] == '1' else 's'})"
                                 for raw, name in variant_names.items()) + ".")
    lines += [f"- **Final success** of a run: {final}.", ""]
    if not run_set.included:
        lines += ["No run completed, so there is nothing to draw.", ""]
    else:
        lines += ["## Figures", ""]
        lines += _figure("learning_curves", curve_caption, out)
        if aggregate is not None:
            if aggregate.skipped:
                lines += [f"No aggregate figures: {aggregate.skipped}.", ""]
            else:
                names = ", ".join(env_names.get(e, e) for e in aggregate.envs)
                lines += [f"Aggregates over the envs every variant ran ({names}): "
                          + "; ".join(aggregate.subtitle.splitlines()) + ".", ""]
                for stem, caption in aggregate.figures.items():
                    lines += _figure(stem, caption, out)
        for key in against:
            lines += _figure(vs_stem(key), f"Final success against {key}: {against_caption}", out)
            lines += _figure(f"{PAPER_STEM}_vs_{key.replace('.', '_')}",
                             f"The HER paper's Figure 6 against {key}: each run's highest test success over "
                             f"training (top) and its average over training (bottom); {against_caption}", out)
        lines += ["## Tables", ""]
        if reference_markdown:
            lines += [f"### herlab beside {reference_source} ([reference.md](reference.md))", "",
                      "Each of herlab's cells scored by the seed's own measure; the last column: herlab's episodes as a "
                      "share of the seed's.", "", reference_markdown, ""]
        if peer_markdown:
            lines += [f"### Learning speed beside a peer: {peer_source} ([peer.md](peer.md))", "",
                      "Epochs trained (from 1) until the median curve over seeds first reaches each test success, "
                      "and the env steps they took (all workers); the peer's values are read off its figure, to "
                      "about an epoch.", "", peer_markdown, ""]
        if paper_markdown:
            lines += [f"### The HER paper's two measures ([{PAPER_STEM}.md]({PAPER_STEM}.md))", "",
                      "Each run's highest test success over all its evaluations, and its mean over them (the HER "
                      "paper's Figure 6: the best policy found, and how fast it learned); mean ± sample std over "
                      "seeds, at the epochs given.", "", paper_markdown, ""]
        if final_markdown:
            lines += ["### Final success per variant and env ([final_success.md](final_success.md))", "",
                      final_markdown, ""]
        if results_markdown:
            lines += ["### Results per env ([results.md](results.md))", "", results_markdown, ""]
        for key, markdown in dict(against).items():
            lines += [f"### Final success against {key} ({vs_stem(key)}.md)", "", markdown, ""]
        if aggregate is not None and aggregate.metrics_markdown:
            lines += ["### Aggregate metrics over envs (aggregate_metrics.md)", "", aggregate.metrics_markdown, ""]
        if aggregate is not None and aggregate.improvement_markdown:
            where = "over all envs" if len(aggregate.envs) > 1 else f"on {aggregate.envs[0]}"
            lines += [f"### Probability of improvement {where} (probability_of_improvement_ci.md)", "",
                      aggregate.improvement_markdown, ""]
    lines += ["## Files", ""]
    for path in written:
        if path.suffix in (".png", ".pdf"):
            if path.suffix == ".png":
                lines.append(f"- [{path.name}]({path.name}), [{path.stem}.pdf]({path.stem}.pdf): "
                             f"{figure_title(path.stem).lower()}")
            continue
        note = f": {FILE_NOTES[path.name]}" if path.name in FILE_NOTES else ""
        if path.stem.startswith(VS_PREFIX):
            note = (": per env × series × value: seeds, mean, std, median, quartiles, 95% CI, each run's final"
                    if path.suffix == ".csv" else ": a row per value, a column per series (display names)")
        lines.append(f"- [{path.name}]({path.name}){note}")
    return "\n".join(lines) + "\n"
