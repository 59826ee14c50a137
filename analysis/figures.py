"""Figures of a report: learning curves, and the aggregate figures of analysis/aggregate.py (interval estimates,
performance profiles, probability of improvement, sample efficiency).

Every figure is written as PNG and PDF, names envs and variants as a paper would ("FetchPush", "DDPG+HER",
"k = 4"; ``--labels labels.yaml`` renames them) and gives a variant the same colour, line style and marker in every
figure of a report (``variant_styles`` of the report's full variant order).
"""

from __future__ import annotations

import re
import textwrap
from pathlib import Path
from typing import Dict, List, Mapping, Optional, Sequence, Tuple

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import yaml  # noqa: E402
from matplotlib.ticker import FuncFormatter, MaxNLocator  # noqa: E402
from matplotlib.transforms import offset_copy  # noqa: E402

from analysis.runs import variant_pairs  # noqa: E402
from analysis.stats import METRICS, bootstrap_mean_ci  # noqa: E402

X_LABELS = {"env_steps": "environment steps (all workers)", "epoch": "epoch"}
BAND_LABELS = {"iqr": "median, 25–75% band", "ci": "mean, 95% bootstrap CI"}
CENTRE_NAMES = {"iqr": "median", "ci": "mean"}
BAND_NAMES = {"iqr": "25–75% of runs", "ci": "95% bootstrap CI of the mean"}
SEED_MARKS = ("dotted line: the seed's budget; star: the seed's number there, by its own measure (a budget far "
              "beyond herlab's is named top left, its star just inside the right edge)")
STAR_GAP = 0.03  # stars of one budget closer than this in success rate are drawn side by side
BEYOND = 1.5  # a seed's budget more than this many times the x axis is named, not drawn to scale
FEW_SEEDS = 3  # up to this many seeds a band says little: the runs themselves are drawn (unless --runs band)
STAR_INSET = 7  # points: a star on the right edge is drawn this far inside it, whole
FINAL_TEST_MARKS = "diamond: each run's final policy over its final test episodes (run.json final_test)"
RUN_VIEWS = ("lines", "band")
DPI = 150

LINE_STYLES = ("-", "--", ":", "-.")
MARKERS = ("o", "s", "^", "D", "v", "P", "X", "<", ">", "*")

# --- names a reader understands -------------------------------------------------------------------------------------

ENV_NAMES = {
    "fetch_reach": "FetchReach",
    "fetch_push": "FetchPush",
    "fetch_slide": "FetchSlide",
    "fetch_pick_and_place": "FetchPickAndPlace",
    "bit_flip": "Bit flipping",
}
ALGO_NAMES = {"ddpg": "DDPG", "td3": "TD3", "dqn": "DQN"}
# a buffer alone, and as the suffix of an algorithm ("DDPG" + "+HER"; plain replay adds nothing)
BUFFER_NAMES = {"her": "HER", "uniform": "no HER (uniform replay)", "per": "HER+PER", "hgr": "HGR"}
BUFFER_SUFFIX = {"her": "+HER", "uniform": "", "per": "+HER+PER", "hgr": "+HGR"}
NOISE_NAMES = {"gaussian": "Gaussian noise", "ou": "OU noise", "none": "no action noise"}
KEY_NAMES = {  # "key=value" -> "NAME = value"
    "k": "k",
    "env.n_bits": "n",
    "algo.gamma": "γ",
    "buffer.alpha": "α",
    "buffer.beta0": "β₀",
    "buffer.alpha_pair": "α′",
    "buffer.beta0_pair": "β₀′",
    "noise.sigma": "σ",
    "noise.random_eps": "random ε",
}
KEY_PREFIXES = {  # "key=value" -> "PREFIX value"
    "strategy": "strategy: ",
    "seeding": "seeding: ",
    "algo.precision": "precision: ",
    "algo.normalizer_update": "normalizer: ",
    "buffer.weight_norm": "weights: ",
    "buffer.original_goal": "original goals: ",
    "noise.parameterization": "OU: ",
}


def load_labels(path: Optional[Path]) -> Dict[str, str]:
    """A ``--labels`` YAML file: a mapping from raw env names, raw variant labels (as in results.csv) or single
    ``key=value`` parts of them to display text. Refused (ValueError) unless it is a mapping of strings."""
    if path is None:
        return {}
    data = yaml.safe_load(Path(path).read_text())
    if data is None:
        return {}
    if not isinstance(data, dict) or not all(isinstance(k, (str, int, float)) and isinstance(v, (str, int, float))
                                             for k, v in data.items()):
        raise ValueError(f"{path}: --labels wants a YAML mapping from raw names to display text, e.g. "
                         "'fetch_push: Push' or '\"buffer=her\": HER'")
    return {str(k): str(v) for k, v in data.items()}


def env_display(env: str, labels: Mapping[str, str] = ()) -> str:
    labels = dict(labels)
    if env in labels:
        return labels[env]
    base, dense = (env[: -len("_dense")], True) if env.endswith("_dense") else (env, False)
    name = ENV_NAMES.get(base)
    if name is None:
        return env.replace("_", " ")
    return f"{name} (dense)" if dense else name


