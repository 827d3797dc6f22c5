"""The original report's inferences (its sections 1.3 and 2.3), checked on our runs.

Every check takes plain numbers (per-seed regrets, return matrices shaped [seeds,
episodes], small tables of rows) and returns a :class:`Claim`: the original's statement,
what the original's own tables say, our estimate with its 95% interval, the verdict by the
report's one rule (:mod:`rlstudy.report.verdicts`: confirmed / refuted / inconclusive) and
one short sentence, all generated from the numbers. :func:`check_claims` wires each claim to
the runs of the study, or of a variant (the replica of the original's code).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any, Literal

import numpy as np
import pandas as pd

from rlstudy.metrics import evaluation_means, first_solved_episode
from rlstudy.report.original import SECTIONS, SEED_SOLVED
from rlstudy.report.store import RunStore, figure_pair, many_seed_runs, table_runs
from rlstudy.report.tables import table_rows
from rlstudy.report.text import (fmt_episodes, fmt_lr, fmt_p, fmt_prob, fmt_regret, fmt_return,
                                 interval_text)
from rlstudy.report.verdicts import (Comparison, Verdict, at_least, combine,
                                     compare_means, directional, within)
from rlstudy.stats import Interval, f_test_p, holm, t_interval, variance_ratio_interval

__all__ = ["SIMILAR_RATIO", "ABOUT", "Claim", "missing_claim", "lower_values",
           "similar_spread", "lower_spread", "sooner", "about", "solved", "pairs_claim",
           "best_row_relation", "short_rows_best", "roughness", "smoother_with_more_seeds",
           "wall_time", "first_reaching", "converged_at", "check_claims", "with_holm", "claims_table",
           "MATRIX_DRAWS"]

SIMILAR_RATIO = 1.5  # "about the same": a ratio within [1/1.5, 1.5]
ABOUT = 0.25  # "about x": within ±25% of x
MATRIX_DRAWS = 1000  # random seed subsets for the smoothness claim
Fmt = Callable[[float], str]


@dataclass
class Claim:
    """One inference of the original report, checked against our data."""

    section: str  # e.g. "Dueling DQN on CartPole-v1"
    text: str  # the original's statement, paraphrased
    verdict: Verdict
    sentence: str  # one short finding, generated from the numbers
    estimate: str = "–"  # our estimate with its 95% interval, in the claim's unit
    original: str = "–"  # what the original's own tables or figures say
    p_value: float = math.nan  # the test behind the verdict, where there is one
    poi: float = math.nan  # P(improvement): a random seed of the claimed side beats one of the other
    effect: Interval | None = None  # relative effect in the claimed direction (forest plot)
    holm: Verdict | None = None  # the verdict after Holm's adjustment over the report's claims
    numbers: dict[str, Any] = field(default_factory=dict)


def missing_claim(section: str, text: str, what: str, original: str = "–") -> Claim:
    """A claim that cannot be checked because runs are missing: inconclusive."""
    return Claim(section, text, "inconclusive", f"Cannot be checked: {what}.",
                 original=original, numbers={"missing": what})


def lower_values(section: str, text: str, a: Sequence[float], b: Sequence[float],
                 label_a: str, label_b: str, what: str = "regret", fmt: Fmt = fmt_regret,
                 original: str = "–") -> Claim:
    """Claim 'a has lower ``what`` than b', from per-seed values a[S_a], b[S_b]."""
    c = compare_means(a, b)
    sentence = (f"{label_a} {fmt(c.mean_a)} vs {label_b} {fmt(c.mean_b)} mean {what} "
                f"({c.seeds} seeds): {_said(c.verdict, f'{label_a} lower', f'{label_b} lower')}.")
    return Claim(section, text, c.verdict, sentence,
                 f"{interval_text(c.diff, fmt)} ({label_a} − {label_b})", original, c.p_value,
                 c.poi, c.relative, numbers=_numbers(c))


def _said(verdict: Verdict, yes: str, no: str) -> str:
    return {"confirmed": yes, "refuted": no, "inconclusive": "the interval includes zero"}[verdict]


def _numbers(c: Comparison) -> dict[str, Any]:
    return {"mean a": c.mean_a, "mean b": c.mean_b, "std a": c.std_a, "std b": c.std_b,
            "difference": c.diff.estimate, "low": c.diff.low, "high": c.diff.high,
            "P(improvement)": c.poi, "p": c.p_value}


def similar_spread(section: str, text: str, a: Sequence[float], b: Sequence[float],
                   label_a: str, label_b: str, original: str = "–") -> Claim:
    """Claim 'a and b vary about equally across seeds': std(a) / std(b) of per-seed values
    (regrets) within [1/1.5, 1.5], decided on the ratio's F interval."""
    x, y = np.asarray(a, np.float64), np.asarray(b, np.float64)
    ci = variance_ratio_interval(x, y)
    if not math.isfinite(ci.estimate):
        return missing_claim(section, text, "a spread needs at least 2 seeds a side", original)
    verdict = within(ci, 1 / SIMILAR_RATIO, SIMILAR_RATIO)
    sentence = (f"std of the per-seed regret {label_a} / {label_b} = {ci.estimate:.2f}; "
                f"'about the same' is {1 / SIMILAR_RATIO:.2f}–{SIMILAR_RATIO:.2f}.")
    return Claim(section, text, verdict, sentence, f"{interval_text(ci, _ratio)} (ratio)",
                 original, numbers={"ratio": ci.estimate, "low": ci.low, "high": ci.high})


