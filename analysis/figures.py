"""Learning curves: one panel per env, one line per variant, the same colour for a variant in every figure."""

from __future__ import annotations

from pathlib import Path
from typing import Dict, List, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from analysis.stats import bootstrap_mean_ci  # noqa: E402

X_LABELS = {"env_steps": "environment steps", "epoch": "epoch"}
BAND_LABELS = {"iqr": "median, 25–75% band", "ci": "mean, 95% bootstrap CI"}


def variant_colours(variants: Sequence[str]) -> Dict[str, tuple]:
    """A fixed colour per variant, by its sorted position, so every figure of a report agrees."""
    palette = plt.get_cmap("tab10").colors + plt.get_cmap("Dark2").colors
    return {v: palette[i % len(palette)] for i, v in enumerate(sorted(set(variants)))}


def centre_and_band(success: np.ndarray, band: str):
    if band == "iqr":
        return np.median(success, axis=0), np.percentile(success, 25, axis=0), np.percentile(success, 75, axis=0)
    low, high = bootstrap_mean_ci(success)
    return success.mean(axis=0), low, high


def plot_learning_curves(curves: dict, out_stem: Path, x: str, band: str) -> List[Path]:
    """Write ``out_stem``.png and .pdf; returns their paths."""
    envs = sorted({env for env, _ in curves})
    colours = variant_colours([v for _, v in curves])
    n_cols = min(3, len(envs))
    n_rows = int(np.ceil(len(envs) / n_cols))
    fig, axes = plt.subplots(n_rows, n_cols, figsize=(4.6 * n_cols, 3.6 * n_rows), squeeze=False)
    for ax, env in zip(axes.flat, envs):
        for (curve_env, variant), curve in sorted(curves.items()):
            if curve_env != env:
                continue
            centre, low, high = centre_and_band(curve["success"], band)
            n_seeds = curve["success"].shape[0]
            ax.plot(curve["x"], centre, color=colours[variant], lw=2, label=variant, marker="o" if len(centre) < 3 else None)
            if n_seeds > 1:
                ax.fill_between(curve["x"], low, high, color=colours[variant], alpha=0.2, lw=0)
        ax.set_title(env)
        ax.set_xlabel(X_LABELS[x])
        ax.set_ylabel("test success rate")
        ax.set_ylim(-0.03, 1.03)
        ax.grid(alpha=0.3)
    for ax in list(axes.flat)[len(envs):]:
        ax.set_visible(False)
    handles = {v: plt.Line2D([], [], color=c, lw=2) for v, c in colours.items()}
    fig.legend(handles.values(), handles.keys(), loc="lower center", ncol=min(3, len(handles)), frameon=False,
               bbox_to_anchor=(0.5, 0.0))
    fig.suptitle(f"Learning curves ({BAND_LABELS[band]} over seeds)")
    legend_rows = int(np.ceil(len(handles) / 3))
    fig.tight_layout(rect=(0, 0.06 + 0.045 * legend_rows, 1, 0.97))
    paths = [out_stem.with_suffix(".png"), out_stem.with_suffix(".pdf")]
    for path in paths:
        fig.savefig(path, dpi=150)
    plt.close(fig)
    return paths
