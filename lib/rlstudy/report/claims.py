"""The seed report's inferences as pure checks over our data.

Every check takes plain numbers (per-seed regrets, return matrices shaped [seeds, episodes],
small tables of rows) and returns a :class:`Claim`: the seed's statement, a verdict that
follows from the numbers (True: our data agree, False: they disagree, None: the data
cannot decide, e.g. runs are missing), the numbers that decide it, and a sentence built
from those numbers. No verdict or number is ever typed in by hand.

Every statistical comparison states a 95% stratified-bootstrap interval
(:mod:`rlstudy.stats`): a difference is *resolved* when its interval excludes no
difference, and otherwise the claim says "not resolved with N seeds". Differences of
means also give the probability of improvement and Welch's p-value beside the interval.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from rlstudy.envs import solved_threshold
from rlstudy.metrics import first_solved_episode
from rlstudy.report.original import SECTIONS, SEED_SOLVED
from rlstudy.report.store import RunStore, figure_pair, many_seed_runs, table_runs
from rlstudy.report.tables import table_rows
from rlstudy.report.text import fmt_number, interval_text
from rlstudy.stats import (Interval, bootstrap, difference_ci, final_returns, iqm_ci, mean_ci,
                           poi_ci, welch_p_value)


__all__ = ["SIMILAR_RATIO", "MATRIX_BOOT", "Claim", "evidence_text", "Comparison", "compare_means",
           "missing_claim", "lower_regret", "band_width", "band_difference", "similar_variance",
           "lower_variance", "converges_sooner", "solved", "softmax_beats_epsilon",
           "best_row_relation", "short_rows_lowest_regret_per_episode", "roughness",
           "smoother_with_more_seeds", "wall_time_relation", "convergence_window", "check_claims",
           "claims_table", "claims_summary"]


SIMILAR_RATIO = 1.5  # two spreads are "about the same" when their ratio is below this


MATRIX_BOOT = 1000  # resamples for statistics of whole return matrices (memory: B x S x E)


@dataclass
class Claim:
    """One inference of the seed report, checked against our data."""

    section: str  # e.g. "Dueling DQN · CartPole-v1"
    text: str  # the seed's statement, paraphrased
    verdict: bool | None  # True: our data agree; False: they do not; None: cannot decide
    sentence: str  # the finding, with the numbers (and intervals) that decide it
    numbers: dict[str, Any] = field(default_factory=dict)
    evidence: str = ""  # "resolved", "not resolved with N seeds", or "" (no interval)

    @property
    def verdict_text(self) -> str:
        return {True: "supported", False: "not supported", None: "undecided"}[self.verdict]


def _seeds(n_a: int, n_b: int) -> str:
    return f"{n_a}" if n_a == n_b else f"{n_a} vs {n_b}"


def evidence_text(resolved: bool, n_a: int, n_b: int | None = None) -> str:
    """'resolved' or 'not resolved with N seeds' (N: seeds per side)."""
    n_b = n_a if n_b is None else n_b
    return "resolved" if resolved else f"not resolved with {_seeds(n_a, n_b)} seeds"


@dataclass
class Comparison:
    """Two groups of per-seed values compared: a - b with its interval, P(a < b) with its
    interval, the pooled std and Welch's p-value."""

    mean_a: float
    mean_b: float
    std_a: float
    std_b: float
    n_a: int
    n_b: int
    diff: Interval  # mean_a - mean_b
    poi: Interval  # P(a's value < b's value): for regret, the probability a improves on b
    pooled_std: float
    p_value: float  # Welch's two-sided t-test; nan with fewer than 2 seeds a side

    @property
    def resolved(self) -> bool:
        """The difference's interval excludes 0 (with at least 2 seeds a side)."""
        return self.n_a > 1 and self.n_b > 1 and self.diff.excludes(0.0)

    @property
    def evidence(self) -> str:
        return evidence_text(self.resolved, self.n_a, self.n_b)

    def describe(self, label_a: str = "a", label_b: str = "b") -> str:
        """'difference a − b −12.3 [−20.1, −4.2] (95% bootstrap CI); P(a lower) 0.88
        [0.60, 1.00]; Welch p = 0.03; 5 seeds: resolved'."""
        p = "n/a" if not np.isfinite(self.p_value) else f"{self.p_value:.2g}"
        return (f"difference {label_a} − {label_b} {interval_text(self.diff)} (95% bootstrap "
                f"CI); P({label_a} lower) {self.poi.format('{:.2f}'.format)}; Welch p = {p}; "
                f"{_seeds(self.n_a, self.n_b)} seeds: {self.evidence}")