def _ratio(x: float) -> str:
    return f"{x:.2f}"


def lower_spread(section: str, text: str, a: Sequence[float], b: Sequence[float],
                 label_a: str, label_b: str, original: str = "–") -> Claim:
    """Claim 'a varies less across seeds than b': std(a) / std(b) of per-seed regrets below
    1, decided on the F interval. The forest plot's effect is 1 - ratio."""
    x, y = np.asarray(a, np.float64), np.asarray(b, np.float64)
    ci = variance_ratio_interval(x, y)
    if not math.isfinite(ci.estimate):
        return missing_claim(section, text, "a spread needs at least 2 seeds a side", original)
    verdict = directional(ci, "below", 1.0)
    sentence = (f"std of the per-seed regret: {label_a} {fmt_regret(x.std(ddof=1))}, {label_b} "
                f"{fmt_regret(y.std(ddof=1))} ({x.size} vs {y.size} seeds).")
    effect = Interval(1 - ci.estimate, 1 - ci.high, 1 - ci.low)
    return Claim(section, text, verdict, sentence, f"{interval_text(ci, _ratio)} (ratio)",
                 original, f_test_p(x, y), effect=effect,
                 numbers={"ratio": ci.estimate, "low": ci.low, "high": ci.high})


def first_reaching(matrix: np.ndarray, threshold: float, window: int) -> np.ndarray:
    """Per seed, the first episode whose trailing ``window``-episode mean return reaches
    ``threshold``; a seed that never does counts as the run's length. [S, E] -> [S]."""
    m = np.asarray(matrix, np.float64)
    first = first_solved_episode(m, threshold, window).astype(np.float64)
    first[first < 0] = m.shape[1]
    return first


def converged_at(matrix: np.ndarray, span: float, window: int = 100) -> np.ndarray:
    """Per seed, the first episode whose trailing ``window``-episode mean return comes within
    5% of the return's ``span`` (max - min possible) of that seed's final level (its last
    ``window`` episodes' mean): where its curve levels off. [S, E] -> [S]."""
    m = np.asarray(matrix, np.float64)
    w = min(window, m.shape[1])
    out = np.empty(m.shape[0])
    for k, row in enumerate(m):
        final = row[-w:].mean()
        out[k] = first_reaching(row[None], final - 0.05 * span, w)[0]
    return out


def sooner(section: str, text: str, mat_a: np.ndarray, mat_b: np.ndarray, label_a: str,
           label_b: str, threshold: float, window: int, original: str = "–") -> Claim:
    """Claim 'a converges sooner than b': the first episode at which the trailing
    ``window``-episode mean return reaches ``threshold`` (a seed that never does counts as
    the run's length), compared as a difference of means. mat_*: [S, E]."""
    ea, eb = first_reaching(mat_a, threshold, window), first_reaching(mat_b, threshold, window)
    never = (ea >= np.asarray(mat_a).shape[1]).all() and (eb >= np.asarray(mat_b).shape[1]).all()
    if never:
        return missing_claim(section, text, f"no seed reaches a trailing {window}-episode mean "
                                            f"of {threshold:g}", original)
    claim = lower_values(section, text, ea, eb, label_a, label_b,
                         f"first episode with a {window}-episode mean ≥ {threshold:g}",
                         fmt_episodes, original)
    na = int((ea >= np.asarray(mat_a).shape[1]).sum())
    nb = int((eb >= np.asarray(mat_b).shape[1]).sum())
    if na or nb:
        claim.sentence += (f" Seeds that never reach it (counted at the run's length): "
                           f"{label_a} {na} of {ea.size}, {label_b} {nb} of {eb.size}.")
    return claim


