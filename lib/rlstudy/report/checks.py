"""The original report's inferences (its sections 1.3 and 2.3) wired to the runs: which
check of :mod:`rlstudy.report.claims` reads which table rows and figure runs, of the study or
of a variant (the replica of the original's code), section by section in the original's order.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from typing import Any, Literal

import numpy as np
import pandas as pd

from rlstudy.metrics import evaluation_means
from rlstudy.report.claims import (Claim, about, best_row_relation, converged_at,
                                   first_reaching, lower_spread, lower_values, missing_claim,
                                   pairs_claim, short_rows_best, similar_spread,
                                   smoother_with_more_seeds, sooner, solved, wall_time, with_holm)
from rlstudy.report.original import SECTIONS, SEED_SOLVED
from rlstudy.report.store import RunStore, figure_pair, many_seed_runs, table_runs
from rlstudy.report.tables import return_range, table_rows
from rlstudy.report.text import fmt_bar, fmt_episodes, fmt_lr, fmt_regret, fmt_return
from rlstudy.report.verdicts import compare_means

__all__ = ["check_claims"]


def _num(x: Any) -> float:
    """A number from a table cell, nan for None."""
    return float(x) if x is not None and x == x else math.nan


def _time(row: pd.Series) -> float:
    """Training seconds per env step of one seed: longer episodes do not look slower."""
    return _num(row["time_per_step_s"])


def _row_name(table: int, row: int) -> str:
    return f"T{table}.{row}"


class _Wiring:
    """Builds one section's claims from a store (the study or one variant's runs)."""

    def __init__(self, store: RunStore, series: str | None, section: str, algo: str, env: str,
                 tables: tuple[int, ...], figures: tuple[int, ...]) -> None:
        self.store, self.series, self.section = store, series, section
        self.algo, self.env, self.tables, self.figures = algo, env, tables, figures
        self.fig = figures[0]
        self.pair = figure_pair(store, self.fig, series)
        self.rows = pd.concat([table_rows(store, t, series) for t in tables])
        self.threshold = SEED_SOLVED[env]
        self.out: list[Claim] = []

    def add(self, text: str, build: Callable[[], Claim], needs: bool, missing: str) -> None:
        """Append the claim ``build`` makes, or an inconclusive one when ``needs`` fails."""
        claim = build() if needs else missing_claim(self.section, text, missing)
        self.out.append(claim)

    def with_common(self, rows: pd.DataFrame) -> pd.DataFrame:
        """``rows`` with common_regrets [S] and common_regret: each run's regret over the
        first E episodes, E the shortest row of its table (a fair comparison of lengths)."""
        if rows.empty:
            return rows
        rows = rows.copy()
        shortest = rows.groupby("table")["episodes_run"].transform("min").astype(int)
        rows["common_regrets"] = [self.store.seed_regrets(r, int(e))
                                  for r, e in zip(rows["run_id"], shortest)]
        rows["common_regret"] = [float(np.mean(v)) for v in rows["common_regrets"]]
        rows["episodes"] = rows["episodes_run"].astype(int)
        return rows

    def m(self, k: int) -> np.ndarray:
        assert self.pair is not None
        return self.store.matrix(self.pair[k].name)

    def r(self, k: int, episodes: int | None = None) -> np.ndarray:
        assert self.pair is not None
        return self.store.seed_regrets(self.pair[k].name, episodes)

    def common(self) -> int:
        assert self.pair is not None
        return int(min(p["episodes_run"] for p in self.pair))

    def published_pair(self) -> str:
        """'T1.1 160.2k vs T2.1 167.4k': the original's regrets of the figure's two rows."""
        if self.pair is None:
            return "–"
        p = [(int(x["table"]), int(x["row"]), x["published_regret"]) for x in self.pair
             if x["table"] == x["table"] and x["table"] is not None]
        if len(p) < 2 or not all(v == v and v is not None for *_, v in p):
            return "–"
        return " vs ".join(f"{_row_name(t, r)} {fmt_regret(v)}" for t, r, v in p)


def _dqn_claims(w: _Wiring) -> None:
    s, fig, (t_a, t_b) = w.section, w.fig, w.tables
    la, lb = "type 1", "type 2"
    miss = f"Figure {fig} lacks one of its two runs"
    pairs = []
    for t, g in w.rows.groupby("table", sort=True):
        for _, sr in g[g["policy"] == "softmax"].iterrows():
            for _, er in g[g["policy"] == "epsilon_greedy"].iterrows():
                pairs.append((f"T{int(t)}", compare_means(sr["seed_regrets"], er["seed_regrets"])))
    pub = w.rows.assign(p=w.rows["published_regret"].map(_num)) if not w.rows.empty else w.rows
    won = sum(int(sr.p < er.p) for t, g in pub.groupby("table")
              for _, sr in g[g["policy"] == "softmax"].iterrows()
              for _, er in g[g["policy"] == "epsilon_greedy"].iterrows())
    text = f"In general softmax has lower regret than epsilon-greedy (Tables {t_a}, {t_b})."
    w.add(text, lambda: pairs_claim(s, text, pairs, "softmax", "epsilon-greedy",
                                    f"softmax lower in {won}/{len(pairs)} pairs"),
          bool(pairs), f"Tables {t_a} and {t_b} have no softmax/epsilon-greedy pairs")
    text = f"Both types vary about equally across seeds (Figure {fig})."
    w.add(text, lambda: similar_spread(s, text, w.r(0), w.r(1), la, lb,
                                       f"said of Figure {fig}"), w.pair is not None, miss)
    if w.env == "CartPole-v1":
        text = f"Type 1 converges sooner than type 2 (Figure {fig})."
        w.add(text, lambda: sooner(s, text, w.m(0), w.m(1), la, lb, w.threshold, 100,
                                   f"said of Figure {fig}"), w.pair is not None, miss)
        text = "Both types converge to an episodic return of about 250 (Figure 2)."
        w.add(text, lambda: about(s, text, {la: w.m(0)[:, -100:].mean(axis=1),
                                            lb: w.m(1)[:, -100:].mean(axis=1)}, 250.0,
                                  "return over the last 100 episodes", fmt_return,
                                  "about 250, read from Figure 2", return_range(w.env)),
              w.pair is not None, miss)
        text = (f"Both types solve CartPole-v1: a last-100 mean return above "
                f"{fmt_bar(w.threshold)} (Figure {fig}).")
        w.add(text, lambda: solved(s, text, {la: w.m(0), lb: w.m(1)}, w.threshold,
                                   evaluation=_evaluations(w), original="solved, from Figure 2",
                                   limits=return_range(w.env)),
              w.pair is not None, miss)
    else:
        text = "Both types converge after about 600 episodes (Figure 3)."
        w.add(text, lambda: about(s, text, {la: converged_at(w.m(0), 500.0),
                                            lb: converged_at(w.m(1), 500.0)}, 600.0,
                                  "episode where the 100-episode mean reaches its final level "
                                  "(within 25)", fmt_episodes,
                                  "about 600 episodes, read from Figure 3"),
              w.pair is not None, miss)
    text = f"Type 1 has lower regret than type 2 (Figure {fig}'s rows)."
    w.add(text, lambda: lower_values(s, text, w.r(0, w.common()), w.r(1, w.common()), la, lb,
                                     original=w.published_pair()), w.pair is not None, miss)
    ra = table_runs(w.store, t_a, w.series).set_index("row")
    rb = table_runs(w.store, t_b, w.series).set_index("row")
    common = sorted(set(ra.index) & set(rb.index))
    rowpairs = [(f"row {int(r)}", compare_means(w.store.seed_regrets(ra.loc[r, "run_id"]),
                                                w.store.seed_regrets(rb.loc[r, "run_id"])))
                for r in common]
    won = sum(int(_num(ra.loc[r, "published_regret"]) < _num(rb.loc[r, "published_regret"]))
              for r in common)
    text = f"Type 1 has lower regret than type 2 row for row (Tables {t_a}, {t_b})."
    w.add(text, lambda: pairs_claim(s, text, rowpairs, la, lb,
                                    f"type 1 lower in {won}/{len(common)} rows"),
          bool(common), f"Tables {t_a} and {t_b} share no rows")
    text = "Both types take about the same wall time."
    w.add(text, lambda: wall_time(s, text, _time(w.pair[0]), _time(w.pair[1]), la, lb,
                                  "similar", "about 20 min each" if w.env == "CartPole-v1"
                                  else "30–40 min each"), w.pair is not None, miss)
    if w.env == "Acrobot-v1":
        many = figure_pair(w.store, 4, w.series)
        text = "Averaging over more seeds gives a smoother learning curve (Figure 4 vs 3)."
        w.add(text, lambda: smoother_with_more_seeds(
            s, text, {la: w.m(0), lb: w.m(1)},
            {la: w.store.matrix(many[0].name), lb: w.store.matrix(many[1].name)},
            "Figure 4 slightly smoother"), w.pair is not None and many is not None,
            "Figure 3 or 4 lacks a run")


def _evaluations(w: _Wiring) -> dict[str, np.ndarray] | None:
    """label -> per-seed greedy evaluation means of the figure's two runs (if evaluated)."""
    if w.pair is None:
        return None
    labels = ("type 1", "type 2") if w.algo == "dqn" else ("without baseline", "with baseline")
    out = {}
    for label, row in zip(labels, w.pair):
        ev = w.store.evaluation.get(row.name)
        if ev is not None and not ev.empty:
            out[label] = evaluation_means(ev).to_numpy()
    return out or None


