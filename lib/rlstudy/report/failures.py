"""The seeds that never learn: the study's rule on a run (:func:`never_learned`) and in
words, each run's :class:`Failures` (how many seeds, its regret with and without them), per
table row and per wider figure run as facts derived once per store, and the table and note
that word them.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import pandas as pd

from rlstudy.metrics import NEVER_LEARNED_RISE, NEVER_LEARNED_WINDOW
from rlstudy.report.original import SEED_FIGURES
from rlstudy.report.store import RunStore, many_seed_runs, never_learned
from rlstudy.report.tables import reproduction, return_range, run_label
from rlstudy.report.text import fmt_bar, fmt_regret, fmt_share_of
from rlstudy.stats import Interval, exact_interval

__all__ = ["never_learned_rule", "Failures", "never_learned_regrets",
           "RowFailures", "WideFailures", "row_failures", "wide_failures", "failure_table",
           "all_learn_note"]


def never_learned_rule(envs: Iterable[str] = ("CartPole-v1", "Acrobot-v1")) -> str:
    """The rule of :func:`never_learned` in words, with each env's worst return."""
    worst = ", ".join(f"{fmt_bar(r[0])} on {e}" for e in envs if (r := return_range(e)))
    return (f"the mean return over any {NEVER_LEARNED_WINDOW} episodes in a row never rises "
            f"more than {NEVER_LEARNED_RISE:.0%} of the way from the worst return"
            + (f" ({worst})" if worst else "") + " to the best")


@dataclass(frozen=True)
class Failures:
    """One run's seeds that never learn (:func:`never_learned`) and its mean regret with
    and without them (nan when every seed fails)."""

    dead: int
    seeds: int
    regret_all: float
    regret_alive: float

    @property
    def rate(self) -> Interval:
        """The fraction of seeds that never learn, with its exact 95% interval."""
        return exact_interval(self.dead, self.seeds)

    def text(self) -> tuple[str, str]:
        """('1 of 5 (1–72%)', '128.6k / 98.2k'): the seeds that never learn with the exact
        interval of their fraction, and the mean regret with all seeds / without them."""
        ci = self.rate
        return (fmt_share_of(self.dead, self.seeds, ci),
                f"{fmt_regret(self.regret_all)} / {fmt_regret(self.regret_alive)}")


def never_learned_regrets(store: RunStore, run_id: str | None) -> Failures | None:
    """The :class:`Failures` of one run, None for a run that is not there."""
    if run_id is None or run_id not in store.returns:
        return None
    dead = never_learned(store, run_id)
    regrets = store.seed_regrets(run_id)
    alive = regrets[~dead]
    return Failures(int(dead.sum()), int(dead.size), float(regrets.mean()),
                    float(alive.mean()) if alive.size else math.nan)


@dataclass(frozen=True)
class RowFailures:
    """One table row of :func:`~rlstudy.report.tables.reproduction` (name, configuration,
    seeds, published regret) with our run's and the replica's :class:`Failures` (None: the
    run is not there)."""

    name: str
    configuration: str
    seeds: int
    published: float
    ours: Failures | None
    replica: Failures | None

    @property
    def any_dead(self) -> bool:
        """Whether our run or the replica's has a seed that never learns."""
        return any(f is not None and f.dead for f in (self.ours, self.replica))


@dataclass(frozen=True)
class WideFailures:
    """One wider figure run (:func:`~rlstudy.report.store.many_seed_runs`): its figure,
    variant, label in the tables' words (:func:`~rlstudy.report.tables.run_label`) and
    :class:`Failures`."""

    figure: int
    variant: str
    label: str
    failures: Failures


def row_failures(store: RunStore) -> tuple[RowFailures, ...]:
    """Per table row of :func:`~rlstudy.report.tables.reproduction`, its
    :class:`RowFailures`. Computed once per store."""
    return store.derived("row_failures", lambda s: tuple(
        RowFailures(str(r["name"]), str(r["configuration"]), int(r["seeds"]),
                    float(r["published"]), never_learned_regrets(s, r["run_id"]),
                    never_learned_regrets(s, r["replica_run_id"]))
        for _, r in reproduction(s).iterrows()))


def wide_failures(store: RunStore) -> tuple[WideFailures, ...]:
    """Per wider figure run (:func:`~rlstudy.report.store.many_seed_runs`) that ``store``
    holds, its :class:`WideFailures`, by figure. Computed once per store."""
    def derive(store: RunStore) -> tuple[WideFailures, ...]:
        out = []
        for fig in SEED_FIGURES:
            for run_id, r in many_seed_runs(store, fig).iterrows():
                f = never_learned_regrets(store, str(run_id))
                if f is not None:
                    out.append(WideFailures(fig, str(r["variant"]), run_label(r), f))
        return tuple(out)

    return store.derived("wide_failures", derive)


def failure_table(store: RunStore) -> pd.DataFrame:
    """Per table row (ours or the replica's) and per wider figure run with a seed that never
    learns (:func:`never_learned`): how many seeds, and the mean regret with / without them,
    for our run and the replica's, beside the published regret. [rows, 6]"""
    rows = [(r.name, r.configuration, r.ours, r.replica, fmt_regret(r.published))
            for r in row_failures(store) if r.any_dead]
    rows += [(f"Figure {w.figure} ({w.failures.seeds} seeds)", w.label, w.failures, None, "–")
             for w in wide_failures(store) if w.failures.dead]
    def text(f: Failures | None) -> tuple[str, str]:
        return f.text() if f else ("–", "– / –")

    return pd.DataFrame(
        [{"Row": name, "Configuration": conf,
          "Seeds that never learn: ours / replica": f"{text(o)[0]} / {text(q)[0]}",
          "Ours: all seeds / without them": text(o)[1],
          "Replica: all seeds / without them": text(q)[1],
          "Published": pub} for name, conf, o, q, pub in rows],
        columns=["Row", "Configuration", "Seeds that never learn: ours / replica",
                 "Ours: all seeds / without them", "Replica: all seeds / without them",
                 "Published"])


def all_learn_note(store: RunStore) -> str:
    """'Every other table row (21 of 27) learns on all its seeds, ours and the replica's; with
    no failure in 5 seeds the fail rate may still be up to 52% (exact 95% interval).'
    ('' without such rows)."""
    rows = row_failures(store)
    clean = [r.seeds for r in rows if not r.any_dead]
    if not clean:
        return ""
    fewest = min(clean)
    return (f"{'Every other' if len(clean) < len(rows) else 'Every'} table row ({len(clean)} of "
            f"{len(rows)}) learns on all its seeds, ours and the replica's; with no failure in "
            f"{fewest} seeds the fail rate may still be up to "
            f"{100 * exact_interval(0, fewest).high:.0f}% (exact 95% interval).")