def compare_means(a: Sequence[float], b: Sequence[float]) -> Comparison:
    """Compare two groups of per-seed values (e.g. regrets): [S_a], [S_b] -> Comparison."""
    a = np.asarray(a, np.float64)
    b = np.asarray(b, np.float64)
    sa = float(a.std(ddof=1)) if a.size > 1 else 0.0
    sb = float(b.std(ddof=1)) if b.size > 1 else 0.0
    dof = a.size + b.size - 2
    pooled = math.sqrt(((a.size - 1) * sa**2 + (b.size - 1) * sb**2) / dof) if dof > 0 else 0.0
    return Comparison(float(a.mean()), float(b.mean()), sa, sb, a.size, b.size,
                      difference_ci(a, b), poi_ci(a, b), pooled, welch_p_value(a, b))


def missing_claim(section: str, text: str, what: str) -> Claim:
    """A claim that cannot be checked because runs are missing."""
    return Claim(section, text, None, f"Cannot be checked: {what}.", {"missing": what})


def lower_regret(section: str, text: str, a: Sequence[float], b: Sequence[float],
                 label_a: str, label_b: str) -> Claim:
    """Claim 'a has lower regret than b', from per-seed regrets [S_a] and [S_b]."""
    c = compare_means(a, b)
    verdict = c.mean_a < c.mean_b
    lower, higher = (label_a, label_b) if verdict else (label_b, label_a)
    head = ("The mean regrets are equal" if c.mean_a == c.mean_b
            else f"{lower} has the lower mean regret")
    sentence = (f"{head}: {label_a} {fmt_number(c.mean_a)} ± {fmt_number(c.std_a)} vs {label_b} "
                f"{fmt_number(c.mean_b)} ± {fmt_number(c.std_b)} (mean ± std over seeds); "
                f"{c.describe(label_a, label_b)}.")
    if not verdict:
        sentence += f" So {label_a} is not lower here."
    return Claim(section, text, verdict, sentence, _numbers(c, label_a, label_b), c.evidence)


def _numbers(c: Comparison, label_a: str, label_b: str) -> dict[str, Any]:
    return {f"mean {label_a}": c.mean_a, f"std {label_a}": c.std_a,
            f"mean {label_b}": c.mean_b, f"std {label_b}": c.std_b,
            "difference": c.diff.estimate, "difference low": c.diff.low,
            "difference high": c.diff.high, "P(a lower)": c.poi.estimate,
            "pooled std": c.pooled_std, "Welch p": c.p_value}


def band_width(matrix: np.ndarray) -> float:
    """Mean over episodes of the std across seeds: [S, E] -> float (the ±1 std band's half width)."""
    m = np.asarray(matrix, np.float64)
    if m.shape[0] < 2:
        return 0.0
    return float(m.std(axis=0, ddof=1).mean())


def _bands(x: np.ndarray) -> np.ndarray:
    """Resampled return matrices [B, S, E] -> band width per resample [B].

    A resample repeats seeds, which shrinks its variance by (S-1)/S on average; the
    factor sqrt(S/(S-1)) undoes that, so the interval is centred on the band itself.
    """
    n = x.shape[1]
    return x.std(axis=1, ddof=1).mean(axis=-1) * math.sqrt(n / (n - 1))


def band_difference(mat_a: np.ndarray, mat_b: np.ndarray) -> Interval | None:
    """band(a) - band(b) with its interval (seeds resampled), None with < 2 seeds a side."""
    if len(mat_a) < 2 or len(mat_b) < 2:
        return None
    return bootstrap([mat_a, mat_b], lambda x, y: _bands(x) - _bands(y), n_boot=MATRIX_BOOT)


def _band_sentence(label_a: str, label_b: str, wa: float, wb: float, ci: Interval | None,
                   n_a: int, n_b: int) -> tuple[str, str]:
    """(sentence part, evidence) for a band-width comparison."""
    resolved = ci is not None and ci.excludes(0.0)
    ev = evidence_text(resolved, n_a, n_b)
    interval = f" {interval_text(ci)}" if ci is not None else ""
    return (f"mean across-seed std of the return (the band's half-width): {label_a} {fmt_number(wa)}, "
            f"{label_b} {fmt_number(wb)}; difference {label_a} − {label_b}{interval or ' n/a'} "
            f"(95% bootstrap CI over seeds; {_seeds(n_a, n_b)} seeds: {ev})"), ev


