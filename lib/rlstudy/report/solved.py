"""Is each figure's run solved? Per figure run, one :class:`Solved` fact derived once per
store (the last-100 training and greedy-evaluation means with their clipped t intervals,
and the analysis plan's verdict against the original's bar and gymnasium's), and the
table that words them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from rlstudy.envfacts import solved_threshold
from rlstudy.metrics import evaluation_means
from rlstudy.report import plan
from rlstudy.report.original import SEED_FIGURES, SEED_SOLVED
from rlstudy.report.plan import Outcome
from rlstudy.report.store import RunStore, figure_runs, never_learned
from rlstudy.report.tables import return_range, run_label
from rlstudy.report.text import fmt_bar, fmt_return, interval_text
from rlstudy.stats import Interval, t_interval

__all__ = ["Bar", "Solved", "solved_runs", "greedy_means", "solved_table"]

LAST = 100  # training episodes of "final performance" against a bar


@dataclass(frozen=True)
class Bar:
    """One solved bar of a run: whose ('original' or 'gymnasium'), its value (None: no bar
    known for the env), and the plan's :func:`~rlstudy.report.plan.above` outcome on the
    per-seed last-100 training means and on the greedy-evaluation means (None: no bar, or
    no evaluation)."""

    who: str
    value: float | None
    train: Outcome | None
    greedy: Outcome | None


@dataclass(frozen=True)
class Solved:
    """One figure's run against the solved bars: its figure, label in the tables' words,
    seeds, whether a seed never learns (the verdicts are then a mixture's), the mean over
    seeds of its last 100 training returns and of its greedy-evaluation returns (95% t
    intervals cut at the possible returns; greedy None without an evaluation), and its
    :class:`Bar` per bar, the original's first."""

    figure: int
    label: str
    seeds: int
    mixture: bool
    train: Interval
    greedy: Interval | None
    bars: tuple[Bar, ...]


def greedy_means(store: RunStore, run_id: str) -> np.ndarray | None:
    """Per seed, a run's mean greedy-evaluation return [S]; None without an evaluation."""
    ev = store.evaluation.get(run_id)
    return evaluation_means(ev).to_numpy() if ev is not None and not ev.empty else None


def _solved(store: RunStore, figure: int, run_id: str, r: pd.Series) -> Solved:
    env = str(r["env"])
    limits = return_range(env)
    last = store.matrix(run_id)[:, -LAST:].mean(axis=1)
    greedy = greedy_means(store, run_id)
    mixture = bool(never_learned(store, run_id).any())

    def outcome(values: np.ndarray | None, bar: float | None) -> Outcome | None:
        if values is None or bar is None:
            return None
        return plan.above(values, bar, mixture, limits).outcome

    bars = tuple(Bar(who, bar, outcome(last, bar), outcome(greedy, bar))
                 for who, bar in (("original", SEED_SOLVED[env]),
                                  ("gymnasium", solved_threshold(env))))
    return Solved(figure, run_label(r), int(r["n_seeds"]), mixture,
                  t_interval(last).clipped(limits),
                  t_interval(greedy).clipped(limits) if greedy is not None else None, bars)


def solved_runs(store: RunStore) -> tuple[Solved, ...]:
    """Per figure (in order) and per run drawn in it, its :class:`Solved`. Computed once per
    store."""
    return store.derived("solved_runs", lambda s: tuple(
        _solved(s, f, str(run_id), r) for f in SEED_FIGURES
        for run_id, r in figure_runs(s, f).iterrows()))


#: A bar's outcome in the table's words (None: no bar known, or no evaluation).
_WORDS = {"confirmed": "yes", "refuted": "no", "equivalent": "inconclusive",
          "inconclusive": "inconclusive", None: "–"}


def solved_table(store: RunStore) -> pd.DataFrame:
    """Is each figure's run solved? The mean over seeds of the last 100 training returns and
    of the greedy evaluation returns (95% t intervals), against the original's bar and
    gymnasium's, side by side: yes (the interval is above the bar), no (below),
    inconclusive (it straddles the bar). Intervals are clipped to the possible returns."""
    rows = []
    for s in solved_runs(store):
        row = {"Figure": s.figure, "Run": s.label, "Seeds": s.seeds,
               "Training, last 100": interval_text(s.train, fmt_return),
               "Greedy evaluation": interval_text(s.greedy, fmt_return)}
        for b in s.bars:
            row[f"{b.who.capitalize()}'s bar"] = (
                f"{fmt_bar(b.value)}: {_WORDS[b.train]} / {_WORDS[b.greedy]}")
        rows.append(row)
    return pd.DataFrame(rows, columns=["Figure", "Run", "Seeds", "Training, last 100",
                                       "Greedy evaluation", "Original's bar", "Gymnasium's bar"])
