"""The seed report's inferences as pure checks over our data.

Every check takes plain numbers (per-seed regrets, return matrices shaped [seeds, episodes],
small tables of rows) and returns a :class:`Claim`: the seed's statement, a verdict that
follows from the numbers (True: our data agree, False: they disagree, None: the data
cannot decide, e.g. runs are missing), the numbers that decide it, and a sentence built
from those numbers. No verdict or number is ever typed in by hand.

Evidence is judged simply (a later issue adds bootstrap intervals): two groups of seeds
differ *clearly* when Welch's t-test gives p < 0.05, otherwise the evidence is *thin*;
the sentence then gives the difference of means beside the pooled std over seeds.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd
from scipy import stats

from rlstudy.metrics import first_solved_episode, rolling_mean

__all__ = ["Claim", "Comparison", "compare_means", "lower_regret", "similar_variance",
           "lower_variance", "converges_sooner", "solved", "softmax_beats_epsilon",
           "best_row_relation", "short_rows_lowest_regret_per_episode",
           "smoother_with_more_seeds", "wall_time_relation", "missing_claim",
           "band_width", "roughness", "ALPHA"]

ALPHA = 0.05  # significance level for "clear" vs "thin" evidence
SIMILAR_RATIO = 1.5  # two spreads are "about the same" when their ratio is below this


@dataclass
class Claim:
    """One inference of the seed report, checked against our data."""

    section: str  # e.g. "Dueling DQN · CartPole-v1"
    text: str  # the seed's statement, paraphrased
    verdict: bool | None  # True: our data agree; False: they do not; None: cannot decide
    sentence: str  # the finding, with the numbers that decide it
    numbers: dict[str, Any] = field(default_factory=dict)
    evidence: str = ""  # "clear", "thin" or "" (not a statistical comparison)

    @property
    def verdict_text(self) -> str:
        return {True: "supported", False: "not supported", None: "undecided"}[self.verdict]


@dataclass
class Comparison:
    """Two groups of per-seed values compared: a - b, pooled std and Welch's p-value."""

    mean_a: float
    mean_b: float
    std_a: float
    std_b: float
    n_a: int
    n_b: int
    diff: float  # mean_a - mean_b
    pooled_std: float
    p_value: float  # Welch's two-sided t-test; nan with fewer than 2 seeds a side

    @property
    def clear(self) -> bool:
        return bool(np.isfinite(self.p_value) and self.p_value < ALPHA)

    @property
    def evidence(self) -> str:
        return "clear" if self.clear else "thin"

    def describe(self, unit: str = "") -> str:
        """'difference 12.3 = 0.4 pooled std (Welch p = 0.61, 5 vs 5 seeds): thin evidence'."""
        ratio = abs(self.diff) / self.pooled_std if self.pooled_std > 0 else math.inf
        p = "n/a" if not np.isfinite(self.p_value) else f"{self.p_value:.2g}"
        return (f"difference {_fmt(abs(self.diff))}{unit} = {ratio:.2f} pooled std "
                f"(pooled std {_fmt(self.pooled_std)}; Welch p = {p}; {self.n_a} vs {self.n_b} "
                f"seeds): {self.evidence} evidence")


def _fmt(x: float) -> str:
    """Numbers as the report prints them: thousands separators, 1 decimal (3 if small)."""
    if x is None or not np.isfinite(x):
        return "n/a"
    return f"{x:,.1f}" if abs(x) >= 10 else f"{x:,.3g}"


def compare_means(a: Sequence[float], b: Sequence[float]) -> Comparison:
    """Compare two groups of per-seed values (e.g. regrets): [S_a], [S_b] -> Comparison."""
    a = np.asarray(a, np.float64)
    b = np.asarray(b, np.float64)
    sa = float(a.std(ddof=1)) if a.size > 1 else 0.0
    sb = float(b.std(ddof=1)) if b.size > 1 else 0.0
    dof = a.size + b.size - 2
    pooled = math.sqrt(((a.size - 1) * sa**2 + (b.size - 1) * sb**2) / dof) if dof > 0 else 0.0
    if a.size > 1 and b.size > 1 and (sa > 0 or sb > 0):
        p = float(stats.ttest_ind(a, b, equal_var=False).pvalue)
    elif a.size > 1 and b.size > 1:
        p = 0.0 if a.mean() != b.mean() else 1.0
    else:
        p = math.nan
    return Comparison(float(a.mean()), float(b.mean()), sa, sb, a.size, b.size,
                      float(a.mean() - b.mean()), pooled, p)


def missing_claim(section: str, text: str, what: str) -> Claim:
    """A claim that cannot be checked because runs are missing."""
    return Claim(section, text, None, f"Cannot be checked: {what}.", {"missing": what})


