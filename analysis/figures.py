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


LINE_STYLES = ("-", "--", ":", "-.")


def variant_styles(variants: Sequence[str]) -> Dict[str, dict]:
    """A fixed colour (and, past 10 variants, line style) per variant, by its sorted position, so every figure of a
    report agrees: 10 distinct colours x 4 line styles."""
    palette = plt.get_cmap("tab10").colors
    return {
        v: {"color": palette[i % len(palette)], "linestyle": LINE_STYLES[(i // len(palette)) % len(LINE_STYLES)]}
        for i, v in enumerate(sorted(set(variants)))
    }


def centre_and_band(success: np.ndarray, band: str):
    if band == "iqr":
        return np.median(success, axis=0), np.percentile(success, 25, axis=0), np.percentile(success, 75, axis=0)
    low, high = bootstrap_mean_ci(success)
    return success.mean(axis=0), low, high


def plot_learning_curves(curves: dict, out_stem: Path, x: str, band: str) -> List[Path]:
    """Write ``out_stem``.png and .pdf; returns their paths. The legend has a row of the figure to itself, sized
    to the number of variants, so it never covers a panel."""
    envs = sorted({env for env, _ in curves})
    styles = variant_styles([v for _, v in curves])
    n_cols = min(3, len(envs))
    n_rows = int(np.ceil(len(envs) / n_cols))
    legend_cols = 1 if len(styles) <= 4 else 2 if len(styles) <= 12 else 3
    legend_rows = int(np.ceil(len(styles) / legend_cols))
    width = max(4.6 * n_cols, 4.2 * legend_cols)
    legend_height = 0.3 + 0.24 * legend_rows
    fig = plt.figure(figsize=(width, 3.6 * n_rows + legend_height + 0.5))
    grid = fig.add_gridspec(n_rows + 1, n_cols, height_ratios=[3.6] * n_rows + [legend_height])
    for index, env in enumerate(envs):
        ax = fig.add_subplot(grid[index // n_cols, index % n_cols])
        for (curve_env, variant), curve in sorted(curves.items()):
            if curve_env != env:
                continue
            centre, low, high = centre_and_band(curve["success"], band)
            style = styles[variant]
            ax.plot(curve["x"], centre, lw=2, label=variant, marker="o" if len(centre) < 3 else None, **style)
            if curve["success"].shape[0] > 1:
                ax.fill_between(curve["x"], low, high, color=style["color"], alpha=0.2, lw=0)
        ax.set_title(env)
        ax.set_xlabel(X_LABELS[x])
        ax.set_ylabel("test success rate")
        ax.set_ylim(-0.03, 1.03)
        ax.grid(alpha=0.3)
    legend_ax = fig.add_subplot(grid[n_rows, :])
    legend_ax.axis("off")
    handles = [plt.Line2D([], [], lw=2, **style) for style in styles.values()]
    legend_ax.legend(handles, list(styles), loc="upper center", ncol=legend_cols, frameon=False,
                     fontsize="small" if len(styles) > 12 else "medium")
    fig.suptitle(f"Learning curves ({BAND_LABELS[band]} over seeds)")
    fig.tight_layout()
    paths = [out_stem.with_suffix(".png"), out_stem.with_suffix(".pdf")]
    for path in paths:
        fig.savefig(path, dpi=150)
    plt.close(fig)
    return paths
