"""``python -m analysis.precision_check RUNS_DIR``: the verdict of herlab's registered bfloat16 equality test.

The test is registered in benchmarks/README.md ("bfloat16 against float32") before its runs: the float32 and the
bfloat16 runs of one config and seeds, each scored by its mean test success over the first ``--epochs`` epochs.
D = mean over bfloat16 runs - mean over float32 runs, with a 95% percentile bootstrap interval (each arm's runs
resampled with replacement apart from the other's; 10,000 resamples; numpy generator seed 0). Epochs to 0.5 and to
0.9: the first epoch, counted from 1, whose test success reaches the threshold (``epochs + 1`` for a run that never
does), the median over each arm's runs. Equal when the interval lies inside [-margin, margin] and both medians
differ by at most one epoch, else not equal. The test decides at two points only, as registered: on the first
``MIN_SEEDS`` (5) seeds of each arm, unless their interval is wider than the margin allows (2 x margin), when
seeds 5-9 are added ("add seeds") and it decides on the first ``MAX_SEEDS`` (10), whatever the interval then.
With fewer than 5 seeds an arm, or between 6 and 9 after seeds were added, there is no verdict yet (the numbers of
all the runs are printed all the same).

Prints the verdict and writes ``verdict.md`` (``--out``, default RUNS_DIR/../verdict.md); exit 0 when it could be
computed, 2 on bad input (a path without runs, an arm missing, a run with fewer epochs than asked).
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, List, Optional, Sequence

import numpy as np

from analysis.runs import PRECISION_KEY, load_runs
from analysis.stats import steps_to_threshold

ARMS = ("float32", "bfloat16")
THRESHOLDS = (0.5, 0.9)
MIN_SEEDS = 5  # the registered test decides nothing on fewer seeds per arm
MAX_SEEDS = 10  # ... and adds seeds up to 10 per arm before it decides
RESAMPLES = 10_000


class PrecisionCheckError(ValueError):
    """Input the verdict cannot be computed from; the message names what and why."""


@dataclass
class ArmRuns:
    """One precision's runs: seed -> its test success after each of the first ``epochs`` epochs."""

    precision: str
    curves: Dict[int, np.ndarray]

    @property
    def scores(self) -> np.ndarray:
        """Each run's mean test success over the epochs, in seed order."""
        return np.array([self.curves[seed].mean() for seed in sorted(self.curves)])


def epochs_to(curve: np.ndarray, threshold: float) -> int:
    """The first epoch (counted from 1) whose success reaches ``threshold``; len(curve) + 1 when none does."""
    epoch = steps_to_threshold(np.arange(1, len(curve) + 1), curve, threshold)
    return int(epoch) if epoch is not None else len(curve) + 1


def difference_interval(x: np.ndarray, y: np.ndarray, resamples: int = RESAMPLES, seed: int = 0,
                        confidence: float = 0.95) -> tuple:
    """The 95% percentile bootstrap interval of mean(y) - mean(x), x and y resampled apart (not paired)."""
    rng = np.random.default_rng(seed)
    x_means = x[rng.integers(0, len(x), (resamples, len(x)))].mean(axis=1)
    y_means = y[rng.integers(0, len(y), (resamples, len(y)))].mean(axis=1)
    tail = (1.0 - confidence) / 2.0 * 100.0
    low, high = np.percentile(y_means - x_means, [tail, 100.0 - tail])
    return float(low), float(high)


@dataclass
class Verdict:
    difference: float
    interval: tuple
    medians: Dict[float, Dict[str, float]]  # threshold -> precision -> median epochs to it
    seeds: Dict[str, List[int]]
    margin: float
    epochs: int
    first_interval: Optional[tuple] = None  # the interval on the first MIN_SEEDS seeds an arm, where there are more

    @property
    def too_wide(self) -> bool:
        """Whether the interval is wider than the margin allows: it cannot lie inside it."""
        return self.interval[1] - self.interval[0] > 2 * self.margin

    @property
    def interval_inside(self) -> bool:
        return -self.margin <= self.interval[0] and self.interval[1] <= self.margin

    @property
    def epochs_agree(self) -> bool:
        return all(abs(m["bfloat16"] - m["float32"]) <= 1 for m in self.medians.values())

    @property
    def decision(self) -> str:
        """The registered rule's verdict on these seeds (:func:`verdict_of` gives it the runs the rule uses)."""
        n = min(len(s) for s in self.seeds.values())
        if n < MIN_SEEDS:
            return f"none yet: fewer than {MIN_SEEDS} seeds in an arm"
        if n == MIN_SEEDS and self.too_wide:
            return "add seeds"
        if self.first_interval is not None and n < MAX_SEEDS:  # seeds were added: only 10 decide, however narrow
            return (f"none yet: the interval on seeds 0-{MIN_SEEDS - 1} was wider than the margin, so the test "
                    f"decides on {MAX_SEEDS} seeds an arm ({n} so far)")
        return "equal" if self.interval_inside and self.epochs_agree else "not equal"


def read_arms(runs_dir: Path, epochs: int) -> Dict[str, ArmRuns]:
    """The float32 and bfloat16 runs under ``runs_dir``, their first ``epochs`` test successes each."""
    run_set = load_runs([runs_dir])
    if not run_set.included:
        raise PrecisionCheckError(f"no completed run under {runs_dir}")
    arms = {precision: ArmRuns(precision, {}) for precision in ARMS}
    for run in run_set.included:
        precision = str(run.config.get(PRECISION_KEY) or "float32")
        if precision not in arms:
            raise PrecisionCheckError(f"{run.folder}: algo.precision={precision!r}, not one of {list(ARMS)}")
        success = run.metrics["success_rate"].to_numpy(dtype=float)
        if len(success) < epochs:
            raise PrecisionCheckError(f"{run.folder} has {len(success)} epochs, fewer than --epochs={epochs}")
        seed = int(run.config["seed"])
        if seed in arms[precision].curves:
            raise PrecisionCheckError(f"{run.folder}: a second {precision} run of seed {seed}")
        arms[precision].curves[seed] = success[:epochs]
    for precision, arm in arms.items():
        if not arm.curves:
            raise PrecisionCheckError(f"no {precision} run under {runs_dir}: the test compares both precisions")
    return arms


