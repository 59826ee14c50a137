"""Statistics of final performance across seeds, after rliable (Agarwal et al. 2021) and the HGR authors.

rliable itself does not import beside herlab's pins (``rliable.library`` fails on pandas 3 through ``arch``), so
the few estimators herlab needs are written here and tested against hand-computed values.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, Optional, Sequence, Tuple

import numpy as np
from scipy import stats as scipy_stats

# The aggregate metrics of a report (rliable's): their keys and names in tables and figures.
METRICS = ("median", "iqm", "mean", "optimality_gap")
METRIC_NAMES = {"median": "Median", "iqm": "IQM", "mean": "Mean", "optimality_gap": "Optimality gap"}


def iqm(scores: Sequence[float]) -> float:
    """Interquartile mean: the mean of the middle 50% of the scores (25% trimmed each side, as rliable)."""
    values = np.asarray(scores, dtype=float)
    if values.size == 0:
        return float("nan")
    return float(scipy_stats.trim_mean(values, proportiontocut=0.25))


def stratified_bootstrap_ci(
    scores_per_task: Sequence[Sequence[float]],
    confidence: float = 0.95,
    n_resamples: int = 2000,
    seed: int = 0,
) -> Tuple[float, float]:
    """Percentile CI of the IQM over all runs, resampling runs with replacement *within each task*; all resamples
    at once (one (n_resamples, runs) matrix, the IQM of each row)."""
    tasks = [np.asarray(s, dtype=float) for s in scores_per_task if len(s)]
    if not tasks:
        return float("nan"), float("nan")
    rng = np.random.default_rng(seed)
    resampled = np.concatenate([task[rng.integers(0, len(task), (n_resamples, len(task)))] for task in tasks], axis=1)
    estimates = scipy_stats.trim_mean(resampled, proportiontocut=0.25, axis=1)
    alpha = (1.0 - confidence) / 2.0
    low, high = np.quantile(estimates, [alpha, 1.0 - alpha])
    return float(low), float(high)


def bootstrap_mean_ci(values: np.ndarray, confidence: float = 0.95, n_resamples: int = 1000, seed: int = 0):
    """Percentile bootstrap CI of the mean along axis 0 (runs), for each column (e.g. each epoch)."""
    values = np.asarray(values, dtype=float)
    rng = np.random.default_rng(seed)
    n = values.shape[0]
    means = np.stack([values[rng.integers(0, n, n)].mean(axis=0) for _ in range(n_resamples)])
    alpha = (1.0 - confidence) / 2.0
    return np.quantile(means, alpha, axis=0), np.quantile(means, 1.0 - alpha, axis=0)


# Final scores and curves are means of evaluation success rates, summed in different orders: two runs with the same
# test successes may differ in the last bit (0.46 as 0.4600000000000001 and as 0.45999999999999996). Values closer
# than this are equal, for a tie between runs and for a curve reaching a threshold.
FLOAT_TOLERANCE = 1e-9


def pairwise_wins(x: Sequence[float], y: Sequence[float]) -> np.ndarray:
    """(n, m) S_ij = [x_i > y_j] + [x_i = y_j] / 2 for scores x (n) and y (m), equal within FLOAT_TOLERANCE."""
    diff = np.asarray(x, dtype=float)[:, None] - np.asarray(y, dtype=float)[None, :]
    return np.where(np.abs(diff) <= FLOAT_TOLERANCE, 0.5, (diff > 0).astype(float))


def probability_of_improvement(x_per_task: Sequence[Sequence[float]], y_per_task: Sequence[Sequence[float]]) -> float:
    """P(X > Y): for each task, the Mann-Whitney U of X over Y divided by n*m (ties count half, see
    :func:`pairwise_wins`), averaged over tasks (rliable's definition). NaN scores are left out, never counted as
    losses; a task left with no score on either side is left out."""
    pairs = [(finite_scores(x), finite_scores(y)) for x, y in zip(x_per_task, y_per_task)]
    per_task = [pairwise_wins(x, y).mean() for x, y in pairs if len(x) and len(y)]
    return float(np.mean(per_task)) if per_task else float("nan")


# By default a run's final success averages this percentage of its last evaluations (at least one).
FINAL_PERCENT = 10


def steps_to_threshold(steps: Sequence[float], success: Sequence[float], threshold: float,
                       tolerance: float = FLOAT_TOLERANCE) -> Optional[float]:
    """The first x at which the (mean) success curve reaches ``threshold`` (within ``tolerance``, so that a curve
    at 0.5 computed as 0.49999999999999994 is not reported one evaluation late); None when it never does."""
    steps, success = np.asarray(steps, dtype=float), np.asarray(success, dtype=float)
    reached = np.flatnonzero(success >= threshold - tolerance)
    return float(steps[reached[0]]) if reached.size else None


def final_window(n_evals: int, last: Optional[int] = None) -> int:
    """How many of a run's last evaluations its final success averages: ``last`` (the HGR authors' "mean of the
    last N points"), by default the last :data:`FINAL_PERCENT` (10) percent, rounded down and at least one (1 of
    19, 2 of 20); never more than the run has."""
    if n_evals <= 0:
        return 0
    wanted = max(1, n_evals * FINAL_PERCENT // 100) if last is None else last
    return min(wanted, n_evals)


def final_window_label(last: Optional[int] = None) -> str:
    """The final-success window in words, for column headers: "last 10% of evals", "last N evals" or "last eval"."""
    if last is None:
        return f"last {FINAL_PERCENT}% of evals"
    return "last eval" if last == 1 else f"last {last} evals"


def final_score(success_rate: Sequence[float], last: Optional[int] = None) -> float:
    """A run's final performance, at the end of training: the mean of its last :func:`final_window` evaluations."""
    values = np.asarray(success_rate, dtype=float)
    used = final_window(values.size, last)
    return float(values[-used:].mean()) if used else float("nan")