def similar_variance(section: str, text: str, mat_a: np.ndarray, mat_b: np.ndarray,
                     label_a: str, label_b: str) -> Claim:
    """Claim 'the spread across seeds of a and b is about the same' (ratio < 1.5).

    The spread is the mean over episodes of the across-seed std of the return, i.e. the
    average half-width of the plotted ±1 std band. mat_*: [S, E].
    """
    mat_a, mat_b = np.asarray(mat_a, np.float64), np.asarray(mat_b, np.float64)
    if len(mat_a) < 2 or len(mat_b) < 2:
        return Claim(section, text, None, "A spread across seeds needs at least 2 seeds a side.")
    wa, wb = band_width(mat_a), band_width(mat_b)
    ratio = (1.0 if max(wa, wb) == 0 else
             max(wa, wb) / min(wa, wb) if min(wa, wb) > 0 else math.inf)
    verdict = ratio < SIMILAR_RATIO
    wider = label_a if wa > wb else label_b
    part, ev = _band_sentence(label_a, label_b, wa, wb, band_difference(mat_a, mat_b),
                              len(mat_a), len(mat_b))
    sentence = (part[0].upper() + part[1:] + f". {wider} is {ratio:.2f}× wider"
                + (f" (below {SIMILAR_RATIO}×: about the same)." if verdict
                   else f" (at least {SIMILAR_RATIO}×: not the same)."))
    return Claim(section, text, verdict, sentence,
                 {f"band {label_a}": wa, f"band {label_b}": wb, "ratio": ratio}, ev)


def lower_variance(section: str, text: str, mat_a: np.ndarray, mat_b: np.ndarray,
                   label_a: str, label_b: str) -> Claim:
    """Claim 'a varies less across seeds than b': the width of the curves' ±1 std band,
    with a bootstrap interval for the difference, and the std over seeds of each seed's
    mean return beside it. mat_*: [S, E]."""
    mat_a, mat_b = np.asarray(mat_a, np.float64), np.asarray(mat_b, np.float64)
    if len(mat_a) < 2 or len(mat_b) < 2:
        return Claim(section, text, None, "A spread across seeds needs at least 2 seeds a side.")
    wa, wb = band_width(mat_a), band_width(mat_b)
    verdict = wa < wb
    ma, mb = mat_a.mean(axis=1), mat_b.mean(axis=1)
    sa = float(ma.std(ddof=1)) if ma.size > 1 else 0.0
    sb = float(mb.std(ddof=1)) if mb.size > 1 else 0.0
    ci = band_difference(mat_a, mat_b)
    part, ev = _band_sentence(label_a, label_b, wa, wb, ci, ma.size, mb.size)
    sentence = (part[0].upper() + part[1:] + f". Std over seeds of each seed's mean return: "
                f"{label_a} {fmt_number(sa)}, {label_b} {fmt_number(sb)}.")
    nums = {f"band {label_a}": wa, f"band {label_b}": wb, f"seed-mean std {label_a}": sa,
            f"seed-mean std {label_b}": sb}
    if ci is not None:
        nums.update({"band difference low": ci.low, "band difference high": ci.high})
    return Claim(section, text, verdict, sentence, nums, ev)


def _solved_episodes(matrix: np.ndarray, threshold: float, window: int) -> np.ndarray:
    """Per seed, first episode whose trailing-``window`` mean reaches threshold; inf if never."""
    first = first_solved_episode(matrix, threshold, window).astype(np.float64)
    first[first < 0] = np.inf
    return first


def converges_sooner(section: str, text: str, mat_a: np.ndarray, mat_b: np.ndarray,
                     label_a: str, label_b: str, threshold: float, window: int = 100) -> Claim:
    """Claim 'a converges sooner than b': the median over seeds of the first episode at which
    the trailing ``window``-episode mean return reaches ``threshold`` (never: infinity).
    mat_*: [S, E]. Undecided when no seed of either reaches it. The interval is for the
    difference of medians, a seed that never reaches it counted at the run's length."""
    ea = _solved_episodes(mat_a, threshold, window)
    eb = _solved_episodes(mat_b, threshold, window)
    ma, mb = float(np.median(ea)), float(np.median(eb))
    reached = f"{int(np.isfinite(ea).sum())}/{ea.size} vs {int(np.isfinite(eb).sum())}/{eb.size}"
    nums = {f"median episode {label_a}": ma, f"median episode {label_b}": mb,
            "seeds reaching": reached, "threshold": threshold, "window": window}

    def ep(x: float) -> str:
        return "never" if not np.isfinite(x) else f"episode {x:.0f}"

    crit = f"a trailing {window}-episode mean return of at least {threshold:g}"
    if not np.isfinite(ea).any() and not np.isfinite(eb).any():
        return Claim(section, text, None,
                     f"Neither reaches {crit} in any seed, so convergence speed is not decided "
                     f"this way ({label_a}: {mat_a.shape[1]} episodes, {label_b}: "
                     f"{mat_b.shape[1]} episodes).", nums)
    verdict = ma < mb
    ca = np.where(np.isfinite(ea), ea, np.asarray(mat_a).shape[1])
    cb = np.where(np.isfinite(eb), eb, np.asarray(mat_b).shape[1])
    ci = bootstrap([ca, cb], lambda x, y: np.median(x, axis=1) - np.median(y, axis=1))
    ev = evidence_text(ca.size > 1 and cb.size > 1 and ci.excludes(0.0), ca.size, cb.size)
    sentence = (f"Median over seeds of the first episode with {crit}: {label_a} {ep(ma)}, "
                f"{label_b} {ep(mb)} (seeds reaching it: {reached}); difference of medians "
                f"{label_a} − {label_b} {interval_text(ci)} episodes (95% bootstrap CI, never "
                f"counted as the run's length; {_seeds(ca.size, cb.size)} seeds: {ev}).")
    if ma == mb:
        sentence += " A tie: not sooner."
    return Claim(section, text, verdict, sentence, nums, ev)