def lower_regret(section: str, text: str, a: Sequence[float], b: Sequence[float],
                 label_a: str, label_b: str) -> Claim:
    """Claim 'a has lower regret than b', from per-seed regrets [S_a] and [S_b]."""
    c = compare_means(a, b)
    verdict = c.mean_a < c.mean_b
    lower, higher = (label_a, label_b) if verdict else (label_b, label_a)
    sentence = (f"{lower} has the lower mean regret: {label_a} {_fmt(c.mean_a)} ± {_fmt(c.std_a)}"
                f" vs {label_b} {_fmt(c.mean_b)} ± {_fmt(c.std_b)} (mean ± std over seeds); "
                f"{c.describe()}.")
    if not verdict:
        sentence += f" So {higher} is not lower here."
    return Claim(section, text, verdict, sentence, _numbers(c, label_a, label_b), c.evidence)


def _numbers(c: Comparison, label_a: str, label_b: str) -> dict[str, Any]:
    return {f"mean {label_a}": c.mean_a, f"std {label_a}": c.std_a,
            f"mean {label_b}": c.mean_b, f"std {label_b}": c.std_b,
            "difference": c.diff, "pooled std": c.pooled_std, "Welch p": c.p_value}


def band_width(matrix: np.ndarray) -> float:
    """Mean over episodes of the std across seeds: [S, E] -> float (the ±1 std band's half width)."""
    m = np.asarray(matrix, np.float64)
    if m.shape[0] < 2:
        return 0.0
    return float(m.std(axis=0, ddof=1).mean())


def _spread(matrix: np.ndarray) -> tuple[float, np.ndarray]:
    """(band width, per-seed mean return [S]) of a return matrix [S, E]."""
    m = np.asarray(matrix, np.float64)
    return band_width(m), m.mean(axis=1)


def similar_variance(section: str, text: str, mat_a: np.ndarray, mat_b: np.ndarray,
                     label_a: str, label_b: str) -> Claim:
    """Claim 'the spread across seeds of a and b is about the same' (ratio < 1.5).

    The spread is the mean over episodes of the across-seed std of the return, i.e. the
    average half-width of the plotted ±1 std band. mat_*: [S, E].
    """
    wa, _ = _spread(mat_a)
    wb, _ = _spread(mat_b)
    ratio = max(wa, wb) / min(wa, wb) if min(wa, wb) > 0 else math.inf
    verdict = ratio < SIMILAR_RATIO
    wider = label_a if wa > wb else label_b
    sentence = (f"Mean across-seed std of the return: {label_a} {_fmt(wa)}, {label_b} {_fmt(wb)}; "
                f"{wider} is {ratio:.2f}× wider"
                + (f" (below {SIMILAR_RATIO}×: about the same)." if verdict
                   else f" (at least {SIMILAR_RATIO}×: not the same)."))
    return Claim(section, text, verdict, sentence,
                 {f"band {label_a}": wa, f"band {label_b}": wb, "ratio": ratio}, "")


def lower_variance(section: str, text: str, mat_a: np.ndarray, mat_b: np.ndarray,
                   label_a: str, label_b: str) -> Claim:
    """Claim 'a varies less across seeds than b': band width of the curves, and the std of
    per-seed mean returns with Levene's test for thin vs clear evidence. mat_*: [S, E]."""
    wa, ma = _spread(mat_a)
    wb, mb = _spread(mat_b)
    verdict = wa < wb
    sa = float(ma.std(ddof=1)) if ma.size > 1 else 0.0
    sb = float(mb.std(ddof=1)) if mb.size > 1 else 0.0
    p = math.nan
    if ma.size > 2 and mb.size > 2 and (sa > 0 or sb > 0):
        with np.errstate(divide="ignore", invalid="ignore"):  # degenerate groups give nan
            p = float(stats.levene(ma, mb).pvalue)
    evidence = "clear" if np.isfinite(p) and p < ALPHA and (sa < sb) == verdict else "thin"
    ratio = wb / wa if wa > 0 else math.inf
    sentence = (f"Mean across-seed std of the return (the band's half-width): {label_a} {_fmt(wa)}"
                f" vs {label_b} {_fmt(wb)} ({label_b} / {label_a} = {ratio:.2f}); std over seeds "
                f"of each seed's mean return: {_fmt(sa)} vs {_fmt(sb)} (Levene p = "
                f"{'n/a' if not np.isfinite(p) else f'{p:.2g}'}, {ma.size} vs {mb.size} seeds): "
                f"{evidence} evidence.")
    return Claim(section, text, verdict, sentence,
                 {f"band {label_a}": wa, f"band {label_b}": wb, f"seed-mean std {label_a}": sa,
                  f"seed-mean std {label_b}": sb, "Levene p": p}, evidence)


