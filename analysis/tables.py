"""Curves per (env, variant), the results table (HER+PER report Table 1 style) and probability of improvement."""

from __future__ import annotations

import itertools
from typing import Dict

import numpy as np
import pandas as pd

from analysis.stats import (
    probability_of_improvement,
    stratified_bootstrap_ci,
    final_score,
    iqm,
    steps_to_threshold,
    summarize_scores,
)

THRESHOLDS = (0.5, 0.75, 0.95)
ALL_ENVS = "all envs"


def curves(table: pd.DataFrame, x: str = "env_steps") -> Dict[tuple, dict]:
    """For each (env, variant): x per epoch (mean over runs), and the runs x epochs matrix of success rates.

    Only the epochs every run of the variant reached are kept, so each point averages the same runs.
    """
    out = {}
    for (env, variant), group in table.groupby(["env", "variant"], sort=True):
        runs = [g.sort_values("epoch") for _, g in group.groupby("folder")]
        n_epochs = min(len(r) for r in runs)
        success = np.stack([r.success_rate.to_numpy(float)[:n_epochs] for r in runs])
        xs = np.stack([r[x].to_numpy(float)[:n_epochs] for r in runs]).mean(axis=0)
        out[(env, variant)] = {"x": xs, "success": success, "folders": [r.folder.iloc[0] for r in runs]}
    return out


def results_table(table: pd.DataFrame, last: int = 10, seed: int = 0) -> pd.DataFrame:
    """Per env x variant: seeds, final success (mean of the last ``last`` evaluations) as mean, std, IQM with a 95%
    stratified bootstrap CI, and env steps at which the mean curve first reaches 50/75/95% success."""
    rows = []
    scores_by = final_scores(table, last)
    env_curves = curves(table, "env_steps")
    for (env, variant), scores in scores_by.items():
        row = {"env": env, "variant": variant, "seeds": len(scores), **summarize_scores(scores, seed=seed)}
        curve = env_curves[(env, variant)]
        for threshold in THRESHOLDS:
            row[f"steps_to_{int(threshold * 100)}"] = steps_to_threshold(curve["x"], curve["success"].mean(0), threshold)
        rows.append(row)
    envs = sorted({env for env, _ in scores_by})
    if len(envs) > 1:
        for variant in sorted({v for _, v in scores_by}):
            per_env = [scores_by[(env, variant)] for env in envs if (env, variant) in scores_by]
            if len(per_env) < len(envs):
                continue
            pooled = np.concatenate(per_env)
            low, high = stratified_bootstrap_ci(per_env, seed=seed)
            row = {"env": ALL_ENVS, "variant": variant, "seeds": len(pooled), "mean": pooled.mean(),
                   "std": pooled.std(ddof=1) if len(pooled) > 1 else 0.0, "iqm": iqm(pooled), "iqm_low": low,
                   "iqm_high": high}
            row.update({f"steps_to_{int(t * 100)}": None for t in THRESHOLDS})
            rows.append(row)
    return pd.DataFrame(rows)


def final_scores(table: pd.DataFrame, last: int) -> Dict[tuple, np.ndarray]:
    scores = {}
    for (env, variant), group in table.groupby(["env", "variant"], sort=True):
        per_run = [final_score(g.sort_values("epoch").success_rate, last) for _, g in group.groupby("folder")]
        scores[(env, variant)] = np.asarray(per_run)
    return scores


def improvement_table(table: pd.DataFrame, last: int = 10) -> pd.DataFrame:
    """P(X > Y) of final success for every ordered pair of variants, per env and over all envs."""
    scores = final_scores(table, last)
    envs = sorted({env for env, _ in scores})
    variants = sorted({v for _, v in scores})
    rows = []
    for x, y in itertools.permutations(variants, 2):
        shared = [env for env in envs if (env, x) in scores and (env, y) in scores]
        for env in shared:
            p = probability_of_improvement([scores[(env, x)]], [scores[(env, y)]])
            rows.append({"env": env, "variant_x": x, "variant_y": y, "p_x_better": p})
        if len(shared) > 1:
            p = probability_of_improvement([scores[(e, x)] for e in shared], [scores[(e, y)] for e in shared])
            rows.append({"env": ALL_ENVS, "variant_x": x, "variant_y": y, "p_x_better": p})
    return pd.DataFrame(rows, columns=["env", "variant_x", "variant_y", "p_x_better"])


def _steps(value) -> str:
    return "—" if value is None or (isinstance(value, float) and np.isnan(value)) else f"{value:,.0f}"


def display_results(results: pd.DataFrame, last: int) -> pd.DataFrame:
    """The results table as strings, for Markdown and LaTeX."""
    return pd.DataFrame({
        "env": results.env,
        "variant": results.variant,
        "seeds": results.seeds.astype(int).astype(str),
        f"final success (last {last}), mean ± std": [f"{m:.3f} ± {s:.3f}" for m, s in zip(results["mean"], results["std"])],
        "IQM [95% CI]": [f"{q:.3f} [{lo:.3f}, {hi:.3f}]" for q, lo, hi in zip(results.iqm, results.iqm_low, results.iqm_high)],
        **{f"steps to {int(t * 100)}%": [_steps(v) for v in results[f"steps_to_{int(t * 100)}"]] for t in THRESHOLDS},
    })


def to_markdown(frame: pd.DataFrame) -> str:
    header = "| " + " | ".join(map(str, frame.columns)) + " |"
    rule = "| " + " | ".join("---" for _ in frame.columns) + " |"
    body = ["| " + " | ".join(str(v) for v in row) + " |" for row in frame.itertuples(index=False)]
    return "\n".join([header, rule, *body]) + "\n"


def to_latex(frame: pd.DataFrame) -> str:
    def escape(text: str) -> str:
        for raw, latex in (("\\", r"\textbackslash{}"), ("&", r"\&"), ("%", r"\%"), ("_", r"\_"), ("#", r"\#"),
                           ("±", r"$\pm$"), ("—", "---")):
            text = text.replace(raw, latex)
        return text

    lines = [r"\begin{tabular}{" + "l" * 2 + "r" * (len(frame.columns) - 2) + "}", r"\toprule",
             " & ".join(escape(str(c)) for c in frame.columns) + r" \\", r"\midrule"]
    lines += [" & ".join(escape(str(v)) for v in row) + r" \\" for row in frame.itertuples(index=False)]
    lines += [r"\bottomrule", r"\end{tabular}"]
    return "\n".join(lines) + "\n"