def about(section: str, text: str, values: Mapping[str, Sequence[float]], target: float,
          what: str, fmt: Fmt, original: str = "–") -> Claim:
    """Claim 'each group's mean is about ``target``' (within ±25%), on t intervals of the
    per-seed values of each group (label -> [S])."""
    lo, hi = sorted((target * (1 - ABOUT), target * (1 + ABOUT)))
    verdicts, parts, estimates = [], [], []
    for label, v in values.items():
        ci = t_interval(v)
        verdicts.append(within(ci, lo, hi))
        parts.append(f"{label} {fmt(ci.estimate)}")
        estimates.append(f"{label} {interval_text(ci, fmt)}")
    verdict = combine(verdicts, "all")
    sentence = f"Mean {what}: {', '.join(parts)}; 'about {fmt(target)}' is {fmt(lo)}–{fmt(hi)}."
    return Claim(section, text, verdict, sentence, "; ".join(estimates), original)


def solved(section: str, text: str, matrices: Mapping[str, np.ndarray], threshold: float,
           window: int = 100, evaluation: Mapping[str, np.ndarray] | None = None,
           original: str = "–") -> Claim:
    """Claim 'every variant solves the env': each seed's mean return over the last ``window``
    training episodes, t interval of their mean, at least ``threshold``. ``evaluation``
    (label -> per-seed greedy evaluation means) is decided the same way and reported beside."""
    verdicts, parts, estimates = [], [], []
    for label, m in matrices.items():
        m = np.asarray(m, np.float64)
        w = min(window, m.shape[1])
        ci = t_interval(m[:, -w:].mean(axis=1))
        verdicts.append(at_least(ci, threshold))
        estimates.append(f"{label} {interval_text(ci, fmt_return)}")
        part = f"{label} {fmt_return(ci.estimate)}"
        if evaluation is not None and label in evaluation:
            ev = t_interval(evaluation[label])
            part += f" (greedy evaluation {fmt_return(ev.estimate)}: {at_least(ev, threshold)})"
        parts.append(part)
    verdict = combine(verdicts, "all")
    sentence = (f"Last-{window} training mean: {'; '.join(parts)}; the bar is {threshold:g}.")
    return Claim(section, text, verdict, sentence, "; ".join(estimates), original)


def pairs_claim(section: str, text: str, pairs: Sequence[tuple[str, Comparison]],
                label_a: str, label_b: str, original: str = "–") -> Claim:
    """Claim 'a has lower regret than b in general': each pair (name, a-vs-b comparison)
    decided on its own; the claim by the majority of pairs (more than half confirmed, or
    more than half refuted; otherwise inconclusive)."""
    if not pairs:
        return missing_claim(section, text, "no pairs of rows to compare", original)
    verdicts = [c.verdict for _, c in pairs]
    verdict = combine(verdicts, "majority")
    lower = sum(c.diff.estimate < 0 for _, c in pairs)
    n_yes, n_no = verdicts.count("confirmed"), verdicts.count("refuted")
    sentence = (f"{label_a} lower in {lower} of {len(pairs)} pairs by the point estimate; "
                f"{n_yes} confirmed, {n_no} refuted, {len(pairs) - n_yes - n_no} inconclusive.")
    return Claim(section, text, verdict, sentence,
                 f"{label_a} lower in {lower}/{len(pairs)} pairs ({n_yes} confirmed, {n_no} "
                 f"refuted)", original, numbers={"lower": lower, "pairs": len(pairs),
                                                 "confirmed": n_yes, "refuted": n_no})


