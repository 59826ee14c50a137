"""Statistics of final performance across seeds, after rliable (Agarwal et al. 2021) and the HGR authors.

rliable itself does not import beside herlab's pins (``rliable.library`` fails on pandas 3 through ``arch``), so
the few estimators herlab needs are written here and tested against hand-computed values.
"""

from __future__ import annotations

from typing import Dict, Optional, Sequence, Tuple

import numpy as np
from scipy import stats as scipy_stats


def iqm(scores: Sequence[float]) -> float:
    """Interquartile mean: the mean of the middle 50% of the scores (25% trimmed each side, as rliable)."""
    values = np.asarray(scores, dtype=float)
    if values.size == 0:
        return float("nan")
    return float(scipy_stats.trim_mean(values, proportiontocut=0.25))


def stratified_bootstrap_ci(
    scores_per_task: Sequence[Sequence[float]],
    statistic=iqm,
    confidence: float = 0.95,
    n_resamples: int = 2000,
    seed: int = 0,
) -> Tuple[float, float]:
    """Percentile CI of ``statistic`` over all runs, resampling runs with replacement *within each task*."""
    tasks = [np.asarray(s, dtype=float) for s in scores_per_task if len(s)]
    if not tasks:
        return float("nan"), float("nan")
    rng = np.random.default_rng(seed)
    estimates = np.empty(n_resamples)
    for b in range(n_resamples):
        resampled = [task[rng.integers(0, len(task), len(task))] for task in tasks]
        estimates[b] = statistic(np.concatenate(resampled))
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


def probability_of_improvement(x_per_task: Sequence[Sequence[float]], y_per_task: Sequence[Sequence[float]]) -> float:
    """P(X > Y): for each task, the Mann-Whitney U of X over Y divided by n*m (ties count half), averaged over
    tasks (rliable's definition)."""
    per_task = []
    for x, y in zip(x_per_task, y_per_task):
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        if len(x) == 0 or len(y) == 0:
            continue
        greater = (x[:, None] > y[None, :]).sum()
        ties = (x[:, None] == y[None, :]).sum()
        per_task.append((greater + 0.5 * ties) / (len(x) * len(y)))
    return float(np.mean(per_task)) if per_task else float("nan")


def steps_to_threshold(steps: Sequence[float], success: Sequence[float], threshold: float) -> Optional[float]:
    """The first x at which the (mean) success curve reaches ``threshold``; None when it never does."""
    steps, success = np.asarray(steps, dtype=float), np.asarray(success, dtype=float)
    reached = np.flatnonzero(success >= threshold)
    return float(steps[reached[0]]) if reached.size else None


def final_score(success_rate: Sequence[float], last: int) -> float:
    """A run's final performance: the mean of its last ``last`` evaluations."""
    values = np.asarray(success_rate, dtype=float)
    return float(values[-last:].mean()) if values.size else float("nan")


def summarize_scores(scores: Sequence[float], seed: int = 0) -> Dict[str, float]:
    values = np.asarray(scores, dtype=float)
    low, high = stratified_bootstrap_ci([values], seed=seed)
    return {
        "mean": float(values.mean()),
        "std": float(values.std(ddof=1)) if len(values) > 1 else 0.0,
        "iqm": iqm(values),
        "iqm_low": low,
        "iqm_high": high,
    }
