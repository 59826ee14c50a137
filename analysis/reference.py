"""A seed document's own numbers (or claims) for an experiment, with the conditions they were measured under.

A reference file (``analysis/references/<preset>.yaml``) is what a report puts beside herlab's numbers: one row per
cell the seed reports, each naming the env, the variant (the config values that pick herlab's runs of that cell),
what the seed measured and how, and its budget. For example seed 002's Table 1::

    source: seed 002 (the HER+PER report), Table 1
    rows:
      - env: fetch_slide
        variant: {buffer: her, seeding: shared}
        value: 0.315
        measure: final_test  # the trained model over 50 test episodes
        epochs: 200
        workers: 1
        task: FetchSlide-v1

A row has a ``value`` in [0, 1], quoted with its budget, or, where the seed gives no number, a ``claim``: its
words (shown in quotes), or with ``paraphrase: true`` herlab's reading of a figure or of a paper the seed cites
(shown as such); ``epochs`` and ``workers`` null where the seed does not say them, or given with
``inferred: [workers]`` where the value is herlab's inference (shown as such). :func:`load_reference`
refuses a file with a bad row before any report is written, naming the file, the row, the key, the value and what is
allowed.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, List, Optional

import yaml

# How a seed measured success (the analysis measures herlab's runs the same way):
# last, the test success of the last evaluation(s); highest and average, over all of training's evaluations (the
# HER paper's Figure 6); final_test, the final policy over a number of test episodes (seed 002's Table 1).
MEASURES = ("last", "highest", "average", "final_test")
ROW_KEYS = {"env", "variant", "value", "claim", "paraphrase", "measure", "epochs", "workers", "seeds", "task",
            "note", "inferred"}
# Budget values a row may give as herlab's inference where the seed does not say them (shown as such)
INFERABLE = ("epochs", "workers")


class ReferenceError(ValueError):
    """A reference file that cannot be used; the message names the file, the row, the key and what is allowed."""


@dataclass(frozen=True)
class ReferenceRow:
    """One cell a seed reports: its env and variant, its value (or claim), its measure and budget."""

    env: str
    variant: Dict[str, object]
    measure: str
    epochs: Optional[int] = None  # None: the seed does not say
    workers: Optional[int] = None
    value: Optional[float] = None
    claim: Optional[str] = None
    paraphrase: bool = False  # the claim is herlab's reading (of a figure, of a cited paper), not the seed's words
    seeds: Optional[int] = None  # None: the seed does not say
    task: Optional[str] = None  # the task as the seed ran it (e.g. FetchSlide-v1), where it differs from herlab's
    note: Optional[str] = None
    inferred: tuple = ()  # of INFERABLE: herlab's reading where the seed does not say it (its schedule, its code)

    def matches(self, config: Dict[str, object]) -> bool:
        """Whether a run's flat config (``buffer``, ``seeding``, ``env.n_bits``, ...) is of this row's variant."""
        return all(str(config.get(key)) == str(value) for key, value in self.variant.items())


@dataclass(frozen=True)
class Reference:
    source: str
    rows: List[ReferenceRow] = field(default_factory=list)
    path: Optional[Path] = None  # the file it was read from


def _fail(path: Path, where: str, key: str, value, allowed: str) -> None:
    raise ReferenceError(f"{path}: {where}: {key}={value!r} is not allowed: {allowed}")


def _positive_int(value) -> bool:
    return isinstance(value, int) and not isinstance(value, bool) and value >= 1


def read_rows(path: Path, kind: str, source: str, row_keys, row_shape: str):
    """A reference-style file's ``source`` and its rows, each with where it is ("row N"): the YAML read, the
    source and the non-empty list of rows checked, and in each row its keys (of ``row_keys``), its env and its
    variant (:class:`ReferenceError` for the first bad one). ``kind`` and ``source`` name the file and what its
    source says in the message, ``row_shape`` what a row holds."""
    try:
        data = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as err:
        raise ReferenceError(f"{path}: cannot be read as YAML ({type(err).__name__})") from None
    if not isinstance(data, dict) or not isinstance(data.get("source"), str) or not data["source"].strip():
        raise ReferenceError(f"{path}: a {kind} file is a mapping with a `source` ({source}) and `rows`")
    rows = data.get("rows")
    if not isinstance(rows, list) or not rows:
        _fail(path, "the file", "rows", rows, "a non-empty list of rows")
    checked = []
    for index, row in enumerate(rows):
        where = f"row {index}"
        if not isinstance(row, dict):
            _fail(path, where, "row", row, f"a mapping of {row_shape}")
        unknown = sorted(set(row) - set(row_keys))
        if unknown:
            _fail(path, where, unknown[0], row[unknown[0]], f"one of the keys {sorted(row_keys)}")
        if not isinstance(row.get("env"), str):
            _fail(path, where, "env", row.get("env"), "the env option herlab runs it as (fetch_slide, bit_flip, ...)")
        if not isinstance(row.get("variant"), dict) or not row["variant"]:
            _fail(path, where, "variant", row.get("variant"), "a mapping of config keys to values, e.g. {buffer: her}")
        checked.append((where, row))
    return data["source"], checked


def load_reference(path: Path) -> Reference:
    """The reference file at ``path``, every row checked (:class:`ReferenceError` for the first bad one)."""
    path = Path(path)
    source, rows = read_rows(path, "reference", "the seed and where in it", ROW_KEYS,
                             "env, variant, value or claim, measure, epochs, workers")
    parsed = []
    for where, row in rows:
        value, claim = row.get("value"), row.get("claim")
        if (value is None) == (claim is None):
            _fail(path, where, "value", value, "a number in [0, 1] or a `claim` (the seed's words), one of the two")
        if value is not None and (isinstance(value, bool) or not isinstance(value, (int, float))
                                  or not 0.0 <= value <= 1.0):
            _fail(path, where, "value", value, "a success rate in [0, 1] (31.5% is 0.315)")
        if claim is not None and (not isinstance(claim, str) or not claim.strip()):
            _fail(path, where, "claim", claim, "the seed's words, as text")
        if not isinstance(row.get("paraphrase", False), bool) or (row.get("paraphrase") and claim is None):
            _fail(path, where, "paraphrase", row.get("paraphrase"), "true or false, and only beside a `claim`")
        if row.get("measure") not in MEASURES:
            _fail(path, where, "measure", row.get("measure"), f"one of {list(MEASURES)}")
        for key in ("epochs", "workers", "seeds"):
            if row.get(key) is not None and not _positive_int(row[key]):
                _fail(path, where, key, row[key], "an integer >= 1 (the seed's budget), or null where the seed does "
                      "not say")
        inferred = row.get("inferred", [])
        if not isinstance(inferred, list) or any(key not in INFERABLE or row.get(key) is None for key in inferred):
            _fail(path, where, "inferred", inferred, f"a list of {list(INFERABLE)} that the row gives a value for: "
                  "the budget values that are herlab's inference, not the seed's words")
        if value is not None and (row.get("epochs") is None or row.get("workers") is None):
            _fail(path, where, "epochs" if row.get("epochs") is None else "workers", None,
                  "an integer >= 1: a number is quoted with the budget it was measured at")
        parsed.append(ReferenceRow(env=row["env"], variant=dict(row["variant"]), measure=row["measure"],
                                   epochs=row.get("epochs"), workers=row.get("workers"),
                                   value=None if value is None else float(value), claim=claim,
                                   paraphrase=bool(row.get("paraphrase", False)),
                                   seeds=row.get("seeds"), task=row.get("task"), note=row.get("note"),
                                   inferred=tuple(inferred)))
    return Reference(source=source, rows=parsed, path=path)


def budget_fraction(row: ReferenceRow, epochs: int, workers: int) -> Optional[float]:
    """The share of the seed's budget a herlab run had, in episodes: (epochs x workers) over the seed's, for epochs
    of the same length; None where the seed does not give its budget."""
    if row.epochs is None or row.workers is None:
        return None
    return (epochs * workers) / (row.epochs * row.workers)
