"""Aggregate statistics over envs and seeds, after rliable (Agarwal et al. 2021, "Deep RL at the edge of the
statistical precipice"), written in numpy because ``rliable.library`` does not import beside pandas 3.

Inputs are, per variant, one array per env (task) of per-seed values: final scores (``scores_per_task``: a list of
1-D arrays) or success curves (a list of runs x evaluations arrays). Every interval is a 95% percentile interval of
a *stratified* bootstrap: each resample draws, within each env separately, as many runs as that env has, with
replacement, so a resample never moves a run from one env to another and keeps each env's number of runs.

The bootstrap is vectorized over repetitions (a resample is a row of an index or run-count matrix), so rliable's
default of 50,000 repetitions (``DEFAULT_REPS``) is kept: on 2 shared cores all four aggregates of a preset-sized
sweep (3 envs x 3 variants x 3 seeds, 300 evaluations) take about 5 s, most of it the sample-efficiency curve.
Two bootstrap seeds at 50,000 moved the aggregate-metric bounds of such sweeps by at most 0.005 (5,000: up to
0.03, so fewer repetitions are not offered by default). Statistics that take few values (a profile's fraction of
3 runs, P(X > Y) of 3 x 3 runs) have a stepped bootstrap distribution: where a 2.5% or 97.5% point falls on a step,
any number of repetitions may put the bound on either side of it, as in rliable.

Definitions (all scores are success rates in [0, 1], so no normalization is needed):

- median, IQM: over all runs of all envs pooled (IQM: the mean of the middle 50%, 25% trimmed each side);
- mean, optimality gap (mean of max(0, 1 - score)), performance profile (fraction of runs with score > tau):
  the mean over envs of each env's value, so every env weighs the same; with the same number of seeds in every env
  (rliable's setting) this equals the pooled value, as in rliable;
- probability of improvement P(X > Y): per env, the Mann-Whitney U of X's runs over Y's runs / (n m), ties
  (equal within ``analysis.stats.FLOAT_TOLERANCE``) counting half, averaged over envs
  (``analysis.stats.probability_of_improvement``); X and Y are resampled independently within each env.
"""

from __future__ import annotations

import itertools
import zlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np
import pandas as pd

from analysis import figures
from analysis.stats import (
    FLOAT_TOLERANCE,
    METRIC_NAMES,
    METRICS,
    Final,
    finite_scores,
    pairwise_wins,
    probability_of_improvement,
)
from analysis.tables import curves, final_scores, to_markdown

DEFAULT_REPS = 50_000  # rliable's default number of bootstrap repetitions
CONFIDENCE = 0.95
TAUS = np.linspace(0.0, 1.0, 101)  # performance-profile thresholds
MAX_CURVE_POINTS = 50  # sample-efficiency curve: at most this many evaluation indices, evenly spread, last kept
_CHUNK_ELEMENTS = 4_000_000  # resampled values held at once (bounds memory; ~32 MB of float64)



# --- statistics, vectorized over leading axes (one row per bootstrap resample) -----------------------------------

def iqm_along(values: np.ndarray, axis: int = -1) -> np.ndarray:
    """Interquartile mean along ``axis``: floor(n/4) values cut from each end (scipy's trim_mean(0.25), rliable)."""
    values = np.moveaxis(np.asarray(values, dtype=float), axis, -1)
    n = values.shape[-1]
    cut = int(0.25 * n)
    if cut == 0:
        return values.mean(axis=-1)
    part = np.partition(values, (cut, n - cut - 1), axis=-1)
    return part[..., cut:n - cut].mean(axis=-1)


def _pooled(tasks: Sequence[np.ndarray]) -> np.ndarray:
    return np.concatenate(tasks, axis=-1)


def aggregate_median(tasks: Sequence[np.ndarray]) -> np.ndarray:
    return np.median(_pooled(tasks), axis=-1)


def aggregate_iqm(tasks: Sequence[np.ndarray]) -> np.ndarray:
    return iqm_along(_pooled(tasks), axis=-1)


def aggregate_mean(tasks: Sequence[np.ndarray]) -> np.ndarray:
    return np.mean([task.mean(axis=-1) for task in tasks], axis=0)


def aggregate_optimality_gap(tasks: Sequence[np.ndarray], gamma: float = 1.0) -> np.ndarray:
    """How far below ``gamma`` (perfect success) the runs stay: mean of max(0, gamma - score)."""
    return np.mean([np.maximum(0.0, gamma - task).mean(axis=-1) for task in tasks], axis=0)