def first_seeds(arms: Dict[str, ArmRuns], n: int) -> Dict[str, ArmRuns]:
    """Each arm's runs of its first ``n`` seeds."""
    return {p: ArmRuns(p, {seed: arm.curves[seed] for seed in sorted(arm.curves)[:n]}) for p, arm in arms.items()}


def verdict_of(arms: Dict[str, ArmRuns], margin: float, epochs: int) -> Verdict:
    """The verdict on the runs the registered rule decides on: the first 5 seeds an arm where their interval is
    narrow enough, else the first 10 once there are 10, else all the runs there are (no verdict yet)."""
    n = min(len(arm.curves) for arm in arms.values())
    if n > MIN_SEEDS:
        five = _verdict(first_seeds(arms, MIN_SEEDS), margin, epochs)
        if not five.too_wide:
            return five  # decided on 5 seeds; later seeds change nothing
        chosen = _verdict(first_seeds(arms, MAX_SEEDS), margin, epochs)
        chosen.first_interval = five.interval
        return chosen
    return _verdict(arms, margin, epochs)


def _verdict(arms: Dict[str, ArmRuns], margin: float, epochs: int) -> Verdict:
    x, y = arms["float32"].scores, arms["bfloat16"].scores
    medians = {t: {p: float(np.median([epochs_to(c, t) for c in arm.curves.values()])) for p, arm in arms.items()}
               for t in THRESHOLDS}
    return Verdict(difference=float(y.mean() - x.mean()), interval=difference_interval(x, y), medians=medians,
                   seeds={p: sorted(arm.curves) for p, arm in arms.items()}, margin=margin, epochs=epochs)


def verdict_text(verdict: Verdict, arms: Dict[str, ArmRuns], command: str) -> str:
    low, high = verdict.interval
    lines = [
        "# bfloat16 against float32: the registered equality test's verdict",
        "",
        f"Computed by `{command}` (analysis/precision_check.py; the test: benchmarks/README.md, "
        "\"bfloat16 against float32\").",
        "",
        "| precision | seeds | mean test success over epochs 1-%d, each seed | mean |" % verdict.epochs,
        "| --- | --- | --- | ---: |",
    ]
    used = {p: ArmRuns(p, {seed: arms[p].curves[seed] for seed in verdict.seeds[p]}) for p in arms}
    for precision, arm in used.items():
        scores = ", ".join(f"{s:.3f}" for s in arm.scores)
        lines.append(f"| {precision} | {', '.join(map(str, sorted(arm.curves)))} | {scores} | {arm.scores.mean():.3f} |")
    lines += [
        "",
        f"- D = bfloat16 − float32 = {verdict.difference:+.3f}, 95% bootstrap interval [{low:+.3f}, {high:+.3f}] "
        f"({RESAMPLES:,} resamples, arms apart): {'inside' if verdict.interval_inside else 'not inside'} "
        f"±{verdict.margin:g}.",
    ]
    if verdict.first_interval is not None:
        first_low, first_high = verdict.first_interval
        lines.append(f"- On seeds 0-{MIN_SEEDS - 1} the interval was [{first_low:+.3f}, {first_high:+.3f}], "
                     f"{first_high - first_low:.3f} wide: wider than the margin allows, so seeds were added.")
    for threshold, medians in verdict.medians.items():
        lines.append(f"- Median epochs to {threshold:g}: float32 {medians['float32']:g}, bfloat16 "
                     f"{medians['bfloat16']:g} ({verdict.epochs + 1} = not reached in {verdict.epochs} epochs); "
                     f"differ by {abs(medians['bfloat16'] - medians['float32']):g} (at most 1 allowed).")
    lines += ["", f"**Verdict: {verdict.decision}.**", ""]
    return "\n".join(lines)


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m analysis.precision_check", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("runs_dir", type=Path, help="the folder of the float32 and bfloat16 run folders")
    parser.add_argument("--epochs", type=int, default=15, help="the epochs each run is scored over (default 15)")
    parser.add_argument("--margin", type=float, default=0.05, help="the equality margin of D (default 0.05)")
    parser.add_argument("--out", type=Path, default=None, help="where to write verdict.md")
    args = parser.parse_args(argv)
    if args.epochs < 1 or not 0 < args.margin < 1:
        parser.error(f"--epochs={args.epochs} --margin={args.margin} is not allowed: an integer >= 1, a number in "
                     "(0, 1)")
    if not args.runs_dir.is_dir():
        print(f"analysis.precision_check: {args.runs_dir} is not a folder", file=sys.stderr)
        return 2
    try:
        arms = read_arms(args.runs_dir, args.epochs)
    except PrecisionCheckError as err:
        print(f"analysis.precision_check: {err}", file=sys.stderr)
        return 2
    verdict = verdict_of(arms, args.margin, args.epochs)
    shown = ["python -m analysis.precision_check", str(args.runs_dir)]
    shown += [f"--epochs {args.epochs}"] * (args.epochs != 15) + [f"--margin {args.margin:g}"] * (args.margin != 0.05)
    text = verdict_text(verdict, arms, " ".join(shown + ([f"--out {args.out}"] if args.out else [])))
    out = args.out or args.runs_dir.parent / "verdict.md"
    out.write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
