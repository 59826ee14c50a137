"""Curves per (env, variant), the results table (HER+PER report Table 1 style) and probability of improvement.

Envs come in alphabetical order and variants in :func:`variant_order` (numbers by value: k=2 before k=16), in
every table; figures take the same order from :func:`variant_order`.
"""

from __future__ import annotations

import itertools
from typing import Dict, List, Optional

import numpy as np
import pandas as pd

from analysis.runs import value_sort_key, variant_label, variant_pairs
from analysis.stats import (
    Final,
    bootstrap_mean_ci,
    finite_scores,
    probability_of_improvement,
    steps_to_threshold,
    stratified_bootstrap_ci,
    summarize_scores,
)

THRESHOLDS = (0.5, 0.75, 0.95)
ALL_ENVS = "all envs"
# What the steps-to columns are computed from, said in their headers.
STEPS_STATISTIC = "mean curve"


def variant_order(table: pd.DataFrame) -> List[str]:
    """The variants of a long table (:func:`analysis.runs.long_table`, or rows of it) in the order tables and
    figures show them: by its ``variant_rank`` column, which sorts the variant keys' values with numbers by value
    (k=2, k=4, k=16); without that column, the labels sorted with their numbers by value."""
    if table.empty or "variant" not in table.columns:
        return []
    if "variant_rank" in table.columns:
        ranks = table.groupby("variant")["variant_rank"].min()
        return sorted(ranks.index, key=lambda v: (ranks[v], v))
    return sorted(set(table.variant), key=value_sort_key)


def _groups(table: pd.DataFrame):
    """((env, variant), rows) in report order: envs alphabetically, variants by :func:`variant_order`."""
    rank = {v: i for i, v in enumerate(variant_order(table))}
    groups = table.groupby(["env", "variant"], sort=False)
    return sorted(groups, key=lambda item: (str(item[0][0]), rank[item[0][1]]))


def curves(table: pd.DataFrame, x: str = "env_steps") -> Dict[tuple, dict]:
    """For each (env, variant), in report order: x per epoch (mean over runs), the runs x epochs matrix of
    success rates, and each run's final policy test (``final_tests``, NaN where it has none) with its last x
    (``final_x``).

    Only the epochs every run of the variant reached are kept, so each point averages the same runs.
    """
    out = {}
    for (env, variant), group in _groups(table):
        runs = [g.sort_values("epoch") for _, g in group.groupby("folder")]
        n_epochs = min(len(r) for r in runs)
        success = np.stack([r.success_rate.to_numpy(float)[:n_epochs] for r in runs])
        xs = np.stack([r[x].to_numpy(float)[:n_epochs] for r in runs]).mean(axis=0)
        # each run's final policy test (run.json final_test; NaN without one) at the run's own last x
        final_tests = np.array([float(r.final_test.iloc[0]) if "final_test" in r.columns
                                and pd.notna(r.final_test.iloc[0]) else np.nan for r in runs])
        out[(env, variant)] = {"x": xs, "success": success, "folders": [r.folder.iloc[0] for r in runs],
                               "final_tests": final_tests,
                               "final_x": np.array([float(r[x].iloc[-1]) for r in runs])}
    return out


def run_finals(table: pd.DataFrame, final: Final = Final()) -> pd.DataFrame:
    """Per run, in report order: env, variant, folder, seed, ``final`` (its score by ``final``'s measure: by
    default the mean of its last 10% of evaluations), ``evals`` (how many it has), ``evals_used`` (how many the
    score is taken over), and the budget at which it is taken: ``final_epoch`` and ``final_env_steps`` of its last
    evaluation."""
    rows = []
    for (env, variant), group in _groups(table):
        for folder, run in group.groupby("folder", sort=True):
            run = run.sort_values("epoch")
            success = run.success_rate.to_numpy(float)
            final_test = run["final_test"].iloc[0] if "final_test" in run.columns else None
            rows.append({"env": env, "variant": variant, "folder": folder,
                         "seed": run["seed"].iloc[0] if "seed" in run.columns else None,
                         "final": final.score(success, final_test), "evals": len(success),
                         "evals_used": final.evals_used(len(success)), "final_epoch": run.epoch.iloc[-1],
                         "final_env_steps": run.env_steps.iloc[-1]})
    columns = ["env", "variant", "folder", "seed", "final", "evals", "evals_used", "final_epoch", "final_env_steps"]
    return pd.DataFrame(rows, columns=columns)