AGGREGATORS: Dict[str, Callable[[Sequence[np.ndarray]], np.ndarray]] = {
    "median": aggregate_median,
    "iqm": aggregate_iqm,
    "mean": aggregate_mean,
    "optimality_gap": aggregate_optimality_gap,
}


def exceeds(scores: np.ndarray, taus: np.ndarray) -> np.ndarray:
    """(..., n, T) [score > tau]: a score equal to tau within ``analysis.stats.FLOAT_TOLERANCE`` does not exceed it
    (0.46 from 5 evaluations can read 0.4600000000000001)."""
    return np.asarray(scores, dtype=float)[..., None] > np.asarray(taus, dtype=float) + FLOAT_TOLERANCE


def profile_fractions(tasks: Sequence[np.ndarray], taus: np.ndarray = TAUS) -> np.ndarray:
    """Fraction of runs with score > tau (see :func:`exceeds`), for each tau (last axis), averaged over envs."""
    return np.mean([exceeds(task, taus).mean(axis=-2) for task in tasks], axis=0)


# --- the stratified bootstrap --------------------------------------------------------------------------------------

def rng_for(seed: int, *names: str) -> np.random.Generator:
    """A generator fixed by ``seed`` and the names (e.g. a variant): adding a variant changes no other's CI."""
    return np.random.default_rng([seed, *(zlib.crc32(name.encode()) for name in names)])


def stratified_indices(sizes: Sequence[int], reps: int, rng: np.random.Generator) -> List[np.ndarray]:
    """For each env of ``sizes[t]`` runs, a (reps, sizes[t]) matrix of run indices drawn with replacement from that
    env's own runs: the stratified bootstrap's resamples, one per row."""
    return [rng.integers(0, size, size=(reps, size)) for size in sizes]


def counts_of(indices: np.ndarray, size: int) -> np.ndarray:
    """(reps, size) multiplicities of a (reps, k) index matrix: how often each run is drawn in each resample."""
    reps = indices.shape[0]
    flat = (np.arange(reps)[:, None] * size + indices).ravel()
    return np.bincount(flat, minlength=reps * size).reshape(reps, size)


def stratified_counts(sizes: Sequence[int], reps: int, rng: np.random.Generator) -> List[np.ndarray]:
    """The stratified resamples as multiplicities: for each env, a (reps, sizes[t]) matrix of how often each of its
    runs is drawn; each row sums to the env's own number of runs (a resample never moves a run to another env)."""
    return [counts_of(idx, size) for idx, size in zip(stratified_indices(sizes, reps, rng), sizes)]