def _solved_episodes(matrix: np.ndarray, threshold: float, window: int) -> np.ndarray:
    """Per seed, first episode whose trailing-``window`` mean reaches threshold; inf if never."""
    first = first_solved_episode(matrix, threshold, window).astype(np.float64)
    first[first < 0] = np.inf
    return first


def converges_sooner(section: str, text: str, mat_a: np.ndarray, mat_b: np.ndarray,
                     label_a: str, label_b: str, threshold: float, window: int = 100) -> Claim:
    """Claim 'a converges sooner than b': the median over seeds of the first episode at which
    the trailing ``window``-episode mean return reaches ``threshold`` (never: infinity).
    mat_*: [S, E]. Undecided when no seed of either reaches it."""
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
    sentence = (f"Median over seeds of the first episode with {crit}: {label_a} {ep(ma)}, "
                f"{label_b} {ep(mb)} (seeds reaching it: {reached}).")
    if ma == mb:
        sentence += " A tie: not sooner."
    return Claim(section, text, verdict, sentence, nums, "")


def solved(section: str, text: str, matrices: Mapping[str, np.ndarray], threshold: float,
           window: int = 100, also: float | None = None) -> Claim:
    """Claim 'every variant solves the env': the last ``window`` episodes' mean return
    (mean over seeds) reaches ``threshold`` for every variant. matrices: label -> [S, E].
    ``also``: a second threshold to report beside it (e.g. the seed's 195 for CartPole)."""
    parts, ok, nums = [], True, {"threshold": threshold}
    window = min([window] + [np.asarray(m).shape[1] for m in matrices.values()])
    for label, m in matrices.items():
        m = np.asarray(m, np.float64)
        last = float(m[:, -window:].mean())
        ever = int((first_solved_episode(m, threshold, window) >= 0).sum())
        ok &= last >= threshold
        nums[f"last-{window} mean {label}"] = last
        nums[f"seeds ever solved {label}"] = ever
        extra = ""
        if also is not None:
            extra = f", {'≥' if last >= also else '<'} {also:g}"
        parts.append(f"{label} {_fmt(last)} ({'≥' if last >= threshold else '<'} {threshold:g}"
                     f"{extra}; {ever}/{m.shape[0]} seeds reach {threshold:g} over some "
                     f"{window} episodes)")
    sentence = (f"Mean return over the last {window} episodes, mean over seeds: "
                + "; ".join(parts) + ".")
    return Claim(section, text, bool(ok), sentence, nums, "")


def softmax_beats_epsilon(section: str, text: str, rows: pd.DataFrame) -> Claim:
    """Claim 'softmax has lower regret than epsilon-greedy in general'.

    ``rows``: one row per table row with columns table, policy, regret_mean. Within each
    table, every (softmax row, epsilon-greedy row) pair is compared; the verdict is True
    when softmax wins more than half of the pairs over all tables.
    """
    wins = total = 0
    parts = []
    for table, g in rows.groupby("table", sort=True):
        soft = g.loc[g["policy"] == "softmax", "regret_mean"].to_numpy()
        eps = g.loc[g["policy"] == "epsilon_greedy", "regret_mean"].to_numpy()
        w = int((soft[:, None] < eps[None, :]).sum())
        n = soft.size * eps.size
        wins += w
        total += n
        best = "softmax" if soft.size and (not eps.size or soft.min() < eps.min()) else \
            "epsilon-greedy"
        parts.append(f"Table {int(table)}: softmax lower in {w}/{n} pairs, mean regret softmax "
                     f"{_fmt(soft.mean() if soft.size else math.nan)} vs epsilon-greedy "
                     f"{_fmt(eps.mean() if eps.size else math.nan)}, best row {best}")
    if total == 0:
        return Claim(section, text, None, "No softmax/epsilon-greedy pairs to compare.", {})
    verdict = wins * 2 > total
    sentence = "; ".join(parts) + f". Overall softmax wins {wins}/{total} pairs."
    return Claim(section, text, verdict, sentence, {"wins": wins, "pairs": total}, "")


