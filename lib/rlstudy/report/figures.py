"""The report's figures as matplotlib Figures with their captions: the original's Figures
2-6 from our runs (mean over seeds with a 95% interval band), the scatter of ours and the
replica's regret against the published, and the forest plot of the claims' effects.

Each function returns (Figure or None when there is nothing to draw, caption text); the
caption is also the image's alt text (:func:`rlstudy.report.html.figure_html`).
"""

from __future__ import annotations

import math
import textwrap
from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd

from rlstudy.report.claims import Claim
from rlstudy.report.original import SEED_FIGURES, SEED_SOLVED
from rlstudy.report.store import RunStore, figure_runs, many_seed_runs
from rlstudy.report.tables import REPLICA, reproduction, return_range, run_label
from rlstudy.report.text import fmt_bar

__all__ = ["SMOOTH", "MAX_BANDS", "VERDICT_COLORS", "figure_curves", "figure_caption",
           "figure_plot", "many_seed_plot", "scatter_plot", "claims_forest", "curves_plot"]

SMOOTH = 10  # episodes of the trailing moving average applied to every learning curve
MAX_BANDS = 4  # a panel with more lines shades fewer bands, so that they stay readable
VERDICT_COLORS = {"confirmed": "#1a7f37", "refuted": "#b42318", "equivalent": "#0072b2",
                  "inconclusive": "#8a8a8a"}


def figure_curves(store: RunStore, figure: int, series: str | None = None
                  ) -> dict[str, np.ndarray]:
    """label -> returns [seeds, episodes] (the store's read-only matrix) of every run in one
    figure (for plots.plot_learning_curves); ``series``: the replica's runs of it instead of
    ours."""
    out: dict[str, np.ndarray] = {}
    for run_id, row in figure_runs(store, figure, series).iterrows():
        label = run_label(row)
        if label in out:
            label = f"{label} [{row['name']}]"
        out[label] = store.matrix(str(run_id))
    return out


def _band_text(env: str) -> str:
    return (f"Lines: mean over seeds of a {SMOOTH}-episode moving average; bands: its 95% "
            f"interval (not the original's ±1 std); dotted: the original's solved bar "
            f"({fmt_bar(SEED_SOLVED[env])}).")


def _seeds_text(runs: pd.DataFrame) -> str:
    seeds = sorted(set(int(s) for s in runs["n_seeds"])) if not runs.empty else []
    return " / ".join(str(x) for x in seeds) if seeds else "no"


def figure_caption(store: RunStore, figure: int) -> str:
    """'Figure N: <the original's caption>, S seeds; right: the replica's ... Lines ...,
    bands ...' from the data."""
    ours, rep = figure_runs(store, figure), figure_runs(store, figure, REPLICA)
    side = (f"; left: our corrected code, right: the replica (the original's code), "
            f"{_seeds_text(rep)} seeds" if not rep.empty and not ours.empty else
            "; ours only: the replica ran the original's table rows, not these seeds"
            if not ours.empty else "")
    return (f"Figure {figure}: {SEED_FIGURES[figure].caption}, {_seeds_text(ours)} seeds"
            f"{side}. {_band_text(SEED_FIGURES[figure].env)}")


