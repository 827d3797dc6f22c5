"""Plots (matplotlib/seaborn): learning curves (mean over seeds with a 95% interval band or a
±1 std band), forest plots of effects with intervals, and ours-vs-published scatters. Each
takes ``ax=None`` and returns the Axes; none reads files."""

from __future__ import annotations

import io
from collections.abc import Collection, Mapping, Sequence
from typing import Any, Literal

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import seaborn as sns

from rlstudy.metrics import returns_matrix

__all__ = ["PALETTE", "palette", "plot_learning_curves", "plot_forest", "spread_labels",
           "scatter_limits", "plot_scatter", "render_math"]


#: Paul Tol's "bright" qualitative scheme: seven hues a colour-blind reader tells apart (no two
#: shades of one hue), in the order curves take them
PALETTE = ("#4477AA", "#EE6677", "#228833", "#CCBB44", "#66CCEE", "#AA3377", "#BBBBBB")


def palette(n: int) -> list[str]:
    """The first ``n`` colours of :data:`PALETTE` (cycling past seven)."""
    return [PALETTE[k % len(PALETTE)] for k in range(max(n, 1))]


def _curve(returns: pd.DataFrame | np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(returns [S, E], episode numbers [E]) of a tidy returns frame or of an [S, E] array
    (its episodes numbered from 0); the array is not written to."""
    if isinstance(returns, np.ndarray):
        return returns, np.arange(returns.shape[1])
    return returns_matrix(returns)[1], np.sort(returns["episode"].unique())


def plot_learning_curves(curves: Mapping[str, pd.DataFrame | np.ndarray],
                         ax: plt.Axes | None = None, title: str | None = None, smooth: int = 1,
                         optimal: float | None = None,
                         band: Literal["ci", "std"] = "ci",
                         limits: tuple[float, float] | None = None,
                         banded: Collection[str] | None = None) -> plt.Axes:
    """One line per label: mean return over seeds with a band: ``ci`` the 95% t interval of
    the mean (two curves whose bands do not overlap differ), ``std`` ±1 std across seeds;
    ``banded``: the labels that get a band (None: all).

    ``curves`` maps a label to a tidy returns frame (seed, episode, return) or to its
    returns as [seeds, episodes] (episodes numbered from 0). ``smooth`` > 1
    applies a trailing moving average of that many episodes to each seed first.
    ``optimal``: a horizontal dotted line (e.g. a solved bar). ``limits``: the returns an
    episode can have (lowest, highest); bands are cut there.
    """
    from scipy import stats as sp_stats

    if ax is None:
        _, ax = plt.subplots(figsize=(7, 4))
    for color, (label, returns) in zip(palette(len(curves)), curves.items()):
        m, episodes = _curve(returns)
        if smooth > 1:
            kernel = np.ones(smooth) / smooth
            m = np.stack([np.convolve(row, kernel, mode="full")[: row.size] /
                          np.convolve(np.ones(row.size), kernel, mode="full")[: row.size]
                          for row in m])
        mean = m.mean(axis=0)
        half = m.std(axis=0, ddof=1) if m.shape[0] > 1 else np.zeros_like(mean)
        if band == "ci" and m.shape[0] > 1:
            half = half / np.sqrt(m.shape[0]) * sp_stats.t.ppf(0.975, m.shape[0] - 1)
        sns.lineplot(x=episodes, y=mean, ax=ax, color=color, label=f"{label} ({m.shape[0]} seeds)")
        low, high = mean - half, mean + half
        if limits is not None:
            low, high = np.clip(low, *limits), np.clip(high, *limits)
        if banded is None or label in banded:
            ax.fill_between(episodes, low, high, color=color, alpha=0.2, linewidth=0)
    if optimal is not None:
        ax.axhline(optimal, color="grey", linestyle=":", linewidth=1)
    ax.set_xlabel("episode")
    ax.set_ylabel("episodic return")
    if title:
        ax.set_title(title)
    ax.legend(loc="best", frameon=False)
    return ax


def plot_forest(labels: Sequence[str], estimates: Sequence[float], lows: Sequence[float],
                highs: Sequence[float], colors: Sequence[str], ax: plt.Axes | None = None,
                xlabel: str = "effect", zero: float = 0.0,
                limits: tuple[float, float] | None = None, fontsize: float = 8) -> plt.Axes:
    """A forest plot: one row per label (top to bottom), its estimate as a dot and its
    interval as a bar, coloured per row; a vertical line at ``zero`` (no effect). With
    ``limits`` (lo, hi) the x axis stops there and a value beyond it is drawn at the edge,
    a bar cut there ending in a triangle that points on."""
    n = len(labels)
    if ax is None:
        _, ax = plt.subplots(figsize=(7, 0.32 * n + 0.9))
    lo_lim, hi_lim = limits if limits is not None else (-np.inf, np.inf)
    y = np.arange(n)[::-1]
    for yi, e, lo, hi, c in zip(y, estimates, lows, highs, colors):
        e_, lo_, hi_ = (float(np.clip(v, lo_lim, hi_lim)) for v in (e, lo, hi))
        ax.plot([lo_, hi_], [yi, yi], color=c, linewidth=2.2, solid_capstyle="butt")
        ax.plot([e_], [yi], "o", color=c, markersize=5)
        for cut, edge, marker in ((hi > hi_lim, hi_lim, ">"), (lo < lo_lim, lo_lim, "<")):
            if cut:
                ax.plot([edge], [yi], marker=marker, color=c, markersize=6)
    ax.axvline(zero, color="grey", linewidth=1)
    ax.set_yticks(y)
    ax.set_yticklabels(labels, fontsize=fontsize)
    ax.set_ylim(-0.7, n - 0.3)
    if limits is not None:
        pad = 0.04 * (hi_lim - lo_lim)
        ax.set_xlim(lo_lim - pad, hi_lim + pad)
    ax.set_xlabel(xlabel)
    ax.grid(axis="y", visible=False)
    return ax


def spread_labels(xs: np.ndarray, ys: np.ndarray, widths: np.ndarray, height: float,
                  gap: float = 4.0, rounds: int = 300) -> np.ndarray:
    """Vertical positions for labels [n] that start right of their points (xs, ys in points,
    each label ``widths[i]`` wide and ``height`` tall, its left edge ``gap`` right of its
    point): overlapping labels are pushed apart vertically until none overlaps (or
    ``rounds`` passes). Returns the labels' centre heights [n], in points."""
    cy = np.asarray(ys, np.float64).copy()
    left = np.asarray(xs, np.float64) + gap
    right = left + np.asarray(widths, np.float64)
    for _ in range(rounds):
        moved = False
        for i in range(cy.size):
            for j in range(i + 1, cy.size):
                if left[i] >= right[j] or left[j] >= right[i]:
                    continue
                overlap = height - abs(cy[i] - cy[j])
                if overlap > 0.01:
                    up, down = (i, j) if (cy[i], ys[i]) >= (cy[j], ys[j]) else (j, i)
                    cy[up] += overlap / 2 + 0.01
                    cy[down] -= overlap / 2 + 0.01
                    moved = True
        if not moved:
            break
    return cy


def _label_points(ax: plt.Axes, x: np.ndarray, y: np.ndarray, names: Sequence[str],
                  limits: tuple[float, float], log: bool, color: Any, fontsize: float = 6
                  ) -> None:
    """Name each point right of it, labels spread apart (:func:`spread_labels`) and joined
    to their points by a thin line where they had to move."""
    fig = ax.figure
    assert isinstance(fig, plt.Figure), "a subfigure has no size of its own"
    box = ax.get_position()
    w_pt, h_pt = (fig.get_size_inches() * 72) * np.array([box.width, box.height])
    lo, hi = limits
    scale = (lambda v: (np.log10(v) - np.log10(lo)) / (np.log10(hi) - np.log10(lo))) if log \
        else (lambda v: (v - lo) / (hi - lo))
    px, py = scale(x) * w_pt, scale(y) * h_pt
    widths = np.array([0.6 * fontsize * len(n) for n in names])
    cy = spread_labels(px, py, widths, height=fontsize * 1.15)
    for xi, yi, name, dy in zip(x, y, names, cy - py):
        moved = abs(dy) > 1.0
        ax.annotate(name, (xi, yi), xytext=(4, dy), textcoords="offset points",
                    fontsize=fontsize, color=color, ha="left", va="center", zorder=5,
                    bbox={"boxstyle": "square,pad=0.05", "facecolor": "white",
                          "edgecolor": "none", "alpha": 0.85},
                    arrowprops={"arrowstyle": "-", "color": color, "linewidth": 0.4,
                                "alpha": 0.7, "shrinkA": 0, "shrinkB": 2} if moved else None)


def scatter_limits(frames: Sequence[pd.DataFrame]) -> tuple[float, float]:
    """Both axes' range for :func:`plot_scatter`: every x and y of ``frames`` (columns x, y),
    widened 1.6× each way on the log scale; (1, 1) without points."""
    frames = [df for df in frames if not df.empty]
    if not frames:
        return 1.0, 1.0
    values = np.concatenate([np.r_[df["x"].to_numpy(float), df["y"].to_numpy(float)]
                             for df in frames])
    return float(values.min()) / 1.6, float(values.max()) * 1.6


def plot_scatter(points: Mapping[str, pd.DataFrame], ax: plt.Axes | None = None,
                 xlabel: str = "published", ylabel: str = "ours", log: bool = True,
                 limits: tuple[float, float] | None = None,
                 colors: Sequence[str] | None = None) -> plt.Axes:
    """Ours against published, one colour per series (label -> frame with columns x, y,
    low, high, name): each point with its interval as a vertical bar and the line y = x.
    The first series' points are named; a later series' point is joined to the first
    series' point of the same name by a thin line (same x), so each row is read once. A bar
    cut at the axis ends in a triangle. ``limits``: both axes' range (default: the data's,
    widened 1.6× each way); ``colors``: one per series (default: :func:`palette`)."""
    if ax is None:
        _, ax = plt.subplots(figsize=(7, 6))
    colors = list(colors) if colors is not None else palette(len(points))
    frames = [df for df in points.values() if not df.empty]
    lo, hi = limits if limits is not None else scatter_limits(frames)
    first = next(iter(points.values()), pd.DataFrame())
    anchor = dict(zip(first.get("name", []), first.get("y", [])))
    for k, (color, (label, df)) in enumerate(zip(colors, points.items())):
        if df.empty:
            continue
        raw_low = df["low"].to_numpy(float)
        floor = lo if log else -np.inf
        low = np.clip(raw_low, floor, None)
        err = np.vstack([df["y"] - low, df["high"] - df["y"]])
        ax.errorbar(df["x"], df["y"], yerr=err, fmt="o", color=color, markersize=4,
                    capsize=2, linewidth=1, label=label, zorder=3)
        cut = raw_low < floor
        if cut.any():
            ax.plot(df["x"][cut], low[cut], marker="v", linestyle="none", color=color,
                    markersize=5, zorder=3)
        if k == 0:
            _label_points(ax, df["x"].to_numpy(float), df["y"].to_numpy(float),
                          list(df["name"]), (lo, hi), log, color)
        for x, yv, name in zip(df["x"], df["y"], df["name"]):
            if k > 0 and name in anchor:
                ax.plot([x, x], [anchor[name], yv], color="grey", linewidth=0.6, alpha=0.6,
                        zorder=2)
    if frames:
        ax.plot([lo, hi], [lo, hi], color="grey", linestyle="--", linewidth=1, label="y = x")
        ax.set_xlim(lo, hi)
        ax.set_ylim(lo, hi)
    if log:
        _log_axes(ax)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.legend(loc="upper left", frameon=True, fontsize=8)
    return ax


def _log_axes(ax: plt.Axes) -> None:
    """Both axes logarithmic, ticked at 1, 2, 5 × 10^k and written 20k, 50k, 100k."""
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    ax.set_xscale("log")
    ax.set_yscale("log")
    for axis in (ax.xaxis, ax.yaxis):
        axis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
        axis.set_major_formatter(FuncFormatter(lambda v, _: f"{v / 1000:g}k" if v >= 1000
                                               else f"{v:g}"))
        axis.set_minor_formatter(NullFormatter())


def render_math(tex: str, fontsize: float = 15, dpi: int = 150) -> bytes:
    """A PNG of one equation drawn with matplotlib's mathtext (no LaTeX, no MathJax):
    ``tex`` is the math without the surrounding ``$``. Returns the PNG's bytes."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(0.01, 0.01))
    fig.text(0, 0, f"${tex}$", fontsize=fontsize)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight", pad_inches=0.04,
                facecolor="white")
    return buf.getvalue()