def _window_columns(finals: pd.DataFrame) -> dict:
    """What a results row's final success is taken over, across its runs: evaluations had and used, env steps."""
    return {"evals_min": int(finals.evals.min()), "evals_max": int(finals.evals.max()),
            "evals_used_min": int(finals.evals_used.min()), "evals_used_max": int(finals.evals_used.max()),
            "final_env_steps_min": float(finals.final_env_steps.min()),
            "final_env_steps_max": float(finals.final_env_steps.max())}


def results_table(table: pd.DataFrame, final: Final = Final(), seed: int = 0) -> pd.DataFrame:
    """Per env x variant: seeds, final success (see :func:`run_finals`) as mean, std, IQM with a 95% stratified
    bootstrap CI (std and CI NaN for one seed), what it is taken over (evaluations, env steps of the last one), and
    the env steps at which the mean curve over seeds first reaches 50/75/95% success."""
    rows = []
    finals = run_finals(table, final)
    env_curves = curves(table, "env_steps")
    for (env, variant), runs in finals.groupby(["env", "variant"], sort=False):
        summary = summarize_scores(runs.final, seed=seed)
        row = {"env": env, "variant": variant, "seeds": summary.pop("n"), **summary, **_window_columns(runs)}
        curve = env_curves[(env, variant)]
        mean_curve = curve["success"].mean(0)
        for threshold in THRESHOLDS:
            row[f"steps_to_{int(threshold * 100)}"] = steps_to_threshold(curve["x"], mean_curve, threshold)
        rows.append(row)
    envs = sorted(set(finals.env), key=str)
    if len(envs) > 1:
        for variant in variant_order(table):
            runs = finals[finals.variant == variant]
            per_env = [finite_scores(runs[runs.env == env].final) for env in envs]
            if any(len(scores) == 0 for scores in per_env):
                continue
            summary = summarize_scores(np.concatenate(per_env), seed=seed)
            # The CI resamples within each env: an env with one seed adds no spread, so no interval unless all
            # have two or more.
            low, high = (stratified_bootstrap_ci(per_env, seed=seed) if min(map(len, per_env)) > 1
                         else (float("nan"), float("nan")))
            row = {"env": ALL_ENVS, "variant": variant, "seeds": summary.pop("n"), **summary, "iqm_low": low,
                   "iqm_high": high, **_window_columns(runs)}
            row.update({f"steps_to_{int(t * 100)}": None for t in THRESHOLDS})
            rows.append(row)
    return pd.DataFrame(rows)


PAPER_MEASURES = ("highest", "average")  # the HER paper's Figure 6: its top row and its bottom row


def paper_measures_table(table: pd.DataFrame) -> pd.DataFrame:
    """The HER paper's two measures per env x variant (its Figure 6): each run's highest test success over all
    its evaluations and its mean over them (a measure of speed), as mean and sample std over seeds. Columns: env,
    variant, seeds, highest_mean, highest_std, average_mean, average_std, epochs (the most a run of the row had)."""
    scored = {measure: run_finals(table, Final(measure)) for measure in PAPER_MEASURES}
    rows = []
    for (env, variant), runs in scored["highest"].groupby(["env", "variant"], sort=False):
        row = {"env": env, "variant": variant, "seeds": int(finite_scores(runs.final).size)}
        for measure in PAPER_MEASURES:
            finals = scored[measure]
            summary = summarize_scores(finals[(finals.env == env) & (finals.variant == variant)].final)
            row.update({f"{measure}_mean": summary["mean"], f"{measure}_std": summary["std"]})
        row["epochs"] = int(runs.final_epoch.max()) + 1
        rows.append(row)
    return pd.DataFrame(rows, columns=["env", "variant", "seeds", "highest_mean", "highest_std", "average_mean",
                                       "average_std", "epochs"])


