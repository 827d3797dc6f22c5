"""Claims and their checks: each check takes plain numbers (per-seed regrets, return
matrices shaped [seeds, episodes], small tables of rows) and returns a :class:`Claim`: the
original's statement, what the original's own tables say, our estimate with its 95%
interval, the verdict by the report's one rule (:mod:`rlstudy.report.verdicts`: confirmed /
refuted / inconclusive) and one short sentence, all generated from the numbers. Which claim
reads which runs is :mod:`rlstudy.report.checks`'s.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any, Literal

import numpy as np
import pandas as pd

from rlstudy.metrics import first_solved_episode
from rlstudy.report.text import (fmt_bar, fmt_episodes, fmt_lr, fmt_p, fmt_prob, fmt_regret,
                                 fmt_return, interval_text)
from rlstudy.report.verdicts import (Comparison, Verdict, at_least, combine,
                                     compare_means, directional, within)
from rlstudy.stats import Interval, f_test_p, holm, t_interval, variance_ratio_interval

__all__ = ["SIMILAR_RATIO", "ABOUT", "Claim", "missing_claim", "lower_values",
           "similar_spread", "lower_spread", "sooner", "about", "solved", "pairs_claim",
           "best_row_relation", "short_rows_best", "roughness", "smoother_with_more_seeds",
           "wall_time", "first_reaching", "converged_at", "with_holm", "claims_table",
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
    sentence = (f"std of the per-seed regret (our measure of the curves' spread) {label_a} / "
                f"{label_b} = {ci.estimate:.2f}; 'about the same' is "
                f"{1 / SIMILAR_RATIO:.2f}–{SIMILAR_RATIO:.2f}.")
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
    sentence = (f"std of the per-seed regret (our measure of the curves' spread): {label_a} "
                f"{fmt_regret(x.std(ddof=1))}, {label_b} {fmt_regret(y.std(ddof=1))} "
                f"({x.size} vs {y.size} seeds).")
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
                                            f"of {fmt_bar(threshold)}", original)
    claim = lower_values(section, text, ea, eb, label_a, label_b,
                         f"first episode with a {window}-episode mean ≥ {fmt_bar(threshold)}",
                         fmt_episodes, original)
    na = int((ea >= np.asarray(mat_a).shape[1]).sum())
    nb = int((eb >= np.asarray(mat_b).shape[1]).sum())
    if na or nb:
        claim.sentence = (claim.sentence.rstrip(".") + f"; seeds that never reach it (counted "
                          f"at the run's length): {label_a} {na} of {ea.size}, {label_b} {nb} of "
                          f"{eb.size}.")
    return claim


def about(section: str, text: str, values: Mapping[str, Sequence[float]], target: float,
          what: str, fmt: Fmt, original: str = "–",
          limits: tuple[float, float] | None = None) -> Claim:
    """Claim 'each group's mean is about ``target``' (within ±25%), on t intervals of the
    per-seed values of each group (label -> [S]), cut at ``limits`` if given."""
    lo, hi = sorted((target * (1 - ABOUT), target * (1 + ABOUT)))
    verdicts, parts, estimates = [], [], []
    for label, v in values.items():
        ci = t_interval(v).clipped(limits)
        verdicts.append(within(ci, lo, hi))
        parts.append(f"{label} {fmt(ci.estimate)}")
        estimates.append(f"{label} {interval_text(ci, fmt)}")
    verdict = combine(verdicts, "all")
    sentence = (f"Mean {what}: {', '.join(parts)}; 'about {fmt_bar(target)}' is "
                f"{fmt_bar(lo)}–{fmt_bar(hi)}.")
    return Claim(section, text, verdict, sentence, "; ".join(estimates), original)


def solved(section: str, text: str, matrices: Mapping[str, np.ndarray], threshold: float,
           window: int = 100, evaluation: Mapping[str, np.ndarray] | None = None,
           original: str = "–", limits: tuple[float, float] | None = None) -> Claim:
    """Claim 'every variant solves the env': each seed's mean return over the last ``window``
    training episodes, t interval of their mean, at least ``threshold``. ``evaluation``
    (label -> per-seed greedy evaluation means) is decided the same way and reported beside.
    ``limits``: the returns an episode can have; intervals are cut there (as in Table 11)."""
    verdicts, parts, estimates = [], [], []
    for label, m in matrices.items():
        m = np.asarray(m, np.float64)
        w = min(window, m.shape[1])
        ci = t_interval(m[:, -w:].mean(axis=1)).clipped(limits)
        verdicts.append(at_least(ci, threshold))
        estimates.append(f"{label} {interval_text(ci, fmt_return)}")
        part = f"{label} {fmt_return(ci.estimate)}"
        if evaluation is not None and label in evaluation:
            ev = t_interval(evaluation[label]).clipped(limits)
            part += f" (greedy evaluation {fmt_return(ev.estimate)}: {at_least(ev, threshold)})"
        parts.append(part)
    verdict = combine(verdicts, "all")
    sentence = (f"Last-{window} training mean: {'; '.join(parts)}; the bar is "
                f"{fmt_bar(threshold)}.")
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
    The best row is taken by mean regret and compared with the best row on the other side of
    the relation (a row that holds it against one that does not): confirmed or refuted by
    the best row's relation once that lead is decided, inconclusive while its interval
    includes 0."""
    if rows.empty:
        return missing_claim(section, text, "no rows", original)
    ranked = rows.sort_values("common_regret" if "common_regret" in rows else "regret_mean")
    score = "common_regrets" if "common_regrets" in rows else "seed_regrets"

    def holds(r: pd.Series) -> bool:
        lr, clr = float(r["learning_rate"]), float(r["critic_learning_rate"])
        return clr < lr if relation == "lower" else math.isclose(clr, lr)

    best = ranked.iloc[0]
    lr, clr = float(best["learning_rate"]), float(best["critic_learning_rate"])
    rel = "lower than" if clr < lr else ("equal to" if math.isclose(clr, lr) else "higher than")
    others = ranked[[holds(r) != holds(best) for _, r in ranked.iterrows()]]
    rival = others.iloc[0] if not others.empty else None
    lead = (compare_means(np.asarray(best[score]), np.asarray(rival[score]))
            if rival is not None else None)
    decided = lead is not None and lead.verdict == "confirmed"
    verdict: Verdict = ("confirmed" if holds(best) else "refuted") if decided else "inconclusive"
    over = (f" over the first {int(rows['episodes'].min()):,} episodes"
            if "common_regret" in rows else "")
    if rival is None:
        tail = f"; every row's critic rate is {rel} its policy's, so nothing to compare."
    else:
        tail = (f"; its lead over row {int(rival['row'])}, the best row whose critic rate is "
                f"not {rel} its policy's, is {'decided' if decided else 'inconclusive'}.")
    sentence = (f"Best row{over} {int(best['row'])} "
                f"({fmt_regret(best.get('common_regret', best['regret_mean']))}): critic "
                f"{fmt_lr(clr)} is {rel} policy {fmt_lr(lr)}" + tail)
    estimate = (f"row {int(best['row'])} − row {int(rival['row'])}: "
                f"{interval_text(lead.diff, fmt_regret)}" if lead and rival is not None else "–")
    return Claim(section, text, verdict, sentence, estimate, original,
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
        over = f" over the first {int(e):,} episodes" if e else ""
        parts.append(f"Table {int(table)}: row {int(bs['row'])} {fmt_return(c.mean_a)} vs row "
                     f"{int(bl['row'])} {fmt_return(c.mean_b)} regret per episode{over}")
        estimates.append(f"Table {int(table)}: {interval_text(c.diff, fmt_return)} per episode")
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
    """Claim about training time per env step of one seed: a 'longer' than b (ratio above
    1.1; below 1/1.1 refuted; between inconclusive) or 'similar' (ratio within
    [1/1.5, 1.5]). One timing per run: decided on the ratio itself, the band stated."""
    ratio = time_a / time_b if time_b > 0 else math.inf
    point = Interval(ratio, ratio, ratio)
    verdict: Verdict = (within(point, 1 / SIMILAR_RATIO, SIMILAR_RATIO) if relation == "similar"
                        else "confirmed" if ratio > 1.1 else "refuted" if ratio < 1 / 1.1
                        else "inconclusive")
    band = (f"similar within ×{SIMILAR_RATIO:g}" if relation == "similar"
            else "longer above ×1.1, shorter below ×1/1.1")
    sentence = (f"{label_a} {time_a * 1e6:,.0f} µs, {label_b} {time_b * 1e6:,.0f} µs per "
                f"environment step of one seed (one timing per run; {band}).")
    return Claim(section, text, verdict, sentence, f"{ratio:.2f} (ratio)", original)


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