def best_row_relation(section: str, text: str, rows: pd.DataFrame, relation: str,
                      score: str = "regret_mean") -> Claim:
    """Claim about the lowest-``score`` row (by default total regret, the seed's measure):
    its critic learning rate is 'lower' than / 'equal' to its policy learning rate.
    ``rows``: columns row, learning_rate, critic_learning_rate and ``score`` (and, if
    present, regret_per_episode_mean, whose best row is named beside it)."""
    if rows.empty:
        return Claim(section, text, None, "No rows to compare.", {})
    best = rows.loc[rows[score].idxmin()]
    lr, clr = float(best["learning_rate"]), float(best["critic_learning_rate"])
    verdict = {"lower": clr < lr, "equal": math.isclose(clr, lr), "higher": clr > lr}[relation]
    rel = "lower than" if clr < lr else ("equal to" if math.isclose(clr, lr) else "higher than")
    name = "regret per episode" if "per_episode" in score else "regret"
    sentence = (f"The row with the lowest {name} is row {int(best['row'])} "
                f"({_fmt(float(best[score]))}); its critic learning rate {clr:g} is {rel} its "
                f"policy learning rate {lr:g}.")
    other = "regret_per_episode_mean"
    if score != other and other in rows:
        alt = rows.loc[rows[other].idxmin()]
        sentence += (f" By regret per episode (rows ran for different numbers of episodes) the "
                     f"best is row {int(alt['row'])} ({_fmt(float(alt[other]))} per episode).")
    return Claim(section, text, bool(verdict), sentence,
                 {"best row": int(best["row"]), "learning_rate": lr, "critic_learning_rate": clr},
                 "")


def short_rows_lowest_regret_per_episode(section: str, text: str, rows: pd.DataFrame) -> Claim:
    """Claim 'the rows the seed ran for fewer episodes (they converged fast) are the best':
    within each table, the row(s) with the fewest episodes have the lowest regret per
    episode. ``rows``: columns table, row, episodes, regret_per_episode_mean."""
    ok, parts = True, []
    for table, g in rows.groupby("table", sort=True):
        if g["episodes"].nunique() < 2:
            parts.append(f"Table {int(table)}: every row has {int(g['episodes'].iloc[0])} episodes")
            continue
        short = g[g["episodes"] == g["episodes"].min()]
        long = g[g["episodes"] > g["episodes"].min()]
        best_short = float(short["regret_per_episode_mean"].min())
        best_long = float(long["regret_per_episode_mean"].min())
        ok &= best_short < best_long
        parts.append(f"Table {int(table)}: best {int(short['episodes'].iloc[0])}-episode row "
                     f"{_fmt(best_short)} per episode vs best longer row {_fmt(best_long)}")
    verdict: bool | None = bool(ok) if any("best" in p for p in parts) else None
    return Claim(section, text, verdict, "; ".join(parts) + ".", {}, "")


def roughness(matrix: np.ndarray) -> float:
    """Mean absolute episode-to-episode change of the seed-mean curve: [S, E] -> float."""
    mean = np.asarray(matrix, np.float64).mean(axis=0)
    return float(np.abs(np.diff(mean)).mean()) if mean.size > 1 else 0.0


def smoother_with_more_seeds(section: str, text: str, few: Mapping[str, np.ndarray],
                             many: Mapping[str, np.ndarray]) -> Claim:
    """Claim 'averaging over more seeds gives a smoother mean curve': for each label in both
    maps, the roughness of the mean curve with more seeds is lower. maps: label -> [S, E]."""
    labels = [k for k in few if k in many]
    if not labels:
        return Claim(section, text, None, "No variant has both a few-seed and a many-seed run.", {})
    ok, parts, nums = True, [], {}
    for k in labels:
        rf, rm = roughness(few[k]), roughness(many[k])
        ok &= rm < rf
        nums[f"roughness {k} ({few[k].shape[0]} seeds)"] = rf
        nums[f"roughness {k} ({many[k].shape[0]} seeds)"] = rm
        parts.append(f"{k}: {_fmt(rf)} with {few[k].shape[0]} seeds vs {_fmt(rm)} with "
                     f"{many[k].shape[0]} seeds")
    sentence = ("Mean absolute episode-to-episode change of the mean curve: " + "; ".join(parts)
                + ".")
    return Claim(section, text, bool(ok), sentence, nums, "")


def wall_time_relation(section: str, text: str, time_a: float, time_b: float, label_a: str,
                       label_b: str, relation: str) -> Claim:
    """Claim about wall times per seed-episode: a 'longer' than b, or 'similar' (ratio < 1.5)."""
    ratio = time_a / time_b if time_b > 0 else math.inf
    if relation == "longer":
        verdict = time_a > time_b
    else:
        verdict = max(ratio, 1 / ratio if ratio > 0 else math.inf) < SIMILAR_RATIO
    sentence = (f"Wall time per seed and episode: {label_a} {time_a * 1000:,.1f} ms, {label_b} "
                f"{time_b * 1000:,.1f} ms ({label_a} / {label_b} = {ratio:.2f}).")
    return Claim(section, text, bool(verdict), sentence,
                 {f"s per seed-episode {label_a}": time_a, f"s per seed-episode {label_b}": time_b,
                  "ratio": ratio}, "")


def trailing_mean(matrix: np.ndarray, window: int = 100) -> np.ndarray:
    """Trailing mean per seed (re-export of metrics.rolling_mean for the report): [S, E]."""
    return rolling_mean(matrix, window)