def paper_measures_display(frame: pd.DataFrame, env_names, variant_names) -> pd.DataFrame:
    """:func:`paper_measures_table` as a report prints it, each column naming its measure and the budget."""
    return pd.DataFrame([{
        "env": env_names.get(row.env, row.env), "variant": variant_names.get(row.variant, row.variant),
        "seeds": row.seeds, "epochs": row.epochs,
        "highest test success over training": _mean_std(row.highest_mean, row.highest_std, row.seeds),
        "average test success over training": _mean_std(row.average_mean, row.average_std, row.seeds),
    } for row in frame.itertuples()])


def series_label(variant: str, key: str, algo=None, buffer=None) -> str:
    """The variant without its ``key`` part (:func:`analysis.runs.variant_label` of the other keys): a line of
    :func:`final_against`. Where nothing else varies, the "algo+buffer" label of the runs."""
    rest = {k: v for k, v in variant_pairs(variant) if k != key}
    return variant_label({"algo": algo, "buffer": buffer, **rest}, list(rest))


def final_against(table: pd.DataFrame, key: str, final: Final = Final()) -> pd.DataFrame:
    """Final success against a numeric variant key (the HER paper's success against the number of bits, or
    against k): one row per env x series x value of ``key``, where a series is the variant without its ``key``
    part (:func:`series_label`). Columns: env, series, value, seeds, mean, std, median, q25, q75, ci_low and
    ci_high (the 95% percentile bootstrap CI of the mean over seeds; NaN for one seed), and finals (each run's
    final success, see :func:`run_finals`, in seed order, ";"-joined). As in :func:`results_table`, a NaN score
    is left out of the statistics (``seeds`` counts the scores that are numbers). Rows come envs alphabetically,
    series in the order of their first variant, values ascending."""
    finals = run_finals(table, final)
    per_run = table.drop_duplicates("folder").set_index("folder")
    finals["value"] = [float(per_run.at[f, key]) for f in finals.folder]
    finals["series"] = [series_label(v, key, per_run.at[f, "algo"], per_run.at[f, "buffer"])
                        for v, f in zip(finals.variant, finals.folder)]
    series_rank = {s: i for i, s in enumerate(dict.fromkeys(finals.series))}
    rows = []
    for (env, series, value), runs in finals.groupby(["env", "series", "value"], sort=False):
        runs = runs.sort_values("seed", key=lambda seeds: seeds.map(value_sort_key))
        summary = summarize_scores(runs.final)
        scores = finite_scores(runs.final)
        nan = float("nan")
        median, q25, q75 = np.percentile(scores, [50, 25, 75]) if scores.size else (nan,) * 3
        low, high = (float(b[0]) for b in bootstrap_mean_ci(scores[:, None])) if scores.size > 1 else (nan, nan)
        rows.append({"env": env, "series": series, "value": value, "seeds": summary["n"], "mean": summary["mean"],
                     "std": summary["std"], "median": float(median), "q25": float(q25), "q75": float(q75),
                     "ci_low": low, "ci_high": high, "finals": ";".join(f"{x:.6g}" for x in runs.final)})
    frame = pd.DataFrame(rows, columns=["env", "series", "value", "seeds", "mean", "std", "median", "q25", "q75",
                                        "ci_low", "ci_high", "finals"])
    order = frame.assign(_s=frame.series.map(series_rank), _e=frame.env.astype(str))
    return frame.loc[order.sort_values(["_e", "_s", "value"]).index].reset_index(drop=True)


def final_against_display(frame: pd.DataFrame, key_name: str, series_names, env_names) -> pd.DataFrame:
    """:func:`final_against` as one printable table: a row per value, a column per (env, series) with final
    success mean ± std over seeds ("—" where that series has no run at that value). ``series_names`` and
    ``env_names`` map raw names to display text; the env is named in the headers only when there are several."""
    envs = list(dict.fromkeys(frame.env))
    columns = list(dict.fromkeys(zip(frame.env, frame.series)))
    values = sorted(set(frame.value))
    cells = {(r.env, r.series, r.value): _mean_std(r.mean, r.std, r.seeds) for r in frame.itertuples()}
    out = {key_name: [f"{v:g}" for v in values]}
    for env, series in columns:
        header = series_names[series] if len(envs) == 1 else f"{env_names[env]}: {series_names[series]}"
        out[f"{header} (final success, mean ± sample std)"] = [cells.get((env, series, v), "—") for v in values]
    return pd.DataFrame(out)


