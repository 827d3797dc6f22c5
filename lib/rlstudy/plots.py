"""Learning-curve plots (seaborn): episodic return against episode, mean over seeds ± 1 std."""

from __future__ import annotations

import io
from collections.abc import Mapping

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import seaborn as sns

from rlstudy.metrics import returns_matrix

__all__ = ["plot_learning_curves", "render_math"]


def plot_learning_curves(curves: Mapping[str, pd.DataFrame], ax: plt.Axes | None = None,
                         title: str | None = None, smooth: int = 1,
                         optimal: float | None = None) -> plt.Axes:
    """One line per label: mean return over seeds with a ±1 std band.

    ``curves`` maps a label to a tidy returns frame (seed, episode, return). ``smooth`` > 1
    applies a trailing moving average of that many episodes to each seed first.
    """
    if ax is None:
        _, ax = plt.subplots(figsize=(7, 4))
    palette = sns.color_palette("colorblind", n_colors=max(len(curves), 1))
    for color, (label, returns) in zip(palette, curves.items()):
        seeds, m = returns_matrix(returns)
        if smooth > 1:
            kernel = np.ones(smooth) / smooth
            m = np.stack([np.convolve(row, kernel, mode="full")[: row.size] /
                          np.convolve(np.ones(row.size), kernel, mode="full")[: row.size]
                          for row in m])
        episodes = np.sort(returns["episode"].unique())
        mean = m.mean(axis=0)
        std = m.std(axis=0, ddof=1) if m.shape[0] > 1 else np.zeros_like(mean)
        sns.lineplot(x=episodes, y=mean, ax=ax, color=color, label=f"{label} ({len(seeds)} seeds)")
        ax.fill_between(episodes, mean - std, mean + std, color=color, alpha=0.2, linewidth=0)
    if optimal is not None:
        ax.axhline(optimal, color="grey", linestyle=":", linewidth=1)
    ax.set_xlabel("episode")
    ax.set_ylabel("episodic return")
    if title:
        ax.set_title(title)
    ax.legend(loc="best", frameon=False)
    return ax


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