def _value_text(key: str, value: str) -> str:
    if key == "algo":
        return ALGO_NAMES.get(value, value)
    if key == "buffer":
        return BUFFER_NAMES.get(value, value)
    if key == "noise":
        return NOISE_NAMES.get(value, value)
    if key == "env.n_bits":
        return f"{value} bits"
    if key == "env.fixed_goal" and value in ("True", "False"):  # the single_goal preset against bitflip
        return "one goal" if value == "True" else "random goals"
    if key in KEY_PREFIXES:
        return KEY_PREFIXES[key] + value
    name = KEY_NAMES.get(key, key.split(".")[-1].replace("_", " "))
    return f"{name} = {value}"


def variant_display(variant: str, labels: Mapping[str, str] = ()) -> str:
    """"buffer=her" -> "HER", "algo=ddpg, buffer=her" -> "DDPG+HER", "k=4" -> "k = 4", "ddpg+her" (nothing varies)
    -> "DDPG+HER"; a label in ``labels`` (whole, or per ``key=value`` part) wins."""
    labels = dict(labels)
    if variant in labels:
        return labels[variant]
    if "=" not in variant:  # runs.variant_label's "algo+buffer" when nothing varies
        algo, _, buffer = variant.partition("+")
        if algo in ALGO_NAMES and buffer in BUFFER_SUFFIX:
            return ALGO_NAMES[algo] + BUFFER_SUFFIX[buffer]
        return variant
    pairs = variant_pairs(variant)
    keys = [key for key, _ in pairs]
    parts: List[str] = []
    for key, value in pairs:
        raw = f"{key}={value}"
        if raw in labels:
            parts.append(labels[raw])
        elif key == "buffer" and "algo" in keys and f"algo={dict(pairs)['algo']}" not in labels:
            continue  # folded into the algorithm's name below
        elif key == "algo" and "buffer" in keys and f"buffer={dict(pairs)['buffer']}" not in labels:
            buffer = dict(pairs)["buffer"]
            parts.append(ALGO_NAMES.get(value, value) + BUFFER_SUFFIX.get(buffer, f"+{buffer}"))
        else:
            parts.append(_value_text(key, value))
    return ", ".join(parts)


def display_names(variants: Sequence[str], labels: Mapping[str, str] = ()) -> Dict[str, str]:
    """Display text per raw variant, made unique (a clash keeps the raw label in brackets)."""
    names = {v: variant_display(v, labels) for v in variants}
    counts: Dict[str, int] = {}
    for name in names.values():
        counts[name] = counts.get(name, 0) + 1
    return {v: (f"{n} ({v})" if counts[n] > 1 else n) for v, n in names.items()}


# --- order, colours ---------------------------------------------------------------------------------------------------

def natural_sort_key(text: str):
    parts = re.split(r"(-?\d+(?:\.\d+)?(?:e-?\d+)?)", text)
    return [(0, float(p), "") if i % 2 else (1, 0.0, p) for i, p in enumerate(parts) if p != ""]


def variant_order(variants: Sequence[str]) -> List[str]:
    """Variants sorted with numbers compared as numbers ("k=2" before "k=16")."""
    return sorted(set(variants), key=lambda v: (natural_sort_key(v), v))


