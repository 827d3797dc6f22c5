"""The original's figures from our runs: curves per figure, captions with the seed counts,
and the matplotlib figures.
"""

from __future__ import annotations

from typing import Any

import pandas as pd

from rlstudy.envs import solved_threshold
from rlstudy.report.html import caption_html
from rlstudy.report.original import SEED_FIGURES
from rlstudy.report.store import RunStore, figure_runs, many_seed_runs


__all__ = ["figure_label", "figure_curves", "figure_caption", "figure_plot", "many_seed_plot"]


def figure_label(row: pd.Series) -> str:
    """The curve's legend label: config.label, else the variant."""
    return row["label"] if isinstance(row["label"], str) and row["label"] else row["variant"]


def figure_curves(store: RunStore, figure: int) -> dict[str, pd.DataFrame]:
    """label -> tidy returns of every run in one figure (for plots.plot_learning_curves)."""
    out: dict[str, pd.DataFrame] = {}
    for run_id, row in figure_runs(store, figure).iterrows():
        label = figure_label(row)
        if label in out:
            label = f"{label} [{row['name']}]"
        out[label] = store.returns[run_id]
    return out


def figure_caption(store: RunStore, figure: int) -> str:
    """'Figure N: <seed caption>, mean over S seeds, band ±1 std.' with S from the data."""
    runs = figure_runs(store, figure)
    seeds = sorted(set(int(s) for s in runs["n_seeds"])) if not runs.empty else []
    s = " / ".join(str(x) for x in seeds) if seeds else "no"
    return (f"Figure {figure}: {SEED_FIGURES[figure].caption}; mean over {s} seeds, "
            f"shaded band ±1 std across seeds.")


def _curves_plot(curves: dict[str, pd.DataFrame], env: str) -> Any:
    """A matplotlib Figure of learning curves with the env's solved threshold dotted."""
    import matplotlib.pyplot as plt

    from rlstudy.plots import plot_learning_curves

    fig, ax = plt.subplots(figsize=(7.5, 3.9))
    plot_learning_curves(curves, ax=ax, optimal=solved_threshold(env))
    ax.legend(loc="lower right", frameon=True, fontsize=8)
    return fig


def figure_plot(store: RunStore, figure: int, env: str) -> tuple[Any, str]:
    """(a matplotlib Figure of the seed figure's curves or None when it has no runs, its
    caption as HTML). The dotted line is the env's solved threshold."""
    caption = caption_html(figure_caption(store, figure)
                           + f" Dotted line: the solved threshold ({solved_threshold(env):g}).")
    curves = figure_curves(store, figure)
    if not curves:
        return None, "<p class='missing'>No runs for this figure.</p>" + caption
    return _curves_plot(curves, env), caption


def many_seed_plot(store: RunStore, figure: int, env: str) -> tuple[Any, str]:
    """(Figure, caption HTML) of :func:`many_seed_runs`; (None, a notice) without them."""
    runs = many_seed_runs(store, figure)
    if runs.empty:
        return None, f"<p class='missing'>No many-seed runs for Figure {figure}.</p>"
    seeds = " / ".join(str(int(n)) for n in sorted(set(runs["n_seeds"])))
    curves = {figure_label(row): store.returns[i] for i, row in runs.iterrows()}
    caption = caption_html(f"Figure {figure} with {seeds} seeds: {SEED_FIGURES[figure].caption};"
                           f" the same configurations as Figure {figure} (its seeds 0–4 are "
                           f"these runs' first five), shaded band ±1 std across seeds.")
    return _curves_plot(curves, env), caption