def finite_scores(scores: Sequence[float]) -> np.ndarray:
    """The scores that are numbers: a NaN score is no result, so it is left out rather than compared (NaN > x and
    NaN == x are both false, which would count it as a loss)."""
    values = np.asarray(scores, dtype=float)
    return values[np.isfinite(values)]


def summarize_scores(scores: Sequence[float], seed: int = 0) -> Dict[str, float]:
    """n (the scores that are numbers; NaN ones are left out), mean, std, IQM and its 95% bootstrap CI. With one
    score std and CI are NaN, not 0 and [x, x]: one run measures no spread."""
    values = finite_scores(scores)
    nan = float("nan")
    summary = {"n": int(values.size), "mean": nan, "std": nan, "iqm": nan, "iqm_low": nan, "iqm_high": nan}
    if values.size:
        summary.update(mean=float(values.mean()), iqm=iqm(values))
    if values.size > 1:
        low, high = stratified_bootstrap_ci([values], seed=seed)
        summary.update(std=float(values.std(ddof=1)), iqm_low=low, iqm_high=high)
    return summary


# How a report scores each run (``--measure``): see :class:`Final`.
MEASURES = ("last", "highest", "average", "final_test")
MEASURE_LABELS = {"highest": "highest over training", "average": "average over training",
                  "final_test": "final policy's test"}


@dataclass(frozen=True)
class Final:
    """How a run's success is scored wherever a report compares runs (tables, aggregates, P(X > Y)).

    ``last`` (the default): the mean of its last evaluations (``last`` of them; by default the last 10%), the end of
    training. ``highest`` and ``average``: the highest and the mean test success over all of its evaluations, the HER
    paper's two measures in its Figure 6. ``final_test``: its final policy's test over
    ``budget.final_test_episodes`` episodes (run.json's ``final_test``; seed 002's Table 1); a run without one has
    no score.
    """

    measure: str = "last"
    last: Optional[int] = None

    def score(self, success_rate: Sequence[float], final_test: Optional[float] = None) -> float:
        values = np.asarray(success_rate, dtype=float)
        if self.measure == "final_test":
            return float("nan") if final_test is None or np.isnan(final_test) else float(final_test)
        if values.size == 0:
            return float("nan")
        if self.measure == "highest":
            return float(values.max())
        if self.measure == "average":
            return float(values.mean())
        return final_score(values, self.last)

    def evals_used(self, n_evals: int) -> int:
        """How many of a run's ``n_evals`` evaluations its score is taken over (0 for ``final_test``)."""
        if self.measure == "last":
            return final_window(n_evals, self.last)
        return n_evals if self.measure in ("highest", "average") else 0

    def label(self) -> str:
        """The measure in words, for column headers: "last 10% of evals", "highest over training", ..."""
        return final_window_label(self.last) if self.measure == "last" else MEASURE_LABELS[self.measure]