def final_scores(table: pd.DataFrame, final: Final = Final()) -> Dict[tuple, np.ndarray]:
    """(env, variant) -> the final success of each of its runs (see :func:`run_finals`), in report order."""
    finals = run_finals(table, final)
    return {key: runs.final.to_numpy(float) for key, runs in finals.groupby(["env", "variant"], sort=False)}


def improvement_table(table: pd.DataFrame, final: Final = Final()) -> pd.DataFrame:
    """P(X > Y) of final success for every ordered pair of variants, per env and over all envs, with the seeds
    compared on each side (``seeds_x``, ``seeds_y``).

    NaN scores are left out (see :func:`analysis.stats.finite_scores`), never compared as losses or ties; where a
    side has no score left, P is NaN (and the "all envs" row too, which would otherwise leave that env out)."""
    scores = {key: finite_scores(values) for key, values in final_scores(table, final).items()}
    envs = sorted({env for env, _ in scores}, key=str)
    nan = float("nan")
    rows = []
    for x, y in itertools.permutations(variant_order(table), 2):
        shared = [env for env in envs if (env, x) in scores and (env, y) in scores]
        for env in shared:
            xs, ys = scores[(env, x)], scores[(env, y)]
            p = probability_of_improvement([xs], [ys]) if len(xs) and len(ys) else nan
            rows.append({"env": env, "variant_x": x, "variant_y": y, "p_x_better": p, "seeds_x": len(xs),
                         "seeds_y": len(ys)})
        if len(shared) > 1:
            xs, ys = [scores[(e, x)] for e in shared], [scores[(e, y)] for e in shared]
            comparable = all(len(a) and len(b) for a, b in zip(xs, ys))
            p = probability_of_improvement(xs, ys) if comparable else nan
            rows.append({"env": ALL_ENVS, "variant_x": x, "variant_y": y, "p_x_better": p,
                         "seeds_x": sum(map(len, xs)), "seeds_y": sum(map(len, ys))})
    return pd.DataFrame(rows, columns=["env", "variant_x", "variant_y", "p_x_better", "seeds_x", "seeds_y"])


def budget_warnings(results: pd.DataFrame) -> List[str]:
    """One line per env whose rows take final success at different budgets (env steps of the last evaluation),
    between variants or between the runs of one variant: their final successes are not measured alike."""
    warnings = []
    if results is None or results.empty:
        return warnings
    for env, rows in results[results.env != ALL_ENVS].groupby("env", sort=False):
        if rows.final_env_steps_min.min() == rows.final_env_steps_max.max():
            continue
        budgets = ", ".join(f"{v} at {_span(lo, hi, _count)}" for v, lo, hi in
                            zip(rows.variant, rows.final_env_steps_min, rows.final_env_steps_max))
        warnings.append(f"{env}: final success is taken at different budgets (env steps of the last evaluation): "
                        f"{budgets}. A longer run has had more time to learn; compare these with care.")
    return warnings


def _count(value) -> str:
    return f"{value:,.0f}"


def _span(low, high, fmt=str) -> str:
    """One value, or a range "low–high" where runs differ."""
    return fmt(low) if low == high else f"{fmt(low)}–{fmt(high)}"


def _steps(value) -> str:
    return "—" if value is None or (isinstance(value, float) and np.isnan(value)) else f"{value:,.0f}"


def _missing(value) -> bool:
    return value is None or (isinstance(value, float) and np.isnan(value))


def _mean_std(mean, std, n) -> str:
    """mean ± std, the sample std (n - 1) over seeds; with one seed (no spread measured) "0.700 (n = 1)"; "—"
    without a score."""
    if _missing(mean):
        return "—"
    return f"{mean:.3f} (n = {n})" if _missing(std) else f"{mean:.3f} ± {std:.3f}"