def solved(section: str, text: str, matrices: Mapping[str, np.ndarray], threshold: float,
           window: int = 100, also: float | None = None) -> Claim:
    """Claim 'every variant solves the env': the last ``window`` episodes' mean return
    (mean over seeds) reaches ``threshold`` for every variant. matrices: label -> [S, E].
    ``also``: a second threshold to report beside it (e.g. the seed's 195 for CartPole).
    Each variant's mean gets a bootstrap interval, and the IQM of those final returns is
    given beside it; resolved when every interval lies on one side of the threshold."""
    parts, ok, nums, resolved, sizes = [], True, {"threshold": threshold}, True, []
    window = min([window] + [np.asarray(m).shape[1] for m in matrices.values()])
    for label, m in matrices.items():
        m = np.asarray(m, np.float64)
        final = final_returns(m, window)
        ci, q = mean_ci(final.mean(axis=1)), iqm_ci(final)
        last = ci.estimate
        ever = int((first_solved_episode(m, threshold, window) >= 0).sum())
        ok &= last >= threshold
        resolved &= m.shape[0] > 1 and ci.excludes(threshold)
        sizes.append(m.shape[0])
        nums[f"last-{window} mean {label}"] = last
        nums[f"last-{window} IQM {label}"] = q.estimate
        nums[f"seeds ever solved {label}"] = ever
        extra = ""
        if also is not None:
            extra = f", {'≥' if last >= also else '<'} {also:g}"
        parts.append(f"{label} {interval_text(ci)} ({'≥' if last >= threshold else '<'} "
                     f"{threshold:g}{extra}; IQM {interval_text(q)}; {ever}/{m.shape[0]} seeds "
                     f"reach {threshold:g} over some {window} episodes)")
    ev = evidence_text(bool(resolved), min(sizes), max(sizes)) if sizes else ""
    sentence = (f"Mean return over the last {window} episodes, mean over seeds with its 95% "
                f"bootstrap CI: " + "; ".join(parts) + f". {ev.capitalize()}.")
    return Claim(section, text, bool(ok), sentence, nums, ev)


def _regrets(row: pd.Series) -> np.ndarray | None:
    """A table row's per-seed regrets (column seed_regrets), if the rows carry them."""
    v = row.get("seed_regrets") if hasattr(row, "get") else None
    return None if v is None or (isinstance(v, float) and math.isnan(v)) else np.asarray(v, float)


def softmax_beats_epsilon(section: str, text: str, rows: pd.DataFrame) -> Claim:
    """Claim 'softmax has lower regret than epsilon-greedy in general'.

    ``rows``: one row per table row with columns table, policy, regret_mean (and, for
    intervals, seed_regrets: the per-seed regrets). Within each table, every (softmax row,
    epsilon-greedy row) pair is compared; the verdict is True when softmax wins more than
    half of the pairs over all tables; a pair is resolved when its difference's interval
    excludes 0.
    """
    wins = total = resolved_wins = resolved_losses = 0
    parts = []
    has_seeds = "seed_regrets" in rows
    for table, g in rows.groupby("table", sort=True):
        soft_rows = g[g["policy"] == "softmax"]
        eps_rows = g[g["policy"] == "epsilon_greedy"]
        soft = soft_rows["regret_mean"].to_numpy()
        eps = eps_rows["regret_mean"].to_numpy()
        w = int((soft[:, None] < eps[None, :]).sum())
        n = soft.size * eps.size
        wins += w
        total += n
        if has_seeds:
            for _, sr in soft_rows.iterrows():
                for _, er in eps_rows.iterrows():
                    c = compare_means(_regrets(sr), _regrets(er))
                    resolved_wins += c.resolved and c.diff.high < 0
                    resolved_losses += c.resolved and c.diff.low > 0
        best = "softmax" if soft.size and (not eps.size or soft.min() < eps.min()) else \
            "epsilon-greedy"
        parts.append(f"Table {int(table)}: softmax lower in {w}/{n} pairs, mean regret softmax "
                     f"{fmt_number(soft.mean() if soft.size else math.nan)} vs epsilon-greedy "
                     f"{fmt_number(eps.mean() if eps.size else math.nan)}, best row {best}")
    if total == 0:
        return Claim(section, text, None, "No softmax/epsilon-greedy pairs to compare.", {})
    verdict = wins * 2 > total
    sentence = "; ".join(parts) + f". Overall softmax wins {wins}/{total} pairs."
    evidence = ""
    if has_seeds:
        sentence += (f" Resolved (95% bootstrap CI of the difference of mean regrets excludes 0):"
                     f" {resolved_wins} pairs for softmax, {resolved_losses} for epsilon-greedy, "
                     f"{total - resolved_wins - resolved_losses} not resolved.")
        n = int(rows["seed_regrets"].map(len).min())
        evidence = evidence_text(2 * (resolved_wins if verdict else resolved_losses) > total, n)
    return Claim(section, text, verdict, sentence,
                 {"wins": wins, "pairs": total, "resolved wins": resolved_wins,
                  "resolved losses": resolved_losses}, evidence)