def best_row_relation(section: str, text: str, rows: pd.DataFrame,
                      relation: Literal["lower", "equal"], original: str = "–") -> Claim:
    """Claim about the regret-optimal row: its critic learning rate is 'lower' than / 'equal'
    to its policy learning rate. ``rows``: row, learning_rate, critic_learning_rate,
    regret_mean, seed_regrets (and, to compare rows of different lengths fairly,
    common_regret / common_regrets: regret over the rows' common episodes, used instead).
    The best row is taken by mean regret; the verdict needs its lead over the runner-up
    decided too (confirmed or refuted by the relation of that best row; inconclusive while
    the lead's interval includes 0)."""
    if rows.empty:
        return missing_claim(section, text, "no rows", original)
    ranked = rows.sort_values("common_regret" if "common_regret" in rows else "regret_mean")
    best = ranked.iloc[0]
    score = "common_regrets" if "common_regrets" in rows else "seed_regrets"
    lr, clr = float(best["learning_rate"]), float(best["critic_learning_rate"])
    holds = clr < lr if relation == "lower" else math.isclose(clr, lr)
    rel = "lower than" if clr < lr else ("equal to" if math.isclose(clr, lr) else "higher than")
    lead: Comparison | None = None
    if len(ranked) > 1:
        lead = compare_means(np.asarray(best[score]), np.asarray(ranked.iloc[1][score]))
    decided = lead is not None and lead.verdict == "confirmed"
    verdict: Verdict = ("confirmed" if holds else "refuted") if decided else "inconclusive"
    over = (f" over the first {int(rows['episodes'].min()):,} episodes"
            if "common_regret" in rows else "")
    sentence = (f"Best row{over} {int(best['row'])} ({fmt_regret(best.get('common_regret', best['regret_mean']))}): critic "
                f"{fmt_lr(clr)} is {rel} policy {fmt_lr(lr)}"
                + (f"; its lead over row {int(ranked.iloc[1]['row'])} is "
                   f"{'decided' if decided else 'inconclusive'}." if lead is not None else "."))
    return Claim(section, text, verdict, sentence,
                 f"lead {interval_text(lead.diff, fmt_regret)}" if lead else "–", original,
                 lead.p_value if lead else math.nan,
                 numbers={"best row": int(best["row"]), "learning_rate": lr,
                          "critic_learning_rate": clr})


def short_rows_best(section: str, text: str, rows: pd.DataFrame, original: str = "–") -> Claim:
    """Claim 'the rows run for fewer episodes (they converged fast) have the lowest regret
    per episode': in each table, the best shortest row against the best longer row, per-seed
    regret per episode, decided per table, all tables together. ``rows``: table, row,
    episodes, regret_per_episode_mean, seed_regrets."""
    verdicts, parts, estimates = [], [], []
    for table, g in rows.groupby("table", sort=True):
        if g["episodes"].nunique() < 2:
            continue
        short = g[g["episodes"] == g["episodes"].min()]
        long = g[g["episodes"] > g["episodes"].min()]
        bs = short.loc[short["regret_per_episode_mean"].idxmin()]
        bl = long.loc[long["regret_per_episode_mean"].idxmin()]
        key = "common_regrets" if "common_regrets" in g else "seed_regrets"
        e = float(g["episodes"].min()) if key == "common_regrets" else None
        c = compare_means(np.asarray(bs[key]) / (e or float(bs["episodes"])),
                          np.asarray(bl[key]) / (e or float(bl["episodes"])))
        verdicts.append(c.verdict)
        parts.append(f"Table {int(table)}: row {int(bs['row'])} {fmt_return(c.mean_a)} vs row "
                     f"{int(bl['row'])} {fmt_return(c.mean_b)} per episode")
        estimates.append(f"Table {int(table)} {interval_text(c.diff, fmt_return)}")
    if not verdicts:
        return missing_claim(section, text, "no table has rows of different lengths", original)
    return Claim(section, text, combine(verdicts, "all"), "; ".join(parts) + ".",
                 "; ".join(estimates), original)  # several tests decide it: no single p


def roughness(matrix: np.ndarray) -> float:
    """Mean absolute episode-to-episode change of the seed-mean curve: [S, E] -> float."""
    mean = np.asarray(matrix, np.float64).mean(axis=0)
    return float(np.abs(np.diff(mean)).mean()) if mean.size > 1 else 0.0


def _subset_roughness(matrix: np.ndarray, k: int, draws: int = MATRIX_DRAWS,
                      seed: int = 0) -> np.ndarray:
    """Roughness of the mean curve of ``draws`` random k-seed subsets of matrix[S, E]."""
    rng = np.random.default_rng(seed)
    idx = np.argsort(rng.random((draws, matrix.shape[0])), axis=1)[:, :k]
    means = matrix[idx].mean(axis=1)
    return np.abs(np.diff(means, axis=-1)).mean(axis=-1)