def _iqm_ci(value, low, high, n) -> str:
    """IQM [low, high]; without a CI (one seed, or an env with one seed in an "all envs" row) the IQM and n."""
    if _missing(value):
        return "—"
    if _missing(low) or _missing(high):
        return f"{value:.3f} (n = {n})" if n == 1 else f"{value:.3f} (no CI: an env has n = 1)"
    return f"{value:.3f} [{low:.3f}, {high:.3f}]"


def _final_over(final: Final, used_min, used_max, evals_min, evals_max) -> str:
    """What a results row's scores are taken over, in words."""
    if final.measure == "final_test":
        return "the final policy's test"
    if final.measure == "last":
        return f"last {_span(used_min, used_max)} of {_span(evals_min, evals_max)} evals"
    return f"all {_span(evals_min, evals_max)} evals"


def display_results(results: pd.DataFrame, final: Final = Final()) -> pd.DataFrame:
    """The results table as strings, for Markdown and LaTeX. Headers name the measure and the statistic of the
    steps-to columns; "final over" and "final at" say per row what final success is taken over."""
    seeds = results.seeds.astype(int)
    window = final.label()
    return pd.DataFrame({
        "env": results.env,
        "variant": results.variant,
        "seeds": seeds.astype(str),
        f"final success ({window}), mean ± sample std": [_mean_std(m, s, n) for m, s, n in
                                                   zip(results["mean"], results["std"], seeds)],
        "IQM [95% CI]": [_iqm_ci(q, lo, hi, n) for q, lo, hi, n in
                         zip(results.iqm, results.iqm_low, results.iqm_high, seeds)],
        "final over": [_final_over(final, u0, u1, e0, e1) for u0, u1, e0, e1 in
                       zip(results.evals_used_min, results.evals_used_max, results.evals_min, results.evals_max)],
        "final at (env steps)": [_span(lo, hi, _count) for lo, hi in
                                 zip(results.final_env_steps_min, results.final_env_steps_max)],
        **{f"env steps to {int(t * 100)}% ({STEPS_STATISTIC})": [_steps(v) for v in results[f"steps_to_{int(t * 100)}"]]
           for t in THRESHOLDS},
    })


def reference_table(table: pd.DataFrame, configs: Dict[str, dict], reference) -> pd.DataFrame:
    """herlab beside a seed's own numbers: one row per row of ``reference`` (:mod:`analysis.reference`), herlab's
    runs of that env and variant scored by the seed's own measure. ``configs``: each run folder's flat config.
    Columns: env, variant (the reference's, as key=value), seed_value, seed_claim, seed_paraphrase, measure,
    seed_epochs, seed_workers, seed_inferred (the budget keys that are herlab's inference, comma-joined), seed_seeds, runs (herlab's of the cell), seeds (those with a score by the measure),
    mean, std, low and high (the lowest and highest of those scores), seed_against (:func:`seed_against_range`),
    epochs, workers, env_steps (herlab's, the most any run had) and fraction (herlab's episodes over the seed's:
    epochs x workers)."""
    from analysis.reference import budget_fraction

    rows = []
    for ref in reference.rows:
        runs = reference_runs(table, configs, ref)
        chosen = list(dict.fromkeys(runs.folder))
        finals = run_finals(runs, Final(ref.measure)) if not runs.empty else None
        scores = finite_scores(finals.final if finals is not None else [])
        summary = summarize_scores(scores)
        low, high = (float(scores.min()), float(scores.max())) if scores.size else (np.nan, np.nan)
        epochs = int(finals.final_epoch.max()) + 1 if finals is not None else None
        workers = max(int(configs[f].get("budget.workers") or 1) for f in chosen) if chosen else None
        rows.append({"env": ref.env, "variant": ", ".join(f"{k}={v}" for k, v in ref.variant.items()),
                     "seed_value": ref.value, "seed_claim": ref.claim, "seed_paraphrase": ref.paraphrase,
                     "measure": ref.measure, "seed_epochs": ref.epochs, "seed_workers": ref.workers,
                     "seed_inferred": ",".join(ref.inferred),
                     "seed_seeds": ref.seeds, "runs": len(chosen), "seeds": summary["n"], "mean": summary["mean"],
                     "std": summary["std"], "low": low, "high": high,
                     "seed_against": seed_against_range(ref.value, scores), "epochs": epochs, "workers": workers,
                     "env_steps": float(runs.env_steps.max()) if chosen else None,
                     "fraction": budget_fraction(ref, epochs, workers) if epochs is not None else None})
    return pd.DataFrame(rows)