def _lead(best: pd.Series, other: pd.Series, scale_best: float = 1.0,
          scale_other: float = 1.0) -> tuple[str, str]:
    """(', ahead of row k by d [lo, hi] (...)', evidence) for two rows with seed_regrets."""
    a, b = _regrets(best), _regrets(other)
    if a is None or b is None:
        return "", ""
    c = compare_means(b / scale_other, a / scale_best)  # the runner-up minus the best
    return (f"; its lead over the runner-up, row {int(other['row'])}: {interval_text(c.diff)} "
            f"(95% bootstrap CI; {_seeds(c.n_a, c.n_b)} seeds: {c.evidence})", c.evidence)


def best_row_relation(section: str, text: str, rows: pd.DataFrame, relation: str,
                      score: str = "regret_mean") -> Claim:
    """Claim about the lowest-``score`` row (by default total regret, the seed's measure):
    its critic learning rate is 'lower' than / 'equal' to its policy learning rate.
    ``rows``: columns row, learning_rate, critic_learning_rate and ``score`` (and, if
    present, regret_per_episode_mean, whose best row is named beside it, and seed_regrets,
    for the interval of the best row's lead over the runner-up)."""
    if rows.empty:
        return Claim(section, text, None, "No rows to compare.", {})
    ranked = rows.sort_values(score)
    best = ranked.iloc[0]
    lr, clr = float(best["learning_rate"]), float(best["critic_learning_rate"])
    verdict = {"lower": clr < lr, "equal": math.isclose(clr, lr), "higher": clr > lr}[relation]
    rel = "lower than" if clr < lr else ("equal to" if math.isclose(clr, lr) else "higher than")
    name = "regret per episode" if "per_episode" in score else "regret"
    lead, evidence = "", ""
    if len(ranked) > 1 and "seed_regrets" in rows:
        per = "per_episode" in score
        lead, evidence = _lead(best, ranked.iloc[1],
                               float(best["episodes"]) if per else 1.0,
                               float(ranked.iloc[1]["episodes"]) if per else 1.0)
    sentence = (f"The row with the lowest {name} is row {int(best['row'])} "
                f"({fmt_number(float(best[score]))}){lead}; its critic learning rate {clr:g} is {rel} "
                f"its policy learning rate {lr:g}.")
    other = "regret_per_episode_mean"
    if score != other and other in rows:
        alt = rows.loc[rows[other].idxmin()]
        sentence += (f" By regret per episode (rows ran for different numbers of episodes) the "
                     f"best is row {int(alt['row'])} ({fmt_number(float(alt[other]))} per episode).")
    return Claim(section, text, bool(verdict), sentence,
                 {"best row": int(best["row"]), "learning_rate": lr, "critic_learning_rate": clr},
                 evidence)


def short_rows_lowest_regret_per_episode(section: str, text: str, rows: pd.DataFrame) -> Claim:
    """Claim 'the rows the seed ran for fewer episodes (they converged fast) are the best':
    within each table, the row(s) with the fewest episodes have the lowest regret per
    episode. ``rows``: columns table, row, episodes, regret_per_episode_mean (and
    seed_regrets, for the interval of each table's best-short minus best-long difference)."""
    ok, parts, all_resolved, sizes, decided = True, [], True, [], False
    for table, g in rows.groupby("table", sort=True):
        if g["episodes"].nunique() < 2:
            parts.append(f"Table {int(table)}: every row has {int(g['episodes'].iloc[0])} episodes")
            continue
        short = g[g["episodes"] == g["episodes"].min()]
        long = g[g["episodes"] > g["episodes"].min()]
        bs = short.loc[short["regret_per_episode_mean"].idxmin()]
        bl = long.loc[long["regret_per_episode_mean"].idxmin()]
        best_short, best_long = float(bs["regret_per_episode_mean"]), float(bl["regret_per_episode_mean"])
        ok &= best_short < best_long
        decided = True
        part = (f"Table {int(table)}: best {int(short['episodes'].iloc[0])}-episode row "
                f"{fmt_number(best_short)} per episode vs best longer row {fmt_number(best_long)}")
        a, b = _regrets(bs), _regrets(bl)
        if a is not None and b is not None:
            c = compare_means(a / float(bs["episodes"]), b / float(bl["episodes"]))
            all_resolved &= c.resolved
            sizes += [c.n_a, c.n_b]
            part += f" (difference {interval_text(c.diff)}: {c.evidence})"
        parts.append(part)
    verdict: bool | None = bool(ok) if decided else None
    evidence = evidence_text(all_resolved, min(sizes), max(sizes)) if sizes else ""
    return Claim(section, text, verdict, "; ".join(parts) + ".", {}, evidence)