def _chunks(reps: int, per_rep: int):
    step = max(1, _CHUNK_ELEMENTS // max(1, per_rep))
    for start in range(0, reps, step):
        yield min(step, reps - start)


def bootstrap_distribution(tasks: Sequence[np.ndarray], statistic, reps: int, rng: np.random.Generator) -> np.ndarray:
    """``statistic`` of ``reps`` stratified resamples of ``tasks`` (each an array whose first axis is runs; a
    curve task is runs x evaluations). Returns an array (reps, ...) of the statistic's values."""
    tasks = [np.asarray(t, dtype=float) for t in tasks]
    per_rep = sum(t.size for t in tasks)
    out = []
    for size in _chunks(reps, per_rep):
        indices = stratified_indices([len(t) for t in tasks], size, rng)
        resampled = [task[idx] for task, idx in zip(tasks, indices)]  # (size, n_t) or (size, n_t, T)
        if resampled[0].ndim == 3:  # curves: runs on the last axis, evaluations before them
            resampled = [np.swapaxes(r, 1, 2) for r in resampled]
        out.append(statistic(resampled))
    return np.concatenate(out, axis=0)


def percentile_interval(distribution: np.ndarray, confidence: float = CONFIDENCE) -> Tuple[np.ndarray, np.ndarray]:
    alpha = (1.0 - confidence) / 2.0
    low, high = np.quantile(distribution, [alpha, 1.0 - alpha], axis=0)
    return low, high


def _tasks(scores_per_task: Sequence[Sequence[float]]) -> List[np.ndarray]:
    tasks = [np.asarray(s, dtype=float) for s in scores_per_task]
    if not tasks or any(t.shape[0] == 0 for t in tasks):
        raise ValueError("every env needs at least one run")
    return tasks


# --- what the report shows ------------------------------------------------------------------------------------------

def interval_estimates(scores: Mapping[str, Sequence[Sequence[float]]], reps: int = DEFAULT_REPS, seed: int = 0,
                       confidence: float = CONFIDENCE) -> pd.DataFrame:
    """Per variant: median, IQM, mean and optimality gap of the final scores with stratified bootstrap CIs.

    ``scores``: variant -> list (one per env) of per-seed final scores. All four metrics are computed on the same
    resamples. Returns one row per variant: variant, envs, runs, then METRIC, METRIC_low, METRIC_high.
    """
    rows = []
    for variant, per_task in scores.items():
        tasks = _tasks(per_task)
        row = {"variant": variant, "envs": len(tasks), "runs": int(sum(len(t) for t in tasks))}
        rng = rng_for(seed, variant)
        both = lambda resampled: np.stack([AGGREGATORS[m](resampled) for m in METRICS], axis=-1)  # noqa: E731
        low, high = percentile_interval(bootstrap_distribution(tasks, both, reps, rng), confidence)
        for i, metric in enumerate(METRICS):
            row[metric] = float(AGGREGATORS[metric](tasks))
            row[f"{metric}_low"], row[f"{metric}_high"] = float(low[i]), float(high[i])
        rows.append(row)
    columns = ["variant", "envs", "runs"] + [f"{m}{s}" for m in METRICS for s in ("", "_low", "_high")]
    return pd.DataFrame(rows, columns=columns)


def performance_profiles(scores: Mapping[str, Sequence[Sequence[float]]], taus: np.ndarray = TAUS,
                         reps: int = DEFAULT_REPS, seed: int = 0, confidence: float = CONFIDENCE) -> Dict[str, dict]:
    """Per variant: {"tau", "fraction", "low", "high"}: the fraction of runs whose final score exceeds tau, with its
    stratified bootstrap CI."""
    taus = np.asarray(taus, dtype=float)
    out = {}
    for variant, per_task in scores.items():
        tasks = _tasks(per_task)
        point = profile_fractions(tasks, taus)
        if all(len(t) == 1 for t in tasks):  # one run per env: every resample is the sample itself
            low = high = point
        else:
            # Between two neighbouring scores the fraction does not change with tau: bootstrap each distinct
            # column of [score > tau] once. A resample's fraction in an env is counts @ [score > tau] / n.
            above = np.concatenate([exceeds(t, taus) for t in tasks], axis=0)
            columns, inverse = np.unique(above, axis=1, return_inverse=True)
            blocks = np.cumsum([0] + [len(t) for t in tasks])
            weights = [columns[a:b].astype(float) / (b - a) for a, b in zip(blocks[:-1], blocks[1:])]
            rng = rng_for(seed, variant)
            distribution = []
            for size in _chunks(reps, int(blocks[-1]) + columns.shape[1]):
                counts = stratified_counts([len(t) for t in tasks], size, rng)
                distribution.append(np.mean([c @ w for c, w in zip(counts, weights)], axis=0))
            low, high = percentile_interval(np.concatenate(distribution), confidence)
            low, high = low[inverse.ravel()], high[inverse.ravel()]
        out[variant] = {"tau": taus, "fraction": point, "low": low, "high": high}
    return out


def _improvement_distribution(x: np.ndarray, y: np.ndarray, reps: int, rng: np.random.Generator) -> np.ndarray:
    """(reps,) P(X > Y) of one env's resamples, X's and Y's runs drawn independently: sum_ij cx_i cy_j S_ij / (n m),
    S_ij of :func:`analysis.stats.pairwise_wins`."""
    wins = pairwise_wins(x, y) / (len(x) * len(y))
    out = []
    for size in _chunks(reps, len(x) + len(y)):
        cx, cy = stratified_counts([len(x), len(y)], size, rng)
        out.append(((cx @ wins) * cy).sum(axis=1))
    return np.concatenate(out)


def probability_of_improvement_ci(x_per_task: Sequence[Sequence[float]], y_per_task: Sequence[Sequence[float]],
                                  reps: int = DEFAULT_REPS, rngs: Optional[Sequence[np.random.Generator]] = None,
                                  confidence: float = CONFIDENCE) -> Tuple[float, float, float]:
    """P(X > Y) averaged over envs, and its CI: X's and Y's runs resampled independently within each env
    (``rngs``: one generator per env)."""
    xs, ys = _tasks(x_per_task), _tasks(y_per_task)
    if len(xs) != len(ys):
        raise ValueError("X and Y need the same envs")
    rngs = rngs or [np.random.default_rng([0, i]) for i in range(len(xs))]
    point = probability_of_improvement(xs, ys)
    if all(len(x) == 1 and len(y) == 1 for x, y in zip(xs, ys)):  # nothing to resample
        return point, point, point
    distribution = np.mean([_improvement_distribution(x, y, reps, r) for x, y, r in zip(xs, ys, rngs)], axis=0)
    low, high = percentile_interval(distribution, confidence)
    return point, float(low), float(high)


def improvement_ci_table(scores_by: Mapping[Tuple[str, str], Sequence[float]], order: Sequence[str],
                         reps: int = DEFAULT_REPS, seed: int = 0, all_envs: str = "all envs") -> pd.DataFrame:
    """P(X > Y) of final scores with CIs for every ordered pair of variants, per env and over the envs both ran
    (when more than one). ``scores_by``: (env, variant) -> per-seed final scores. Each env's resamples are drawn
    once per pair; the all-envs interval averages them env by env (stratified). P(Y > X) = 1 - P(X > Y) exactly
    (ties count half), so the reverse row of a pair reuses its resamples."""
    envs = sorted({env for env, _ in scores_by})
    rows = []

    def add(name, x, y, p, distribution, n_x, n_y):
        if distribution is None:
            low = high = p
        else:
            low, high = (float(b) for b in percentile_interval(distribution))
        rows.append({"env": name, "variant_x": x, "variant_y": y, "p_x_better": p, "low": low, "high": high,
                     "runs_x": n_x, "runs_y": n_y})
        rows.append({"env": name, "variant_x": y, "variant_y": x, "p_x_better": 1.0 - p, "low": 1.0 - high,
                     "high": 1.0 - low, "runs_x": n_y, "runs_y": n_x})

    for x, y in itertools.combinations(order, 2):
        shared = [env for env in envs if (env, x) in scores_by and (env, y) in scores_by]
        per_env = []
        for env in shared:
            sx, sy = np.asarray(scores_by[(env, x)], float), np.asarray(scores_by[(env, y)], float)
            p = probability_of_improvement([sx], [sy])
            single = len(sx) == 1 and len(sy) == 1
            distribution = None if single else _improvement_distribution(sx, sy, reps, rng_for(seed, env, x, y))
            per_env.append((p, distribution, sx, sy))
            add(env, x, y, p, distribution, len(sx), len(sy))
        if len(shared) > 1:
            p = float(np.mean([e[0] for e in per_env]))
            if all(e[1] is None for e in per_env):
                distribution = None
            else:
                distribution = np.mean([np.full(reps, e[0]) if e[1] is None else e[1] for e in per_env], axis=0)
            add(all_envs, x, y, p, distribution, sum(len(e[2]) for e in per_env), sum(len(e[3]) for e in per_env))
    return pd.DataFrame(rows, columns=["env", "variant_x", "variant_y", "p_x_better", "low", "high", "runs_x",
                                       "runs_y"])


def curve_indices(n_evaluations: int, max_points: int = MAX_CURVE_POINTS) -> np.ndarray:
    """Evaluation indices a sample-efficiency curve shows: all, or ``max_points`` evenly spread with the last."""
    if n_evaluations <= max_points:
        return np.arange(n_evaluations)
    return np.unique(np.linspace(0, n_evaluations - 1, max_points).round().astype(int))


def sample_efficiency(curves_per_task: Mapping[str, Sequence[Tuple[np.ndarray, np.ndarray]]],
                      reps: int = DEFAULT_REPS, seed: int = 0, confidence: float = CONFIDENCE,
                      max_points: int = MAX_CURVE_POINTS) -> Dict[str, dict]:
    """Per variant: IQM over all envs' runs of the test success at each evaluation index, with stratified
    bootstrap CIs (whole runs are resampled within their env, the same runs at every index).

    ``curves_per_task``: variant -> list (one per env) of (x, success): x the mean env steps per evaluation,
    success a runs x evaluations array. Runs are aligned by evaluation index and cut to the evaluations every env
    has; x is the mean over all runs of the env steps at that index. Returns {"x", "index", "iqm", "low",
    "high", "runs"}.
    """
    out = {}
    for variant, per_task in curves_per_task.items():
        n_eval = min(np.asarray(success).shape[1] for _, success in per_task)
        index = curve_indices(n_eval, max_points)
        tasks = _tasks([np.asarray(success, dtype=float)[:, index] for _, success in per_task])
        weights = np.array([len(t) for t in tasks], dtype=float)
        x = np.average([np.asarray(xs, dtype=float)[index] for xs, _ in per_task], axis=0, weights=weights)
        pooled = np.concatenate(tasks, axis=0)  # all runs x evaluations
        point = iqm_along(pooled, axis=0)
        if len(pooled) == len(tasks):  # one run per env
            low = high = point
        else:
            low, high = percentile_interval(
                _bootstrap_iqm_curve(pooled, [len(t) for t in tasks], reps, rng_for(seed, variant)), confidence)
        out[variant] = {"x": x, "index": index, "iqm": point, "low": low, "high": high, "runs": int(weights.sum()),
                        "evaluations": int(n_eval)}
    return out


def weighted_iqm(values: np.ndarray, counts: np.ndarray) -> np.ndarray:
    """IQM of resamples given as multiplicities of ascending ``values`` (..., V): ``counts`` (reps, ..., V), each
    resample's counts summing to N over V. The resample's sorted sequence repeats value k counts[k] times; the IQM
    averages its positions [cut, N - cut), cut = floor(N / 4), so value k weighs its overlap with them."""
    n = int(round(float(counts.sum(axis=-1).flat[0])))
    cut = int(0.25 * n)
    end = np.cumsum(counts, axis=-1)
    start = end - counts
    np.minimum(end, n - cut, out=end)
    np.maximum(start, cut, out=start)
    end -= start
    np.maximum(end, 0, out=end)  # the overlap of value k's positions with the middle half
    return (end * values).sum(axis=-1) / (n - 2 * cut)


def _bootstrap_iqm_curve(pooled: np.ndarray, sizes: Sequence[int], reps: int, rng) -> np.ndarray:
    """(reps, evaluations) IQMs of stratified resamples of whole runs (the same runs at every evaluation).

    Success rates take few distinct values (10 test episodes: 11), so each evaluation's runs are grouped by value:
    one matrix product turns a resample's run counts into counts per (evaluation, distinct value)."""
    n_runs, n_eval = pooled.shape
    if int(0.25 * n_runs) == 0:  # fewer than 4 runs: nothing is trimmed, the IQM is the mean, linear in the counts
        out = [np.concatenate(stratified_counts(sizes, size, rng), axis=1) @ pooled / n_runs
               for size in _chunks(reps, n_runs + n_eval)]
        return np.concatenate(out, axis=0)
    distinct = [np.unique(pooled[:, t]) for t in range(n_eval)]
    width = max(len(d) for d in distinct)
    values = np.zeros((n_eval, width), dtype=np.float32)  # float32 halves the work; exact for counts <= 2^24
    onehot = np.zeros((n_runs, n_eval, width), dtype=np.float32)
    for t, d in enumerate(distinct):
        values[t, :len(d)] = d  # padding slots keep a count of 0, so they weigh nothing
        onehot[np.arange(n_runs), t, np.searchsorted(d, pooled[:, t])] = 1.0
    onehot = onehot.reshape(n_runs, n_eval * width)
    out = []
    for size in _chunks(reps, n_eval * width * 4):
        counts = np.concatenate(stratified_counts(sizes, size, rng), axis=1).astype(np.float32)  # (size, runs)
        grouped = (counts @ onehot).reshape(size, n_eval, width)
        out.append(weighted_iqm(values, grouped))
    return np.concatenate(out, axis=0).astype(float)


def shared_envs(scores_by: Mapping[Tuple[str, str], object], variants: Sequence[str]) -> List[str]:
    """The envs every variant ran: the tasks an aggregate over envs compares variants on."""
    envs = sorted({env for env, _ in scores_by})
    return [env for env in envs if all((env, v) in scores_by for v in variants)]


def bound_stability(scores: Mapping[str, Sequence[Sequence[float]]], reps: int, seeds: Sequence[int] = (0, 1)) -> float:
    """The largest difference between CI bounds (any variant, any metric) of the interval estimates computed with
    two bootstrap seeds: how far the Monte Carlo error of ``reps`` repetitions moves a bound."""
    tables = [interval_estimates(scores, reps=reps, seed=s) for s in seeds]
    bounds = [c for c in tables[0].columns if c.endswith(("_low", "_high"))]
    return float(max(np.abs(tables[0][bounds].to_numpy() - t[bounds].to_numpy()).max() for t in tables[1:]))


# --- the report's aggregate files -------------------------------------------------------------------------------

@dataclass
class AggregateFiles:
    """What :func:`write_aggregates` wrote, for the report's README."""

    written: List[Path] = field(default_factory=list)
    envs: List[str] = field(default_factory=list)  # the envs every variant ran: the tasks aggregated over
    variants: List[str] = field(default_factory=list)
    subtitle: str = ""
    metrics_markdown: str = ""
    improvement_markdown: str = ""
    figures: Dict[str, str] = field(default_factory=dict)  # stem -> one-line caption
    skipped: str = ""  # why no aggregate was drawn, when none was


def _ci_text(point: float, low: float, high: float, single: bool = False) -> str:
    """"estimate [low, high]"; ``single`` (one seed per env: nothing was resampled): "estimate (1 seed: no CI)"."""
    if np.isnan(point):
        return "—"
    if single:
        return f"{point:.3f} (1 seed: no CI)"
    return f"{point:.3f} [{low:.3f}, {high:.3f}]"


def metrics_display(table: pd.DataFrame, names: Mapping[str, str]) -> pd.DataFrame:
    """aggregate_metrics.md: one row per variant, each metric as "estimate [95% CI]"."""
    out = {"variant": [names.get(v, v) for v in table.variant], "envs": table.envs.astype(str),
           "runs": table.runs.astype(str)}
    for metric in METRICS:
        header = METRIC_NAMES[metric] + (" (lower is better)" if metric == "optimality_gap" else "") + " [95% CI]"
        out[header] = [_ci_text(p, lo, hi, runs == envs) for p, lo, hi, runs, envs in
                       zip(table[metric], table[f"{metric}_low"], table[f"{metric}_high"], table.runs, table.envs)]
    return pd.DataFrame(out)


def write_aggregates(included: pd.DataFrame, out: Path, final: Final, order: Sequence[str],
                     styles: Dict[str, dict], labels: Mapping[str, str] = (), reps: int = DEFAULT_REPS,
                     seed: int = 0) -> AggregateFiles:
    """The aggregate files of a report, from the completed runs' long table: aggregate_metrics.csv/.md/.png/.pdf,
    performance_profile.png/.pdf, probability_of_improvement_ci.csv/.md and probability_of_improvement.png/.pdf
    (two or more variants), sample_efficiency.png/.pdf. Aggregates are over the envs every variant ran."""
    result = AggregateFiles()
    scores_by = {key: finite_scores(values) for key, values in final_scores(included, final).items()}
    scores_by = {key: values for key, values in scores_by.items() if len(values)}
    variants = [v for v in order if any(key[1] == v for key in scores_by)]
    envs = shared_envs(scores_by, variants)
    if not variants or not envs:
        result.skipped = ("no env was run by every variant, so no aggregate compares them alike" if variants
                          else "no run has a final success")
        return result
    result.envs, result.variants = envs, variants
    names = figures.display_names(variants, labels)
    seeds = sorted({len(scores_by[(e, v)]) for e in envs for v in variants})
    env_text = ", ".join(figures.env_display(e, labels) for e in envs)
    seed_text = f"{seeds[0]}" if len(seeds) == 1 else f"{seeds[0]}–{seeds[-1]}"
    where = f"{len(envs)} envs" if len(envs) > 1 else f"1 env ({env_text})"
    scope = f"{where} × {seed_text} seed{'s' if seeds[-1] > 1 else ''} per variant"
    if seeds[-1] == 1:
        intervals = "no CIs: 1 seed per env leaves nothing to resample"
    else:
        intervals = f"95% stratified bootstrap CIs ({reps:,} resamples)"
        if seeds[0] == 1:
            intervals += "; an env with 1 seed adds no spread"
    measure = f"mean of the {final.label()}" if final.measure == "last" else final.label()
    result.subtitle = f"{scope}; final success: {measure}\n{intervals}"
    curve_subtitle = f"{scope}\n{intervals}"
    per_variant = {v: [scores_by[(e, v)] for e in envs] for v in variants}

    table = interval_estimates(per_variant, reps=reps, seed=seed)
    table.insert(1, "display", [names[v] for v in table.variant])
    table.to_csv(out / "aggregate_metrics.csv", index=False)
    result.metrics_markdown = to_markdown(metrics_display(table, names))
    (out / "aggregate_metrics.md").write_text(result.metrics_markdown)
    result.written += [out / "aggregate_metrics.csv", out / "aggregate_metrics.md"]
    result.written += figures.plot_aggregate_metrics(table, out / "aggregate_metrics", variants, styles, labels,
                                                     result.subtitle)
    result.figures["aggregate_metrics"] = (
        "Median, IQM (mean of the middle 50% of runs), mean and optimality gap (mean shortfall from success 1) of "
        "the runs' final success over all envs and seeds; bars: 95% stratified bootstrap CIs.")

    profiles = performance_profiles(per_variant, reps=reps, seed=seed)
    runs = {v: int(sum(len(s) for s in per_variant[v])) for v in variants}
    result.written += figures.plot_performance_profiles(profiles, out / "performance_profile", variants, styles,
                                                        labels, result.subtitle, runs)
    result.figures["performance_profile"] = (
        "Fraction of runs (envs weighted equally) whose final success exceeds τ, for τ from 0 to 1; a curve above "
        "another is better at every threshold; bands: 95% stratified bootstrap CIs.")

    if len(variants) > 1:
        improvement = improvement_ci_table({(e, v): scores_by[(e, v)] for e in envs for v in variants}, variants,
                                           reps=reps, seed=seed)
        improvement.insert(3, "display_x", [names[v] for v in improvement.variant_x])
        improvement.insert(4, "display_y", [names[v] for v in improvement.variant_y])
        improvement.to_csv(out / "probability_of_improvement_ci.csv", index=False)
        shown_env = "all envs" if len(envs) > 1 else envs[0]
        rank = {v: i for i, v in enumerate(variants)}
        shown = improvement[(improvement.env == shown_env)
                            & (improvement.variant_x.map(rank) < improvement.variant_y.map(rank))]
        result.improvement_markdown = to_markdown(pd.DataFrame({
            "X": shown.display_x, "Y": shown.display_y,
            "P(X > Y) [95% CI]": [_ci_text(p, lo, hi, a == b == len(envs)) for p, lo, hi, a, b in
                                  zip(shown.p_x_better, shown.low, shown.high, shown.runs_x, shown.runs_y)],
            "runs X / Y": [f"{a} / {b}" for a, b in zip(shown.runs_x, shown.runs_y)]}))
        (out / "probability_of_improvement_ci.md").write_text(result.improvement_markdown)
        result.written += [out / "probability_of_improvement_ci.csv", out / "probability_of_improvement_ci.md"]
        result.written += figures.plot_probability_of_improvement(improvement, out / "probability_of_improvement",
                                                                  variants, styles, labels, shown_env,
                                                                  result.subtitle, n_envs=len(envs))
        result.figures["probability_of_improvement"] = (
            "Probability that a run of X ends with higher final success than a run of Y on the same env (ties count "
            "half), averaged over envs; 0.5 is no difference; bars: 95% stratified bootstrap CIs.")

    env_curves = curves(included, "env_steps")
    curves_per_task = {v: [(env_curves[(e, v)]["x"], env_curves[(e, v)]["success"]) for e in envs]
                       for v in variants if all((e, v) in env_curves for e in envs)}
    efficiency = sample_efficiency(curves_per_task, reps=reps, seed=seed)
    thinned = [e for e in efficiency.values() if len(e["index"]) < e["evaluations"]]
    result.written += figures.plot_sample_efficiency(efficiency, out / "sample_efficiency", variants, styles, labels,
                                                     curve_subtitle)
    result.figures["sample_efficiency"] = (
        "IQM over all envs and seeds of the test success rate at each evaluation (runs aligned by evaluation "
        "index; x: mean env steps there), with 95% stratified bootstrap bands"
        + (f"; runs with more than {MAX_CURVE_POINTS} evaluations are shown at {MAX_CURVE_POINTS} evenly spread "
           "ones" if thinned else "")
        + ".")
    return result