def seed_against_range(seed_value: Optional[float], scores: np.ndarray) -> Optional[str]:
    """Where the seed's number lies against herlab's seeds of its cell: "inside" the range of their scores (lowest
    to highest, ends included), "below" or "above" it; None where the seed gives no number or fewer than two of
    herlab's seeds have a score (one run spans no range). The seeds give no spread of their own (seed 002 not even
    its count of runs), so herlab's range over seeds is the spread a cell is judged by."""
    if _missing(seed_value) or len(scores) < 2:
        return None
    if seed_value < scores.min():
        return "below"
    return "above" if seed_value > scores.max() else "inside"


def reference_runs(table: pd.DataFrame, configs: Dict[str, dict], ref) -> pd.DataFrame:
    """The rows of ``table`` whose run is of the reference row ``ref``'s env and variant."""
    folders = [f for f in dict.fromkeys(table.folder)
               if str(configs[f].get("env")) == ref.env and ref.matches(configs[f])]
    return table[table.folder.isin(folders)]


def reference_marks(table: pd.DataFrame, configs: Dict[str, dict], reference, frame: pd.DataFrame,
                    x: str) -> List[dict]:
    """Where the learning-curve figure marks the seed: for each row of ``reference`` whose budget is known and
    that herlab ran (``frame``: :func:`reference_table` of the same rows), its env, the report variants of its
    runs, ``x``: the seed's budget on the figure's x axis (herlab's epochs and env steps scaled by the share of
    the seed's budget herlab ran, so epochs of the same length) and ``value``: the seed's number, or None for a
    claim."""
    marks = []
    for ref, row in zip(reference.rows, frame.itertuples()):
        if _missing(row.fraction):
            continue
        seed_x = row.env_steps / row.fraction if x == "env_steps" else row.epochs / row.fraction - 1
        marks.append({"env": ref.env, "variants": list(dict.fromkeys(reference_runs(table, configs, ref).variant)),
                      "x": float(seed_x), "value": ref.value})
    return marks


AGAINST_COLUMN = "seed's value against herlab's seeds (their range)"