def _reinforce_claims(w: _Wiring, matched: tuple[str, str] | None) -> None:
    s, fig, (t_a, t_b) = w.section, w.fig, w.tables
    la, lb = "without baseline", "with baseline"
    miss = f"Figure {fig} lacks one of its two runs"
    text = (f"The 32-neuron rows, run for fewer episodes, have the lowest regret per episode "
            f"(Tables {t_a}, {t_b}).")
    w.add(text, lambda: short_rows_best(s, text, w.with_common(w.rows),
                                        "the 500-episode rows converge fast"),
          not w.rows.empty, "no table rows")
    relation: Literal["lower", "equal"] = "lower" if w.env == "CartPole-v1" else "equal"
    rb = w.with_common(table_rows(w.store, t_b, w.series))
    best_pub = rb.loc[rb["published_regret"].idxmin()] if not rb.empty else None
    text = (f"The lowest-regret with-baseline row has a critic learning rate "
            f"{'lower than' if relation == 'lower' else 'equal to'} the policy's (Table {t_b}).")
    w.add(text, lambda: best_row_relation(
        s, text, rb, relation,
        f"row {int(best_pub['row'])}: critic {fmt_lr(best_pub['critic_learning_rate'])}, policy "
        f"{fmt_lr(best_pub['learning_rate'])}" if best_pub is not None else "–"),
        not rb.empty, f"Table {t_b} has no runs")
    text = f"The baseline lowers the variance across seeds (Figure {fig})."
    w.add(text, lambda: lower_spread(s, text, w.r(1), w.r(0), lb, la, f"said of Figure {fig}"),
          w.pair is not None, miss)
    text = f"The baseline variant converges faster (Figure {fig})."
    w.add(text, lambda: sooner(s, text, w.m(1), w.m(0), lb, la, w.threshold, 100,
                               f"said of Figure {fig}"), w.pair is not None, miss)
    if w.env == "Acrobot-v1":
        for k, label, target in ((1, lb, 200.0), (0, la, 400.0)):
            text = (f"{label.capitalize()} reaches a return of −100 by about episode "
                    f"{target:.0f} (Figure 6).")
            w.add(text, lambda k=k, label=label, target=target, text=text: about(
                s, text, {label: first_reaching(w.m(k), -100.0, 20)}, target,
                "first episode with a 20-episode mean ≥ −100", fmt_episodes,
                f"about episode {target:.0f}, read from Figure 6"), w.pair is not None, miss)
    text = f"The baseline variant has lower regret (Figure {fig}'s rows)."
    w.add(text, lambda: lower_values(s, text, w.r(1, w.common()), w.r(0, w.common()), lb, la,
                                     original=w.published_pair()), w.pair is not None, miss)
    if matched is not None:
        with_b, without = matched
        text = (f"The baseline variant has lower regret, at the same policy step size "
                f"(Figure {fig}'s setting, ablation).")
        e = int(min(w.store.runs.loc[with_b, "episodes_run"],
                    w.store.runs.loc[without, "episodes_run"]))
        w.add(text, lambda: lower_values(s, text, w.store.seed_regrets(with_b, e),
                                         w.store.seed_regrets(without, e), lb, la,
                                         original="not run in the original"), True, "")
    many = many_seed_runs(w.store, fig, w.series)
    m0, m1 = many[many["variant_key"] == 0], many[many["variant_key"] == 1]
    if not m0.empty and not m1.empty:
        a, b = m1.index[0], m0.index[0]
        n = int(many["n_seeds"].min())
        text = f"The baseline lowers the variance across seeds (Figure {fig}, {n} seeds)."
        w.add(text, lambda: lower_spread(s, text, w.store.seed_regrets(a),
                                         w.store.seed_regrets(b), lb, la,
                                         f"said of Figure {fig}"), True, "")
        text = f"The baseline variant has lower regret (Figure {fig}, {n} seeds)."
        w.add(text, lambda: lower_values(s, text, w.store.seed_regrets(a),
                                         w.store.seed_regrets(b), lb, la,
                                         original=w.published_pair()), True, "")
    text = (f"Both variants solve {w.env}: a last-100 mean return above {fmt_bar(w.threshold)} "
            f"(Figure {fig}).")
    w.add(text, lambda: solved(s, text, {la: w.m(0), lb: w.m(1)}, w.threshold,
                               evaluation=_evaluations(w), original=f"solved, from Figure {fig}",
                               limits=return_range(w.env)),
          w.pair is not None, miss)
    text = "The baseline variant takes longer to train (it also trains a critic)."
    w.add(text, lambda: wall_time(s, text, _time(w.pair[1]), _time(w.pair[0]), lb, la, "longer",
                                  "2.6 vs 1.2 min" if w.env == "CartPole-v1" else "1.2 vs 1 min"),
          w.pair is not None, miss)


def check_claims(store: RunStore, series: str | None = None,
                 matched: Mapping[str, tuple[str, str]] | None = None) -> list[Claim]:
    """Every inference of the original report, checked on the study's runs (``series``
    None) or on a variant's (e.g. 'replica'), with Holm's adjustment over the list.
    ``matched``: env -> (with-baseline run, without-baseline run) at the same policy step
    size (the ablation), for the baseline claim at a matched step size."""
    out: list[Claim] = []
    for title, algo, env, tables, figures in SECTIONS:
        w = _Wiring(store, series, title, algo, env, tables, figures)
        if algo == "dqn":
            _dqn_claims(w)
        else:
            pair = (matched or {}).get(env)
            ok = pair is not None and all(r in store.runs.index for r in pair)
            _reinforce_claims(w, pair if ok else None)
        out += w.out
    return with_holm(out)


