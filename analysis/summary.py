"""The README's results summary: one row per experiment, its numbers read from the committed reports.

``python -m analysis.summary results/summary.yaml --readme README.md`` writes the table into README.md between the
lines ``<!-- summary: results/summary.yaml -->`` and ``<!-- /summary -->`` (without ``--readme`` it prints it). The
YAML lists the experiments in the order the table shows them::

    columns: [experiment, question, claim, finding, verdict]
    rows:
      - experiment: "[HER vs DDPG](her_vs_ddpg/README.md)"
        question: does hindsight relabeling make DDPG learn Fetch from sparse rewards?
        claim: "the HER paper (Figure 3; 8 workers, 200 epochs): DDPG alone solves none of Push, Slide, PickAndPlace"
        finding: "FetchPush, 30 epochs: DDPG alone {her_vs_ddpg/report/results.csv|env=fetch_push|variant=buffer=uniform|mean}"
        verdict: agrees

A ``{FILE|COLUMN=VALUE|...|COLUMN}`` in any cell is replaced by that column of the one row of the CSV file FILE
(relative to the YAML's folder) whose columns equal the values given (a value may itself contain ``=``); a number
prints with two decimals unless the field ends in ``:FORMAT`` (``{...|steps_ratio:.1f}``, ``{...|epochs:d}``). A
field that names no file, no column or not exactly one row is refused, naming the field and what it found, before
anything is written, so every number in the summary is a committed report's number as it stands. Links relative
to the YAML's folder are rewritten relative to the README's, and the verdict starts with one of :data:`VERDICTS`.
"""

from __future__ import annotations

import argparse
import os
import re
import sys
from pathlib import Path
from typing import Dict, List, Optional, Sequence

import pandas as pd
import yaml

FIELD = re.compile(r"\{([^{}|]+\.csv(?:\|[^{}]+)+)\}")
LINK = re.compile(r"\]\(([^)#:]+)(#[^)]*)?\)")  # a relative Markdown link (no scheme)
BEGIN, END = "<!-- summary: {} -->", "<!-- /summary -->"
VERDICTS = ("agrees", "differs", "not yet", "no claim")


class SummaryError(ValueError):
    """A summary file or one of its fields that cannot be filled; the message names which and why."""


def fill(text: str, root: Path, tables: Optional[Dict[Path, pd.DataFrame]] = None) -> str:
    """``text`` with every ``{FILE|COLUMN=VALUE|...|COLUMN[:FORMAT]}`` replaced by the committed number."""
    tables = {} if tables is None else tables

    def number(match: re.Match) -> str:
        field = match.group(1)
        parts = field.split("|")
        path, selectors, wanted = root / parts[0], parts[1:-1], parts[-1]
        column, _, fmt = wanted.partition(":")
        if path not in tables:
            if not path.is_file():
                raise SummaryError(f"{{{field}}}: no file {path}")
            tables[path] = pd.read_csv(path, dtype=str, keep_default_na=False)
        frame = tables[path]
        rows = frame
        for selector in selectors:
            key, equals, value = selector.partition("=")
            if not equals or key not in frame.columns:
                raise SummaryError(f"{{{field}}}: {selector!r} is not COLUMN=VALUE of a column of {path} "
                                   f"({', '.join(frame.columns)})")
            rows = rows[rows[key] == value]
        if column not in frame.columns:
            raise SummaryError(f"{{{field}}}: no column {column!r} in {path} ({', '.join(frame.columns)})")
        if len(rows) != 1:
            raise SummaryError(f"{{{field}}}: {len(rows)} rows of {path} match {' and '.join(selectors)}, not one")
        raw = rows[column].iloc[0]
        if raw == "":
            return "—"
        try:
            value = float(raw)
        except ValueError:
            return raw
        if fmt == "d":
            return f"{int(round(value)):,}"
        return format(value, fmt or ".2f")

    return FIELD.sub(number, text)


def rebase_links(text: str, source: Path, target: Path) -> str:
    """``text``'s relative links, written from folder ``source``, rewritten to resolve from folder ``target``."""
    def rebased(match: re.Match) -> str:
        where = os.path.relpath(source / match.group(1), target)
        return f"]({Path(where).as_posix()}{match.group(2) or ''})"

    return LINK.sub(rebased, text)


def summary_table(path: Path, links_from: Optional[Path] = None) -> str:
    """The Markdown table of the summary file at ``path``, every field filled from its CSV file, its links
    resolving from the folder ``links_from`` (default: the file's own)."""
    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as err:
        raise SummaryError(f"{path}: cannot be read as YAML ({type(err).__name__})") from None
    if not isinstance(data, dict) or not isinstance(data.get("columns"), list) or not data.get("rows"):
        raise SummaryError(f"{path}: a summary file is a mapping of `columns` (a list) and `rows`")
    columns: List[str] = [str(c) for c in data["columns"]]
    tables: Dict[Path, pd.DataFrame] = {}
    lines = ["| " + " | ".join(columns) + " |", "| " + " | ".join("---" for _ in columns) + " |"]
    for index, row in enumerate(data["rows"]):
        if not isinstance(row, dict) or set(row) != set(columns):
            raise SummaryError(f"{path}: row {index} has the keys {sorted(row) if isinstance(row, dict) else row}, "
                               f"not the columns {columns}")
        if "verdict" in row and not any(str(row["verdict"]).startswith(v) for v in VERDICTS):
            raise SummaryError(f"{path}: row {index}: verdict={row['verdict']!r} is not allowed: it starts with one "
                               f"of {list(VERDICTS)} (a task-by-task note may follow)")
        cells = [rebase_links(fill(" ".join(str(row[c]).split()), path.parent, tables), path.parent,
                              path.parent if links_from is None else Path(links_from)).replace("|", "\\|")
                 for c in columns]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def readme_with_summary(readme: Path, summary: Path) -> str:
    """README.md's text with the table between its summary markers replaced by :func:`summary_table`."""
    table = summary_table(summary, Path(readme).parent)  # a bad field or row is refused first
    text = Path(readme).read_text()
    begin = BEGIN.format(Path(os.path.relpath(summary, Path(readme).parent)).as_posix())
    if begin not in text or END not in text[text.find(begin):]:
        raise SummaryError(f"{readme}: no lines {begin!r} ... {END!r} to write the summary between")
    start = text.index(begin) + len(begin)
    stop = text.index(END, start)
    return text[:start] + "\n" + table + text[stop:]


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m analysis.summary", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("summary", type=Path, help="the summary file (results/summary.yaml)")
    parser.add_argument("--readme", type=Path, default=None,
                        help="write the table into this README between its summary markers (else print it)")
    args = parser.parse_args(argv)
    try:
        if args.readme is None:
            print(summary_table(args.summary), end="")
            return 0
        text = readme_with_summary(args.readme, args.summary)
    except SummaryError as err:
        print(f"analysis.summary: {err}", file=sys.stderr)
        return 2
    args.readme.write_text(text)
    print(f"{args.readme}: summary of {args.summary} written")
    return 0


if __name__ == "__main__":
    sys.exit(main())