def smoother_with_more_seeds(section: str, text: str, few: Mapping[str, np.ndarray],
                             many: Mapping[str, np.ndarray], original: str = "–") -> Claim:
    """Claim 'averaging over more seeds gives a smoother mean curve' (label -> [S, E] maps):
    per label, the many-seed run's mean curve against the central 95% of the roughness of
    its own k-seed subsets (k: the few-seed run's seeds): below it confirmed, above it
    refuted, inside inconclusive; all labels together."""
    labels = [k for k in few if k in many]
    verdicts, parts = [], []
    for k in labels:
        f, m = np.asarray(few[k], np.float64), np.asarray(many[k], np.float64)
        if f.shape[0] >= m.shape[0]:
            verdicts.append("inconclusive")
            continue
        sub = _subset_roughness(m, f.shape[0])
        ci = Interval(roughness(m), *np.quantile(sub, [0.025, 0.975]))
        rm = ci.estimate
        verdicts.append("confirmed" if rm < ci.low else "refuted" if rm > ci.high
                        else "inconclusive")
        parts.append(f"{k}: {rm:.2f} with {m.shape[0]} seeds, {f.shape[0]}-seed means "
                     f"{ci.low:.2f}–{ci.high:.2f}")
    if not parts:
        return missing_claim(section, text, "no variant has a few-seed and a many-seed run",
                             original)
    return Claim(section, text, combine(verdicts, "all"),
                 "Mean episode-to-episode change of the mean curve: " + "; ".join(parts) + ".",
                 "; ".join(parts), original)


def wall_time(section: str, text: str, time_a: float, time_b: float, label_a: str,
              label_b: str, relation: Literal["similar", "longer"], original: str = "–"
              ) -> Claim:
    """Claim about wall time per seed and episode: a 'longer' than b (ratio above 1.1) or
    'similar' (ratio within [1/1.5, 1.5]). One timing per run: decided on the ratio itself."""
    ratio = time_a / time_b if time_b > 0 else math.inf
    point = Interval(ratio, ratio, ratio)
    verdict: Verdict = (within(point, 1 / SIMILAR_RATIO, SIMILAR_RATIO) if relation == "similar"
                        else "confirmed" if ratio > 1.1 else "refuted" if ratio < 1 / 1.1
                        else "inconclusive")
    sentence = (f"{label_a} {time_a * 1000:,.1f} ms, {label_b} {time_b * 1000:,.1f} ms per seed "
                f"and episode (one timing per run).")
    return Claim(section, text, verdict, sentence, f"{ratio:.2f} (ratio)", original)


# --------------------------------------------------------------------------- the wiring

def _num(x: Any) -> float:
    """A number from a table cell, nan for None."""
    return float(x) if x is not None and x == x else math.nan


def _time(row: pd.Series) -> float:
    return _num(row["time_per_seed_episode_s"])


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
                                  "about 250, read from Figure 2"), w.pair is not None, miss)
        text = (f"Both types solve CartPole-v1: a last-100 mean return above "
                f"{w.threshold:g} (Figure {fig}).")
        w.add(text, lambda: solved(s, text, {la: w.m(0), lb: w.m(1)}, w.threshold,
                                   evaluation=_evaluations(w), original="solved, from Figure 2"),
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
    text = (f"Both variants solve {w.env}: a last-100 mean return above {w.threshold:g} "
            f"(Figure {fig}).")
    w.add(text, lambda: solved(s, text, {la: w.m(0), lb: w.m(1)}, w.threshold,
                               evaluation=_evaluations(w), original=f"solved, from Figure {fig}"),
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


def with_holm(claims: list[Claim]) -> list[Claim]:
    """The claims with ``holm`` set: a decided verdict stays only while its Holm-adjusted
    p-value (over every claim that has a p-value) is below 0.05; claims without a test keep
    their verdict."""
    adjusted = holm([c.p_value for c in claims])
    return [replace(c, holm=(c.verdict if not math.isfinite(p) or p < 0.05
                             else "inconclusive")) for c, p in zip(claims, adjusted)]


def claims_table(claims: list[Claim]) -> pd.DataFrame:
    """One line per claim: claim, what the original says, our estimate [95% CI], P(improvement),
    p, verdict and the verdict after Holm's adjustment."""
    return pd.DataFrame({
        "Claim": [c.text for c in claims],
        "The original": [c.original for c in claims],
        "Our estimate [95% CI]": [c.estimate for c in claims],
        "P(impr.)": [fmt_prob(c.poi) for c in claims],
        "p": [fmt_p(c.p_value) for c in claims],
        "Verdict": [c.verdict for c in claims],
        "Holm": [c.holm or c.verdict for c in claims],
    })