def roughness(matrix: np.ndarray) -> float:
    """Mean absolute episode-to-episode change of the seed-mean curve: [S, E] -> float."""
    mean = np.asarray(matrix, np.float64).mean(axis=0)
    return float(np.abs(np.diff(mean)).mean()) if mean.size > 1 else 0.0


def _subset_roughness(matrix: np.ndarray, k: int, draws: int = MATRIX_BOOT,
                      seed: int = 0) -> np.ndarray:
    """Roughness of the mean curve of ``draws`` random k-seed subsets of matrix[S, E]
    (seeds drawn without replacement): [draws]."""
    rng = np.random.default_rng(seed)
    idx = np.argsort(rng.random((draws, matrix.shape[0])), axis=1)[:, :k]
    means = matrix[idx].mean(axis=1)  # [draws, E]
    return np.abs(np.diff(means, axis=-1)).mean(axis=-1)


def smoother_with_more_seeds(section: str, text: str, few: Mapping[str, np.ndarray],
                             many: Mapping[str, np.ndarray]) -> Claim:
    """Claim 'averaging over more seeds gives a smoother mean curve': for each label in both
    maps, the roughness of the mean curve with more seeds is lower. maps: label -> [S, E].

    Evidence: the many-seed run's k-seed subsets (k: the few-seed run's seeds, drawn
    without replacement) show how rough a k-seed mean of the same runs is; resolved when
    the smoother of the two runs is below the central 95% of them."""
    labels = [k for k in few if k in many]
    if not labels:
        return Claim(section, text, None, "No variant has both a few-seed and a many-seed run.", {})
    ok, parts, nums, resolved = True, [], {}, True
    for k in labels:
        f, m = np.asarray(few[k], np.float64), np.asarray(many[k], np.float64)
        rf, rm = roughness(f), roughness(m)
        ok &= rm < rf
        nums[f"roughness {k} ({f.shape[0]} seeds)"] = rf
        nums[f"roughness {k} ({m.shape[0]} seeds)"] = rm
        part = (f"{k}: {fmt_number(rf)} with {f.shape[0]} seeds vs {fmt_number(rm)} with "
                f"{m.shape[0]} seeds")
        if f.shape[0] < m.shape[0]:
            sub = _subset_roughness(m, f.shape[0])
            lo, hi = np.quantile(sub, [0.025, 0.975])
            # for: smoother than k-seed means of the same runs; against: the few-seed run is
            # smoother than those k-seed means
            resolved &= bool(rm < lo) if rm < rf else bool(rf < lo)
            part += (f" ({f.shape[0]}-seed subsets of the {m.shape[0]}-seed run: "
                     f"{fmt_number(float(np.median(sub)))} [{fmt_number(lo)}, {fmt_number(hi)}])")
        else:
            resolved = False
        parts.append(part)
    n_few = min(np.asarray(few[k]).shape[0] for k in labels)
    n_many = min(np.asarray(many[k]).shape[0] for k in labels)
    ev = evidence_text(bool(resolved), n_few, n_many)
    sentence = ("Mean absolute episode-to-episode change of the mean curve: " + "; ".join(parts)
                + f" (median and central 95% of {MATRIX_BOOT} random subsets: {ev}).")
    return Claim(section, text, bool(ok), sentence, nums, ev)


def wall_time_relation(section: str, text: str, time_a: float, time_b: float, label_a: str,
                       label_b: str, relation: str) -> Claim:
    """Claim about wall times per seed-episode: a 'longer' than b, or 'similar' (ratio < 1.5)."""
    ratio = time_a / time_b if time_b > 0 else math.inf
    if relation == "longer":
        verdict = time_a > time_b
    else:
        verdict = max(ratio, 1 / ratio if ratio > 0 else math.inf) < SIMILAR_RATIO
    sentence = (f"Wall time per seed and episode: {label_a} {time_a * 1000:,.1f} ms, {label_b} "
                f"{time_b * 1000:,.1f} ms ({label_a} / {label_b} = {ratio:.2f}; one measured "
                f"run each, so no interval).")
    return Claim(section, text, bool(verdict), sentence,
                 {f"s per seed-episode {label_a}": time_a, f"s per seed-episode {label_b}": time_b,
                  "ratio": ratio}, "")