def curves_plot(curves: Mapping[str, pd.DataFrame | np.ndarray], env: str, height: float = 3.0,
                right: Mapping[str, pd.DataFrame | np.ndarray] | None = None,
                titles: tuple[str, str] = ("", "")) -> Any:
    """A matplotlib Figure of learning curves (smoothed, 95% bands) with the original's
    solved bar dotted (none for an env the original did not run); with ``right``, a second
    panel beside it on the same axes (same labels, same colours), each panel titled."""
    import matplotlib.pyplot as plt

    from rlstudy.plots import plot_learning_curves

    panels = [curves] + ([right] if right else [])
    fig, axes = plt.subplots(1, len(panels), figsize=(7.5, height), sharey=True, squeeze=False)
    for ax, data, title in zip(axes[0], panels, titles):
        plot_learning_curves(data, ax=ax, optimal=SEED_SOLVED.get(env), smooth=SMOOTH,
                             band="ci", limits=return_range(env),
                             title=(title or None) if right else None)
        if right:
            ax.title.set_fontsize(9)
    if not right:  # the legend under the plot, so that it never covers a curve
        axes[0][0].legend(loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=2,
                          frameon=False, fontsize=8)
        fig.tight_layout()
        return fig
    handles, labels = axes[0][0].get_legend_handles_labels()  # one legend for both panels
    for ax in axes[0]:
        ax.get_legend().remove()
    labels = [label.rsplit(" (", 1)[0] for label in labels]  # seeds: in the caption
    fig.legend(handles, labels, loc="lower center", ncol=2, frameon=False, fontsize=7.5)
    fig.tight_layout(rect=(0, 0.05 * ((len(labels) + 1) // 2) + 0.02, 1, 1))
    return fig


def figure_plot(store: RunStore, figure: int) -> tuple[Any, str]:
    """(the original's Figure ``figure`` from our runs beside the replica's, or None without
    runs of ours; its caption)."""
    curves, replica = figure_curves(store, figure), figure_curves(store, figure, REPLICA)
    caption = figure_caption(store, figure)
    if not curves:
        return None, caption
    return curves_plot(curves, SEED_FIGURES[figure].env, right=replica or None,
                       titles=("Corrected code (ours)", "The original's code (replica)")), caption


def many_seed_plot(store: RunStore, figure: int) -> tuple[Any, str]:
    """(the wider runs behind Figure ``figure``, e.g. 20 seeds, or None; its caption)."""
    runs = many_seed_runs(store, figure)
    env = SEED_FIGURES[figure].env
    if runs.empty:
        return None, f"Figure {figure} has no wider runs."
    seeds = " / ".join(str(int(n)) for n in sorted(set(runs["n_seeds"])))
    curves = {run_label(row): store.matrix(str(i)) for i, row in runs.iterrows()}
    caption = (f"Figure {figure}b: Figure {figure}'s configurations with {seeds} seeds (Figure "
               f"{figure}'s 5 seeds are the first five of these). {_band_text(env)}")
    return curves_plot(curves, env), caption


def scatter_plot(store: RunStore, number: int) -> tuple[Any, str]:
    """Figure ``number``: our regret and the replica's against the published, every table
    row named (T1.1 ...), 95% t intervals as bars, log axes, the line y = x."""
    import matplotlib.pyplot as plt

    from rlstudy.plots import palette, plot_scatter, scatter_limits

    rep = reproduction(store)
    if rep.empty:
        return None, f"Figure {number}: no table rows yet."
    rep = rep[np.isfinite(rep["published"].astype(float))]

    def frame(prefix: str) -> pd.DataFrame:
        ok = rep[f"{prefix}_ci"].map(lambda c: c is not None)
        r = rep[ok]
        return pd.DataFrame({"x": r["published"], "y": r[f"{prefix}_mean"],
                             "low": [c.low for c in r[f"{prefix}_ci"]],
                             "high": [c.high for c in r[f"{prefix}_ci"]], "name": r["name"]})

    panels = {"Corrected code (ours)": frame("ours")}
    if rep["replica_ci"].map(lambda c: c is not None).any():
        panels["The original's code (replica)"] = frame("replica")
    limits = scatter_limits(list(panels.values()))
    fig, axes = plt.subplots(1, len(panels), figsize=(7.5, 4.4 if len(panels) > 1 else 6.2),
                             squeeze=False)
    for k, (ax, (title, points), color) in enumerate(zip(axes[0], panels.items(),
                                                        palette(len(panels)))):
        plot_scatter({title: points}, ax=ax, xlabel="published regret (the original report)",
                     ylabel="regret: mean and 95% interval" if k == 0 else "", limits=limits,
                     colors=[color])
        ax.set_title(title, fontsize=9)
        ax.get_legend().remove()
    fig.tight_layout()
    caption = (f"Figure {number}: regret of every table row against the published value (log "
               f"axes), our corrected run" + (" (left) and the replica's (right)"
                                              if len(panels) > 1 else "")
               + ". Points on the dashed line y = x match the original; a bar that crosses it "
               "holds the published value; a triangle marks a bar cut at the axis.")
    return fig, caption


def claims_forest(claims: list[Claim], number: int, title: str = "") -> tuple[Any, str]:
    """Figure ``number``: every claim with a relative effect, its estimate and 95% interval,
    coloured by verdict; right of zero is the direction the original claims."""
    import matplotlib.pyplot as plt

    from rlstudy.plots import plot_forest

    shown = [c for c in claims if c.effect is not None and all(
        math.isfinite(x) for x in (c.effect.estimate, c.effect.low, c.effect.high))]
    if not shown:
        return None, f"Figure {number}: no claim has an effect to draw."
    clip = 1.5
    labels = [_short(c) for c in shown]
    fig, ax = plt.subplots(figsize=(7.5, 0.12 * sum(1 + lab.count("\n") for lab in labels)
                                    + 0.08 * len(labels) + 0.9))
    eff = [c.effect for c in shown if c.effect is not None]
    plot_forest(labels, [e.estimate for e in eff], [e.low for e in eff],
                [e.high for e in eff], [VERDICT_COLORS[c.verdict] for c in shown],
                ax=ax, limits=(-clip, clip), fontsize=7,
                xlabel="effect in the direction the original claims (fraction of the other "
                       "side's mean)")
    fig.tight_layout()
    caption = (f"Figure {number}: {title or 'the original claims'} that compare two groups: "
               f"the estimated effect (dot) and its 95% interval (bar), as a fraction of the "
               f"other group's mean (for a claim across rows: 1 − the ratio of geometric means), "
               f"cut at ±{clip:g} (a triangle marks a cut bar); coloured by the headline "
               f"verdict (after Holm): green confirmed, red refuted, blue equivalent, grey "
               f"inconclusive. Right of 0: as the original claims.")
    return fig, caption


def _short(c: Claim, width: int = 64) -> str:
    """'CartPole-v1: The baseline … (Figure 5, 20 seeds).': the claim's env first, wrapped
    at ``width`` characters onto at most two lines; a longer claim loses the end of its
    second line, never its closing parenthesis (which names the figure or table)."""
    env = c.section.rsplit(" on ", 1)[-1]
    lines = textwrap.wrap(f"{env}: {c.text}", width)
    if len(lines) <= 2:
        return "\n".join(lines)
    rest = " ".join(lines[1:])
    cut = rest.rfind(" (")
    tail = rest[cut:] if 0 < cut and len(rest) - cut < width // 2 else ""
    return lines[0] + "\n" + rest[: width - len(tail) - 1].rstrip() + "…" + tail