def reference_display(frame: pd.DataFrame, env_names, variant_names) -> pd.DataFrame:
    """:func:`reference_table` as strings: the seed's value (or claim) and budget beside herlab's, where the
    seed's number lies against herlab's seeds (a column only where some row has a number), and the share of the
    seed's budget herlab ran."""
    def seed_cell(r):
        if not _missing(r.seed_value):
            return f"{r.seed_value:.3f}"
        return f"(reading) {r.seed_claim}" if r.seed_paraphrase else f"“{r.seed_claim}”"

    def herlab_cell(r):
        if r.runs == 0:
            return "— (not run)"
        if r.seeds == 0:
            return f"— (not in its {r.runs} runs)"
        return _mean_std(r.mean, r.std, r.seeds)

    def against_cell(r):
        if _missing(r.seed_value) or r.seeds == 0:
            return "—"
        if r.seeds == 1:
            return "— (1 seed: no range)"
        return f"{r.seed_against} ({r.low:.3f}–{r.high:.3f})"

    def budget(epochs, workers, seeds=None, inferred=""):
        if _missing(epochs) and _missing(workers):
            return "—"
        guessed = set(str(inferred).split(",")) if isinstance(inferred, str) else set()
        parts = ["epochs not given" if _missing(epochs) else f"{int(epochs)} epochs"
                 + (" (herlab's inference)" if "epochs" in guessed else "")]
        if not _missing(workers):
            parts.append(f"{int(workers)} worker{'s' if int(workers) > 1 else ''}"
                         + (" (herlab's inference)" if "workers" in guessed else ""))
        text = " × ".join(parts)
        if seeds is None or _missing(seeds):
            return text
        return text + f", {int(seeds)} seed{'s' if int(seeds) != 1 else ''}"

    shown = pd.DataFrame({
        "env": [env_names.get(e, e) for e in frame.env],
        "variant": [variant_names.get(v, v) for v in frame.variant],
        "measure": [Final(m).label() for m in frame.measure],
        "seed's value": [seed_cell(r) for r in frame.itertuples()],
        "seed's budget": [budget(r.seed_epochs, r.seed_workers, r.seed_seeds, getattr(r, "seed_inferred", ""))
                          for r in frame.itertuples()],
        "herlab, mean ± sample std": [herlab_cell(r) for r in frame.itertuples()],
        AGAINST_COLUMN: [against_cell(r) for r in frame.itertuples()],
        "herlab's budget": [budget(r.epochs, r.workers, r.seeds or None) for r in frame.itertuples()],
        "of the seed's budget": ["—" if _missing(f) else f"{f:.0%}" for f in frame.fraction],
    })
    if all(_missing(v) for v in frame.seed_value):  # claims only: no number to place against a range
        shown = shown.drop(columns=AGAINST_COLUMN)
    return shown


def final_success_display(results: pd.DataFrame, env_names, variant_names,
                          measure: Optional[str] = None) -> pd.DataFrame:
    """The results table's final success as one small printable table, the shape of the README's: a row per
    variant, a column per env named with the env steps its final success is taken at, cells mean ± std over seeds
    ("—" where a variant did not run an env). ``env_names`` and ``variant_names`` map raw names to display text;
    the "all envs" rows are left out (they mix envs of different budgets). ``measure``: the measure in words
    (stats.Final.label), named in the first header."""
    per_env = results[results.env != ALL_ENVS]
    envs = sorted(set(per_env.env), key=str)
    variants = list(dict.fromkeys(per_env.variant))
    cells = {(r.env, r.variant): _mean_std(r.mean, r.std, r.seeds) for r in per_env.itertuples()}
    what = "final success" if measure is None else f"final success ({measure})"
    out = {f"{what}, mean ± sample std": [variant_names[v] for v in variants]}
    for env in envs:
        rows = per_env[per_env.env == env]
        steps = _span(rows.final_env_steps_min.min(), rows.final_env_steps_max.max(), _count)
        out[f"{env_names[env]} at {steps} env steps"] = [cells.get((env, v), "—") for v in variants]
    return pd.DataFrame(out)


def to_markdown(frame: pd.DataFrame) -> str:
    header = "| " + " | ".join(map(str, frame.columns)) + " |"
    rule = "| " + " | ".join("---" for _ in frame.columns) + " |"
    body = ["| " + " | ".join(str(v) for v in row) + " |" for row in frame.itertuples(index=False)]
    return "\n".join([header, rule, *body]) + "\n"


def to_latex(frame: pd.DataFrame, text_columns: int = 2) -> str:
    """A booktabs tabular: the first ``text_columns`` columns left-aligned, the numbers right-aligned."""
    def escape(text: str) -> str:
        for raw, latex in (("\\", r"\textbackslash{}"), ("&", r"\&"), ("%", r"\%"), ("_", r"\_"), ("#", r"\#"),
                           ("±", r"$\pm$"), ("—", "---"), ("–", "--")):
            text = text.replace(raw, latex)
        return text

    lines = [r"\begin{tabular}{" + "l" * text_columns + "r" * (len(frame.columns) - text_columns) + "}", r"\toprule",
             " & ".join(escape(str(c)) for c in frame.columns) + r" \\", r"\midrule"]
    lines += [" & ".join(escape(str(v)) for v in row) + r" \\" for row in frame.itertuples(index=False)]
    lines += [r"\bottomrule", r"\end{tabular}"]
    return "\n".join(lines) + "\n"