def variant_styles(variants: Sequence[str]) -> Dict[str, dict]:
    """A fixed colour, line style and marker per variant, by its position in ``variant_order``, so every figure of
    a report agrees: 10 colours x 4 line styles tell 40 variants apart; the marker tells overlapping lines apart."""
    palette = plt.get_cmap("tab10").colors
    return {
        v: {"color": palette[i % len(palette)], "linestyle": LINE_STYLES[(i // len(palette)) % len(LINE_STYLES)],
            "marker": MARKERS[i % len(MARKERS)]}
        for i, v in enumerate(variant_order(variants))
    }


# --- axes -------------------------------------------------------------------------------------------------------------

def format_steps(value: float, _pos=None) -> str:
    """250000 -> "250k", 1000000 -> "1M", 1500000 -> "1.5M"."""
    if value == 0:
        return "0"
    for scale, suffix in ((1e9, "B"), (1e6, "M"), (1e3, "k")):
        if abs(value) >= scale:
            return f"{value / scale:.3g}{suffix}"
    return f"{value:g}"


def format_x_axis(ax, x: str) -> None:
    ax.xaxis.set_major_locator(MaxNLocator(nbins=5, steps=[1, 2, 2.5, 5, 10], integer=True))
    if x == "env_steps":
        ax.xaxis.set_major_formatter(FuncFormatter(format_steps))
    ax.set_xlabel(X_LABELS.get(x, x))


def _entry_inches(label: str) -> float:
    """Width of one legend entry (handle, gap, text, column spacing) at the medium font size."""
    return 0.75 + 0.075 * len(label)


class LegendPlan:
    """A figure legend below the panels, in as many columns as fit the figure's width (all in one row when they
    fit), decided before the figure is made so that the figure grows by the legend's own rows and no more. Past 12
    entries the figure widens (``width``) to give the legend up to 3 columns of at most 12 rows."""

    def __init__(self, labels: Sequence[str], width_in: float):
        self.labels = list(labels)
        scale = 0.87 if len(self.labels) > 12 else 1.0  # the small font of long legends
        widths = [scale * _entry_inches(s) for s in self.labels]
        wanted = min(3, int(np.ceil(len(widths) / 12)))
        self.width = max(width_in, wanted * max(widths, default=0.0))
        self.ncol = 1
        for ncol in range(len(widths), 0, -1):
            # matplotlib fills a legend column by column, splitting the entries as np.array_split does (4 entries in
            # 3 columns: 2, 1, 1), so each column is as wide as its widest entry
            columns = [column for column in np.array_split(np.array(widths), ncol) if len(column)]
            if sum(column.max() for column in columns) <= self.width:
                self.ncol = ncol
                break
        self.loc = "outside lower center"
        self.rows = int(np.ceil(len(self.labels) / self.ncol))
        self.extra_height = 0.15 + (0.21 if len(self.labels) > 12 else 0.24) * self.rows

    def draw(self, fig, handles):
        return fig.legend(handles, self.labels, loc=self.loc, ncol=self.ncol, frameon=False,
                          fontsize="small" if len(self.labels) > 12 else "medium", handlelength=2.6)


def _title(fig, title: str, subtitle: str = "") -> None:
    """A bold one-line title and, below it, the subtitle wrapped to the figure's width."""
    chars = max(30, int(fig.get_size_inches()[0] / 0.085))
    lines = [textwrap.fill(title, chars)] + [textwrap.fill(line, chars) for line in subtitle.splitlines()]
    fig.suptitle("\n".join(lines), fontsize="medium")


def _handle(style: dict, lw: float = 2.0):
    return plt.Line2D([], [], lw=lw, color=style["color"], linestyle=style["linestyle"], marker=style["marker"],
                      markersize=5)


def _markevery(n_points: int, position: int, n_variants: int):
    """Markers on a few points of a line, shifted per variant so that lines on top of each other still show all
    their markers."""
    if n_points <= 12:
        return None
    step = max(1, n_points // 6)
    return (int(position * step / max(1, n_variants)) % step, step)


def coinciding(lines: Mapping[str, Tuple[np.ndarray, np.ndarray]]) -> List[List[str]]:
    """Groups (of 2 or more) of series with the same x and y: in a figure only the top one would show."""
    groups: List[List[str]] = []
    seen = set()
    names = list(lines)
    for i, a in enumerate(names):
        if a in seen:
            continue
        group = [a]
        for b in names[i + 1:]:
            (xa, ya), (xb, yb) = lines[a], lines[b]
            if b not in seen and xa.shape == xb.shape and ya.shape == yb.shape and np.allclose(xa, xb) \
                    and np.allclose(ya, yb, atol=1e-9):
                group.append(b)
        if len(group) > 1:
            seen.update(group)
            groups.append(group)
    return groups


def _note_coinciding(ax, groups: List[List[str]], names: Mapping[str, str], what: str = "curves") -> None:
    """Say above the panel (between it and its title) which series lie on top of each other."""
    if not groups:
        return
    width_in = ax.get_figure().get_size_inches()[0] * ax.get_position().width
    chars = max(20, int(width_in / 0.06))
    lines = textwrap.wrap(f"same {what}: " + "; ".join(" = ".join(names[v] for v in g) for g in groups), chars)
    if len(lines) > 2:  # too many to name: count them
        hidden = sum(len(g) - 1 for g in groups)
        lines = textwrap.wrap(f"{hidden} {what} lie exactly on another variant's ({len(groups)} groups of equal "
                              f"{what})", chars)
    ax.text(0.5, 1.012, "\n".join(lines), transform=ax.transAxes, ha="center", va="bottom", fontsize="x-small",
            color="0.3")
    if ax.get_title():
        ax.set_title(ax.get_title(), pad=6 + 9 * len(lines))


def save(fig, out_stem: Path) -> List[Path]:
    paths = [out_stem.with_suffix(".png"), out_stem.with_suffix(".pdf")]
    for path in paths:
        # No creation date in the PDF: the same runs give the same bytes, so a committed report changes only
        # where its content does.
        fig.savefig(path, dpi=DPI, metadata={"CreationDate": None} if path.suffix == ".pdf" else None)
    plt.close(fig)
    return paths


# --- learning curves --------------------------------------------------------------------------------------------------

def moving_average(success: np.ndarray, xs: np.ndarray, window: int) -> Tuple[np.ndarray, np.ndarray]:
    """Each run's mean over the last ``window`` evaluations, placed at the last of them (rl-baselines3-zoo's
    plot smoothing); the first window - 1 evaluations have no full window and are dropped."""
    window = int(min(max(1, window), success.shape[1]))
    if window == 1:
        return success, xs
    cumulative = np.cumsum(np.pad(success, ((0, 0), (1, 0))), axis=1)
    return (cumulative[:, window:] - cumulative[:, :-window]) / window, xs[window - 1:]


def centre_and_band(success: np.ndarray, band: str):
    if band == "iqr":
        return np.median(success, axis=0), np.percentile(success, 25, axis=0), np.percentile(success, 75, axis=0)
    low, high = bootstrap_mean_ci(success)
    return success.mean(axis=0), low, high


def _runs(n: int) -> str:
    return f"{n} run" if n == 1 else f"{n} runs"


def seeds_text(counts: Sequence[int]) -> str:
    low, high = min(counts), max(counts)
    return f"n = {low}" if low == high else f"n = {low}–{high}"


def env_panels(n_envs: int, legend_labels: Sequence[str], ylabel: str):
    """A figure with a panel per env (up to 3 a row, one shared success axis labelled ``ylabel`` on the left;
    spare panels hidden) and room for a legend of ``legend_labels`` below: (figure, the envs' axes in order, the
    legend plan)."""
    n_cols = min(3, n_envs)
    n_rows = int(np.ceil(n_envs / n_cols))
    legend = LegendPlan(legend_labels, (5.2 if n_cols == 1 else 4.4) * n_cols)
    fig, axes = plt.subplots(n_rows, n_cols, squeeze=False, layout="constrained", sharey=True,
                             figsize=(legend.width, 3.4 * n_rows + 0.9 + legend.extra_height))
    for index in range(n_envs, n_rows * n_cols):
        axes[index // n_cols][index % n_cols].axis("off")
    panels = [axes[index // n_cols][index % n_cols] for index in range(n_envs)]
    for index, ax in enumerate(panels):
        ax.set_ylim(-0.03, 1.03)
        ax.grid(alpha=0.3)
        if index % n_cols == 0:
            ax.set_ylabel(ylabel)
    return fig, panels, legend


def plot_learning_curves(curves: dict, out_stem: Path, x: str, band: str, smooth: int = 1,
                         labels: Mapping[str, str] = (), order: Optional[Sequence[str]] = None,
                         styles: Optional[Dict[str, dict]] = None, marks: Sequence[dict] = (),
                         runs: str = "lines") -> List[Path]:
    """Test success per env (a panel each) and variant (a line each): the median (``band="iqr"``) or mean
    (``"ci"``) over seeds; with ``runs="lines"`` a variant with at most FEW_SEEDS seeds has its runs as thin
    lines, else a band (25–75% of runs, or the 95% bootstrap CI of the mean); ``runs="band"``: every variant of
    two or more seeds as its centre and band, so that arms whose runs cross stay apart. ``smooth`` > 1: each run's
    moving average over that many evaluations first. Each run's final policy test (``curves``' final_tests), where
    it has one, is a hollow diamond at the run's last x: the measure of a final-test table, over other episodes
    than the curve's evaluations. ``marks`` (analysis.tables.reference_marks): the seed's budget as a dotted line
    on its env's panel, and its number there as a star in the colour of each variant it is of, inside the axes.
    The title says what is drawn; the legend gives each variant's number of seeds. Writes ``out_stem``.png and
    .pdf; returns their paths."""
    envs = sorted({env for env, _ in curves}, key=natural_sort_key)
    order = list(order) if order is not None else variant_order([v for _, v in curves])
    styles = styles or variant_styles(order)
    present = [v for v in order if any((env, v) in curves for env in envs)]
    names = display_names(present, labels)
    seeds = {v: [curves[(e, v)]["success"].shape[0] for e in envs if (e, v) in curves] for v in present}
    fig, panels, legend = env_panels(len(envs), [f"{names[v]} ({seeds_text(seeds[v])})" for v in present],
                                     "test success rate")
    drew_runs = drew_band = drew_marks = drew_tests = False
    for env, ax in zip(envs, panels):
        centres = {}
        for position, variant in enumerate(present):
            if (env, variant) not in curves:
                continue
            curve = curves[(env, variant)]
            success, xs = moving_average(np.asarray(curve["success"], float), np.asarray(curve["x"], float), smooth)
            centre, low, high = centre_and_band(success, band)
            style = styles[variant]
            n = success.shape[0]
            if 1 < n <= FEW_SEEDS and runs == "lines":
                for run in success:
                    ax.plot(xs, run, lw=0.8, alpha=0.45, color=style["color"], linestyle=style["linestyle"])
                drew_runs = True
            elif n > 1:
                ax.fill_between(xs, low, high, color=style["color"], alpha=0.18, lw=0)
                drew_band = True
            ax.plot(xs, centre, lw=2, color=style["color"], linestyle=style["linestyle"], marker=style["marker"],
                    markersize=5, markevery=_markevery(len(xs), position, len(present)))
            centres[variant] = (xs, centre)
            tested = np.isfinite(curve.get("final_tests", np.array([])))
            if tested.any():
                ax.plot(np.asarray(curve["final_x"])[tested], np.asarray(curve["final_tests"])[tested],
                        linestyle="none", marker="D", markersize=6, markerfacecolor="none", markeredgewidth=1.3,
                        color=style["color"], zorder=4)
                drew_tests = True
        drew_marks = _draw_marks(ax, [m for m in marks if m["env"] == env], styles, x) or drew_marks
        ax.set_title(env_display(env, labels))
        _note_coinciding(ax, coinciding(centres), names)
        format_x_axis(ax, x)
    legend.draw(fig, [_handle(styles[v]) for v in present])
    _title(fig, *learning_curve_title(band, smooth, drew_runs, drew_band,
                                      all(max(n) == 1 for n in seeds.values()), drew_marks, drew_tests))
    return save(fig, out_stem)


def _draw_marks(ax, marks: Sequence[dict], styles: Mapping[str, dict], x: str) -> bool:
    """The seed's budgets on one panel (a dotted line each) and its numbers there (a star per variant); whether
    any. A budget far beyond herlab's runs (more than BEYOND times the axis) would squash the curves: it is named
    in the panel's corner instead, and its stars sit on the panel's right edge."""
    right = ax.get_xlim()[1]
    beyond = sorted({m["x"] for m in marks if m["x"] > BEYOND * right})
    for seed_x in sorted({m["x"] for m in marks} - set(beyond)):
        ax.axvline(seed_x, color="0.35", linestyle=":", lw=1.2, zorder=1)
    if beyond:
        ax.text(0.02, 0.97, "seed's budget → " + ", ".join(
                    f"{format_steps(b)} env steps" if x == "env_steps" else f"{b + 1:g} epochs" for b in beyond),
                transform=ax.transAxes, ha="left", va="top", fontsize=8, color="0.25")  # where curves start low
    left, right = ax.get_xlim()  # as the budgets drawn to scale widened it
    stars = sorted(((right if m["x"] in beyond else m["x"], m["value"], m["x"] in beyond, v) for m in marks
                    if m["value"] is not None for v in m["variants"] if v in styles), key=lambda s: (s[0], s[1]))
    shift, previous = 0, None
    for star_x, value, at_edge, variant in stars:
        # stars at one budget closer than STAR_GAP in value would hide each other: each such one moves a step
        # aside, towards the inside of the axes (leftwards in the right half, where a budget usually ends the
        # curves), so that none is cut by the frame; a star on the right edge sits just inside it
        near = previous is not None and previous[0] == star_x and value - previous[1] < STAR_GAP
        shift = shift + 1 if near else 0
        previous = (star_x, value)
        inward = -1 if at_edge or star_x > (left + right) / 2 else 1
        points = inward * (9 * shift + (STAR_INSET if at_edge else 0))
        ax.plot([star_x], [value], linestyle="none", marker="*", markersize=13, color=styles[variant]["color"],
                markeredgecolor="black", markeredgewidth=0.8, zorder=5, clip_on=False,
                transform=offset_copy(ax.transData, fig=ax.figure, x=points, units="points"))
    ax.set_xlim(left, right)  # the stars and budgets above do not widen the axis
    return bool(marks)


def learning_curve_title(band: str, smooth: int, drew_runs: bool, drew_band: bool,
                         all_single: bool = False, drew_marks: bool = False,
                         drew_tests: bool = False) -> Tuple[str, str]:
    """What the learning-curve figure draws: its title and subtitle (also the report's caption)."""
    if all_single:
        parts = ["thick line: each variant's only run (1 seed)"]
    else:
        parts = [f"thick line: {CENTRE_NAMES[band]} over seeds"]
    if drew_runs:
        parts.append(f"thin lines: each run (variants with ≤ {FEW_SEEDS} seeds)")
    if drew_band:
        parts.append(f"band: {BAND_NAMES[band]}" + ("" if not drew_runs else f" (variants with > {FEW_SEEDS} seeds)"))
    if drew_tests:
        parts.append(FINAL_TEST_MARKS)
    if smooth > 1:
        parts.append(f"each run smoothed: moving average over {smooth} evaluations")
    if drew_marks:
        parts.append(SEED_MARKS)
    return "Test success rate", "; ".join(parts)


# --- aggregate figures ------------------------------------------------------------------------------------------------

AGGREGATE_TITLES = {"median": "Median", "iqm": "IQM", "mean": "Mean", "optimality_gap": "Optimality gap"}


def _interval_rows(ax, rows: Sequence[Tuple[str, float, float, float, dict]]) -> None:
    """rliable's interval plot: one bar per row from low to high, a black tick at the point estimate (visible
    also where the interval has no width)."""
    for i, (_, point, low, high, style) in enumerate(rows):
        y = len(rows) - 1 - i
        ax.barh(y, max(high - low, 0.0), left=low, height=0.6, color=style["color"], alpha=0.75, lw=0)
        ax.plot([point, point], [y - 0.3, y + 0.3], color="k", lw=1.8, solid_capstyle="butt")
    ax.set_yticks(range(len(rows)))
    ax.set_ylim(-0.6, len(rows) - 0.4)
    ax.grid(axis="x", alpha=0.3)
    ax.spines[["top", "right", "left"]].set_visible(False)
    ax.tick_params(axis="y", length=0)


def _unit_range(lows, highs, minimum: float = 0.25) -> Tuple[float, float]:
    """An x range for values in [0, 1]: the data with a margin, at least ``minimum`` wide, a little past 0 and 1 so
    that a tick on either end shows."""
    low, high = float(np.nanmin(lows)), float(np.nanmax(highs))
    pad = max(0.03, 0.08 * (high - low))
    low, high = max(0.0, low - pad), min(1.0, high + pad)
    if high - low < minimum:  # a point (one seed) or a narrow interval: keep a readable scale
        centre = (high + low) / 2
        low, high = max(0.0, centre - minimum / 2), min(1.0, centre + minimum / 2)
        low, high = (0.0, minimum) if low == 0.0 else (1.0 - minimum, 1.0) if high == 1.0 else (low, high)
    margin = 0.02 * (high - low)
    return low - margin, high + margin


def plot_aggregate_metrics(table, out_stem: Path, order: Sequence[str], styles: Dict[str, dict],
                           labels: Mapping[str, str] = (), subtitle: str = "") -> List[Path]:
    """rliable's interval-estimate plot: for each of median, IQM, mean and optimality gap a panel of one bar (the
    95% CI) and tick (the point estimate) per variant. ``table``: aggregate.interval_estimates' frame."""
    rows = table.set_index("variant")
    present = [v for v in order if v in rows.index]
    names = display_names(present, labels)
    label_in = 0.3 + 0.075 * max(len(names[v]) for v in present)
    fig, axes = plt.subplots(1, len(METRICS), figsize=(label_in + 2.3 * len(METRICS), 1.6 + 0.38 * len(present)),
                             layout="constrained", sharey=True)
    for ax, metric in zip(axes, METRICS):
        data = [(v, rows.at[v, metric], rows.at[v, f"{metric}_low"], rows.at[v, f"{metric}_high"], styles[v])
                for v in present]
        _interval_rows(ax, data)
        ax.set_xlim(*_unit_range([d[2] for d in data] + [d[1] for d in data],
                                 [d[3] for d in data] + [d[1] for d in data]))
        ax.xaxis.set_major_locator(MaxNLocator(nbins=4, steps=[1, 2, 2.5, 5, 10]))
        ax.set_title(AGGREGATE_TITLES[metric] + (" (lower is better)" if metric == "optimality_gap" else ""),
                     fontsize="medium")
    axes[0].set_yticklabels([names[v] for v in reversed(present)])
    fig.supxlabel("final test success rate (optimality gap: mean shortfall from 1)", fontsize="medium")
    _title(fig, "Aggregate final success", subtitle)
    return save(fig, out_stem)


def plot_performance_profiles(profiles: Mapping[str, dict], out_stem: Path, order: Sequence[str],
                              styles: Dict[str, dict], labels: Mapping[str, str] = (), subtitle: str = "",
                              runs: Optional[Mapping[str, int]] = None) -> List[Path]:
    """Fraction of runs with final success > tau against tau, a 95% stratified bootstrap band per variant."""
    present = [v for v in order if v in profiles]
    names = display_names(present, labels)
    legend = LegendPlan([names[v] + (f" ({_runs(runs[v])})" if runs else "") for v in present], 5.6)
    fig, ax = plt.subplots(figsize=(legend.width, 4.3 + legend.extra_height), layout="constrained")
    lines = {}
    for position, v in enumerate(present):
        p, style = profiles[v], styles[v]
        ax.fill_between(p["tau"], p["low"], p["high"], step="post", color=style["color"], alpha=0.15, lw=0)
        ax.plot(p["tau"], p["fraction"], drawstyle="steps-post", lw=2, color=style["color"],
                linestyle=style["linestyle"], marker=style["marker"], markersize=5,
                markevery=_markevery(len(p["tau"]), position, len(present)))
        lines[v] = (p["tau"], p["fraction"])
    _note_coinciding(ax, coinciding(lines), names, "profiles")
    ax.set_xlabel("τ (final test success rate)")
    ax.set_ylabel("fraction of runs with final success > τ")
    ax.set_xlim(0, 1)
    ax.set_ylim(-0.03, 1.03)
    ax.grid(alpha=0.3)
    legend.draw(fig, [_handle(styles[v]) for v in present])
    _title(fig, "Performance profile of final success", subtitle)
    return save(fig, out_stem)


PAIR_PLOT_MAX = 15  # unordered pairs drawn as intervals; more variants get a matrix


def plot_probability_of_improvement(table, out_stem: Path, order: Sequence[str], styles: Dict[str, dict],
                                    labels: Mapping[str, str] = (), env: str = "all envs",
                                    subtitle: str = "", n_envs: int = 1) -> List[Path]:
    """P(X > Y) of final success: for up to PAIR_PLOT_MAX pairs, rliable's plot (one row "X vs Y" per pair, bar =
    95% CI, tick = estimate, dashed line at 0.5, the numbers on the right); for more, a matrix of P(row > column)
    estimates. ``table``: aggregate.improvement_ci_table's frame; ``env``: which of its envs (or "all envs");
    ``n_envs``: how many envs that is (a pair with one run per env has no CI)."""
    rows = table[table.env == env].set_index(["variant_x", "variant_y"])
    present = [v for v in order if v in set(rows.index.get_level_values(0))]
    names = display_names(present, labels)
    pairs = [(x, y) for i, x in enumerate(present) for y in present[i + 1:] if (x, y) in rows.index]
    if len(pairs) <= PAIR_PLOT_MAX:
        text = [f"{names[x]}  vs  {names[y]}" for x, y in pairs]
        label_in = 0.3 + 0.072 * max(map(len, text))
        fig, ax = plt.subplots(figsize=(label_in + 5.4, 1.9 + 0.4 * len(pairs)), layout="constrained")
        data = [(f"{x} vs {y}", rows.at[(x, y), "p_x_better"], rows.at[(x, y), "low"], rows.at[(x, y), "high"],
                 styles[x]) for x, y in pairs]
        _interval_rows(ax, data)
        ax.set_yticklabels(list(reversed(text)))
        ax.axvline(0.5, color="0.4", ls="--", lw=1)
        ax.set_xlim(-0.02, 1.02)
        ax.set_xlabel("P(X > Y): chance that a run of X ends above a run of Y")
        for i, (x, y) in enumerate(pairs):  # the numbers of each row, beside it
            _, p, lo, hi, _ = data[i]
            single = rows.at[(x, y), "runs_x"] == n_envs and rows.at[(x, y), "runs_y"] == n_envs
            ax.text(1.03, len(data) - 1 - i, f"{p:.2f} (1 seed: no CI)" if single else f"{p:.2f} [{lo:.2f}, {hi:.2f}]",
                    transform=ax.get_yaxis_transform(), va="center", ha="left", fontsize="small")
        title = "Probability of improvement of final success"
    else:
        matrix = np.full((len(present), len(present)), np.nan)
        for i, x in enumerate(present):
            for j, y in enumerate(present):
                if (x, y) in rows.index:
                    matrix[i, j] = rows.at[(x, y), "p_x_better"]
        size = 2.5 + 0.28 * len(present) + 0.065 * max(len(names[v]) for v in present)
        fig, ax = plt.subplots(figsize=(size + 1.0, size + 0.6), layout="constrained")
        cmap = plt.get_cmap("RdBu").copy()
        cmap.set_bad("0.85")  # the diagonal: a variant against itself
        image = ax.imshow(np.ma.masked_invalid(matrix), cmap=cmap, vmin=0, vmax=1)
        ticks = [names[v] for v in present]
        ax.set_xticks(range(len(present)), ticks, rotation=90, fontsize="x-small")
        ax.set_yticks(range(len(present)), ticks, fontsize="x-small")
        ax.set_xlabel("Y")
        ax.set_ylabel("X")
        if len(present) <= 12:
            for i in range(len(present)):
                for j in range(len(present)):
                    if not np.isnan(matrix[i, j]):
                        ax.text(j, i, f"{matrix[i, j]:.2f}", ha="center", va="center", fontsize="x-small")
        fig.colorbar(image, ax=ax, shrink=0.6, label="P(X > Y)")
        title = "Probability of improvement P(X > Y) of final success (CIs: probability_of_improvement_ci.csv)"
    _title(fig, title, subtitle)
    return save(fig, out_stem)


def plot_sample_efficiency(efficiency: Mapping[str, dict], out_stem: Path, order: Sequence[str],
                           styles: Dict[str, dict], labels: Mapping[str, str] = (), subtitle: str = "") -> List[Path]:
    """IQM of test success over all envs' runs against env steps, a 95% stratified bootstrap band per variant."""
    present = [v for v in order if v in efficiency]
    names = display_names(present, labels)
    legend = LegendPlan([f"{names[v]} ({_runs(efficiency[v]['runs'])})" for v in present], 5.8)
    fig, ax = plt.subplots(figsize=(legend.width, 4.3 + legend.extra_height), layout="constrained")
    lines = {}
    for position, v in enumerate(present):
        e, style = efficiency[v], styles[v]
        ax.fill_between(e["x"], e["low"], e["high"], color=style["color"], alpha=0.18, lw=0)
        ax.plot(e["x"], e["iqm"], lw=2, color=style["color"], linestyle=style["linestyle"], marker=style["marker"],
                markersize=5, markevery=_markevery(len(e["x"]), position, len(present)))
        lines[v] = (e["x"], e["iqm"])
    _note_coinciding(ax, coinciding(lines), names)
    format_x_axis(ax, "env_steps")
    ax.set_ylabel("IQM of test success rate")
    ax.set_ylim(-0.03, 1.03)
    ax.grid(alpha=0.3)
    legend.draw(fig, [_handle(styles[v]) for v in present])
    _title(fig, "Sample efficiency: IQM of test success over envs and seeds", subtitle)
    return save(fig, out_stem)


AXIS_NAMES = {"env.n_bits": "number of bits n", "k": "k (relabelled goals per original goal)"}


def axis_name(key: str) -> str:
    """The x-axis label of a figure against a config key."""
    return AXIS_NAMES.get(key, KEY_NAMES.get(key, key))


def uses_log_axis(values: Sequence[float]) -> bool:
    """A log2 axis where the values are positive and span a factor of 16 or more (k = 1, 2, 4, 8, 16), so that
    small values do not crowd together; a linear one otherwise (bits 5 to 50)."""
    values = np.asarray(values, float)
    return bool(values.size) and values.min() > 0 and values.max() / values.min() >= 16


def plot_final_against(frame, key: str, out_stem: Path, band: str, labels: Mapping[str, str] = ()) -> List[Path]:
    """Final success against a numeric config key (tables.final_against's frame), a panel per env and a line per
    series: the median with its 25-75% band (``band="iqr"``) or the mean with its 95% bootstrap CI (``"ci"``) over
    seeds, and every run's final success as a dot (shifted a little sideways so that equal ones stay visible)."""
    envs = sorted(set(frame.env), key=natural_sort_key)
    order = list(dict.fromkeys(frame.series))
    styles = variant_styles(order)
    names = display_names(order, labels)
    seeds = {s: frame[frame.series == s].seeds.tolist() for s in order}
    fig, panels, legend = env_panels(len(envs), [f"{names[s]} ({seeds_text(seeds[s])})" for s in order],
                                     "final test success rate")
    log = uses_log_axis(frame.value)
    for env, ax in zip(envs, panels):
        _final_against_panel(ax, frame, env, key, band, order, styles, names, log)
        ax.set_title(env_display(env, labels))
    legend.draw(fig, [_handle(styles[s]) for s in order])
    _title(fig, f"Final success against {axis_name(key)}", final_against_subtitle(band))
    return save(fig, out_stem)


def plot_paper_measures(frames: Mapping[str, object], key: str, out_stem: Path, band: str,
                        labels: Mapping[str, str] = ()) -> List[Path]:
    """The HER paper's Figure 6 layout against a numeric key (k): a column per env, a row per measure of
    ``frames`` (measure -> tables.final_against's frame by that measure; the highest test success over training
    on top, the average over training below), drawn as :func:`plot_final_against` draws one."""
    measures = list(frames)
    first = frames[measures[0]]
    envs = sorted(set(first.env), key=natural_sort_key)
    order = list(dict.fromkeys(first.series))
    styles = variant_styles(order)
    names = display_names(order, labels)
    seeds = {s: first[first.series == s].seeds.tolist() for s in order}
    legend = LegendPlan([f"{names[s]} ({seeds_text(seeds[s])})" for s in order], 4.4 * len(envs))
    fig, axes = plt.subplots(len(measures), len(envs), squeeze=False, layout="constrained", sharey=True,
                             figsize=(legend.width, 3.0 * len(measures) + 0.9 + legend.extra_height))
    log = uses_log_axis(first.value)
    for row, measure in enumerate(measures):
        for column, env in enumerate(envs):
            ax = axes[row][column]
            ax.set_ylim(-0.03, 1.03)
            ax.grid(alpha=0.3)
            _final_against_panel(ax, frames[measure], env, key, band, order, styles, names, log)
            ax.set_title(f"{env_display(env, labels)}: {MEASURE_TITLES.get(measure, measure)}", fontsize=10)
            if column == 0:
                ax.set_ylabel("test success rate")
    legend.draw(fig, [_handle(styles[s]) for s in order])
    _title(fig, f"The HER paper's two measures against {axis_name(key)}", final_against_subtitle(band))
    return save(fig, out_stem)


MEASURE_TITLES = {"highest": "highest over training", "average": "average over training"}


def _final_against_panel(ax, frame, env: str, key: str, band: str, order, styles, names, log: bool) -> None:
    """One env's panel of final success against ``key``: a line (centre and band) per series, every run a dot."""
    centre, low, high = ("median", "q25", "q75") if band == "iqr" else ("mean", "ci_low", "ci_high")
    lines = {}
    for position, series in enumerate(order):
        rows = frame[(frame.env == env) & (frame.series == series)]
        if rows.empty:
            continue
        style, xs = styles[series], rows.value.to_numpy(float)
        ax.fill_between(xs, rows[low].fillna(rows[centre]), rows[high].fillna(rows[centre]),
                        color=style["color"], alpha=0.18, lw=0)
        ax.plot(xs, rows[centre], lw=2, color=style["color"], linestyle=style["linestyle"],
                marker=style["marker"], markersize=5)
        shift = (position - (len(order) - 1) / 2) * 0.015  # of the axis' span: each series' dots side by side
        for x, finals in zip(xs, rows.finals):
            scores = [float(v) for v in str(finals).split(";")]
            at = x * 2 ** (shift * 8) if log else x + shift * (xs.max() - xs.min() or 1.0)
            ax.plot([at] * len(scores), scores, linestyle="none", marker=style["marker"], markersize=3.5,
                    color=style["color"], alpha=0.5)
        lines[series] = (xs, rows[centre].to_numpy(float))
    _note_coinciding(ax, coinciding(lines), names, what="lines")
    values = sorted(set(frame[frame.env == env].value))
    if log:
        ax.set_xscale("log", base=2)
    ax.set_xticks(values, [f"{v:g}" for v in values])
    ax.set_xlabel(axis_name(key))


def final_against_subtitle(band: str) -> str:
    """What the figure against a key draws (also its caption in the report)."""
    return f"line: {CENTRE_NAMES[band]} over seeds; band: {BAND_NAMES[band]}; dots: each run"


def learning_curve_caption(curves: dict, band: str, smooth: int = 1, marks: Sequence[dict] = (),
                           runs: str = "lines") -> str:
    """The README's one line under learning_curves.png: what is drawn, from the same rule as the figure."""
    counts = [np.asarray(c["success"]).shape[0] for c in curves.values()]
    envs = {env for env, _ in curves}
    lines = runs == "lines"
    tested = any(np.isfinite(c.get("final_tests", np.array([]))).any() for c in curves.values())
    _, text = learning_curve_title(band, smooth, lines and any(1 < n <= FEW_SEEDS for n in counts),
                                   any(n > (FEW_SEEDS if lines else 1) for n in counts), max(counts) == 1,
                                   any(m["env"] in envs for m in marks), tested)
    return f"Test success rate per env (panel) and variant (colour): {text}; n in the legend: seeds per variant."