def _per_seed_episode_time(row: pd.Series) -> float:
    """Wall seconds per (seed, episode); a run derived from a wider one is timed there."""
    t = row["time_per_seed_episode_s"]
    return float(t) if t is not None and t == t else math.nan


def convergence_window(episodes: int) -> int:
    """Trailing window for 'converged': 100 episodes (gymnasium's), less for short runs."""
    return int(min(100, max(5, episodes // 5)))


def check_claims(store: RunStore) -> list[Claim]:
    """Every inference of the seed (sections 1.3 and 2.3), checked against ``store``."""
    out: list[Claim] = []
    for title, algo, env, tables, figures in SECTIONS:
        thr, gym = SEED_SOLVED[env], solved_threshold(env)  # the seed's criterion, gymnasium's
        fig = figures[0]
        pair = figure_pair(store, fig)
        win = convergence_window(min(int(p["episodes_run"]) for p in pair)) if pair else 100
        miss = f"Figure {fig} lacks one of its two runs"
        t_a, t_b = tables
        rows = pd.concat([table_rows(store, t) for t in tables])
        if algo == "dqn":
            la, lb = "type 1", "type 2"
            text = (f"In general softmax has lower regret than epsilon-greedy "
                    f"(Tables {t_a}, {t_b}).")
            out.append(softmax_beats_epsilon(title, text, rows) if not rows.empty
                       else missing_claim(title, text, f"Tables {t_a} and {t_b} have no runs"))
            text = f"Both types vary about equally across seeds (Figure {fig})."
            out.append(similar_variance(title, text, store.matrix(pair[0].name),
                                          store.matrix(pair[1].name), la, lb)
                       if pair else missing_claim(title, text, miss))
            if env == "CartPole-v1":
                text = f"Type 1 converges sooner than type 2 (Figure {fig})."
                out.append(converges_sooner(title, text, store.matrix(pair[0].name),
                                              store.matrix(pair[1].name), la, lb, thr, win)
                           if pair else missing_claim(title, text, miss))
            text = f"Type 1 has lower regret than type 2 (Figure {fig} runs)."
            out.append(lower_regret(title, text, store.seed_regrets(pair[0].name),
                                      store.seed_regrets(pair[1].name), la, lb)
                       if pair else missing_claim(title, text, miss))
            text = f"Type 1 has lower regret than type 2 row for row (Tables {t_a}, {t_b})."
            out.append(_rowwise_regret(store, title, text, t_a, t_b, la, lb))
            text = (f"Both types solve {env} (the seed's criterion: mean of the last 100 "
                    f"episodes ≥ {thr:g}; gymnasium's threshold {gym:g} is given beside it).")
            if pair:
                out.append(solved(title, text, {la: store.matrix(pair[0].name),
                                                   lb: store.matrix(pair[1].name)}, thr,
                                    also=gym if gym != thr else None))
            else:
                out.append(missing_claim(title, text, miss))
            text = "Both types take about the same wall time."
            out.append(wall_time_relation(title, text, _per_seed_episode_time(pair[0]),
                                            _per_seed_episode_time(pair[1]), la, lb, "similar")
                       if pair else missing_claim(title, text, miss))
            if env == "Acrobot-v1":
                text = ("Averaging over more seeds gives a smoother learning curve "
                        "(Figure 4 against Figure 3).")
                many = figure_pair(store, 4)
                if pair and many:
                    out.append(smoother_with_more_seeds(
                        title, text, {la: store.matrix(pair[0].name), lb: store.matrix(pair[1].name)},
                        {la: store.matrix(many[0].name), lb: store.matrix(many[1].name)}))
                else:
                    out.append(missing_claim(title, text, "Figure 3 or 4 lacks a run"))
        else:
            la, lb = "without baseline", "with baseline"
            text = (f"The rows run for fewer episodes (32 neurons, they converge fast) have the "
                    f"lowest regret per episode (Tables {t_a}, {t_b}).")
            out.append(short_rows_lowest_regret_per_episode(title, text, rows)
                       if not rows.empty else missing_claim(title, text, "no table rows"))
            relation = "lower" if env == "CartPole-v1" else "equal"
            text = (f"The regret-optimal with-baseline configuration has a critic learning rate "
                    f"{relation} {'than' if relation == 'lower' else 'to'} the policy learning rate "
                    f"(Table {t_b}).")
            rb = table_rows(store, t_b)
            out.append(best_row_relation(title, text, rb, relation) if not rb.empty
                       else missing_claim(title, text, f"Table {t_b} has no runs"))
            text = f"The baseline lowers the variance across seeds (Figure {fig})."
            out.append(lower_variance(title, text, store.matrix(pair[1].name),
                                        store.matrix(pair[0].name), lb, la)
                       if pair else missing_claim(title, text, miss))
            text = f"The baseline variant converges faster (Figure {fig})."
            out.append(converges_sooner(title, text, store.matrix(pair[1].name),
                                          store.matrix(pair[0].name), lb, la, thr, win)
                       if pair else missing_claim(title, text, miss))
            text = f"The baseline variant has lower regret (Figure {fig} runs)."
            out.append(lower_regret(title, text, store.seed_regrets(pair[1].name),
                                      store.seed_regrets(pair[0].name), lb, la)
                       if pair else missing_claim(title, text, miss))
            text = (f"Both variants solve {env} (the seed's criterion: mean of the last 100 "
                    f"episodes ≥ {thr:g}; gymnasium's threshold {gym:g} is given beside it).")
            out.append(solved(title, text, {la: store.matrix(pair[0].name),
                                              lb: store.matrix(pair[1].name)}, thr,
                               also=gym if gym != thr else None)
                       if pair else missing_claim(title, text, miss))
            many = many_seed_runs(store, fig)
            m0, m1 = many[many["variant_key"] == 0], many[many["variant_key"] == 1]
            n = int(many["n_seeds"].min()) if not many.empty else 0
            text = f"The baseline lowers the variance across seeds (Figure {fig}, {n} seeds)."
            if not m0.empty and not m1.empty:
                a, b = m1.index[0], m0.index[0]
                out.append(lower_variance(title, text, store.matrix(a), store.matrix(b), lb, la))
                text = f"The baseline variant has lower regret (Figure {fig}, {n} seeds)."
                out.append(lower_regret(title, text, store.seed_regrets(a),
                                          store.seed_regrets(b), lb, la))
            text = "The baseline variant takes longer to train (it also trains a critic)."
            out.append(wall_time_relation(title, text, _per_seed_episode_time(pair[1]),
                                            _per_seed_episode_time(pair[0]), lb, la, "longer")
                       if pair else missing_claim(title, text, miss))
    return out


def _rowwise_regret(store: RunStore, title: str, text: str, t_a: int, t_b: int, la: str,
                    lb: str) -> Claim:
    """Matched rows of two tables (same row number): in how many is a's regret lower?"""
    ra = table_runs(store, t_a).set_index("row")
    rb = table_runs(store, t_b).set_index("row")
    common = sorted(set(ra.index) & set(rb.index))
    if not common:
        return missing_claim(title, text, f"Tables {t_a} and {t_b} share no rows")
    parts, wins, res_a, res_b, n = [], 0, 0, 0, []
    for r in common:
        c = compare_means(store.seed_regrets(ra.loc[r, "run_id"]),
                            store.seed_regrets(rb.loc[r, "run_id"]))
        wins += c.diff.estimate < 0
        res_a += c.resolved and c.diff.high < 0
        res_b += c.resolved and c.diff.low > 0
        n += [c.n_a, c.n_b]
        parts.append(f"row {int(r)}: {fmt_number(c.mean_a)} vs {fmt_number(c.mean_b)}, "
                     f"difference {interval_text(c.diff)} ({c.evidence})")
    verdict = wins * 2 > len(common)
    sentence = (f"{la} has the lower mean regret in {wins} of {len(common)} matched rows ("
                + "; ".join(parts) + f"); resolved (95% bootstrap CI excludes 0): {res_a} rows "
                f"for {la}, {res_b} for {lb}.")
    return Claim(title, text, verdict, sentence, {"wins": wins, "rows": len(common),
                                                    "resolved wins": res_a, "resolved losses": res_b},
                   evidence_text(2 * (res_a if verdict else res_b) > len(common), min(n), max(n)))


def claims_table(claims: list[Claim]) -> pd.DataFrame:
    """Display form of the claims: section, the seed's claim, verdict, evidence, finding."""
    return pd.DataFrame({
        "section": [c.section for c in claims],
        "the seed's claim": [c.text for c in claims],
        "verdict": [c.verdict_text for c in claims],
        "evidence": [c.evidence or "–" for c in claims],
        "what our data show": [c.sentence for c in claims],
    })


def claims_summary(claims: list[Claim]) -> pd.DataFrame:
    """Counts of verdicts per section: section, supported, not supported, undecided."""
    t = claims_table(claims)
    out = pd.DataFrame({"section": list(dict.fromkeys(t["section"]))})
    for v in ("supported", "not supported", "undecided"):
        out[v] = [int(((t["section"] == s) & (t["verdict"] == v)).sum()) for s in out["section"]]
    return out
