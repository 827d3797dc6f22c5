"""Claims: each check of :mod:`rlstudy.report.checks` takes plain numbers (per-seed values
[S], censored first-reaching times [S], per-seed log values of table rows [N]) and returns a
:class:`Claim`: the original's statement, what its own tables say, the analysis plan's
:class:`~rlstudy.report.plan.Result` (computed once) and one sentence read from it. Each
builder computes its facts (the Result and the counts its sentence names), words them with
:mod:`rlstudy.report.claims_words` (which computes nothing) and builds the Claim. The
verdict rule, the tests and Holm's adjustment are :mod:`rlstudy.report.plan`'s; which claim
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
from rlstudy.report import plan
from rlstudy.report.claims_words import (
    Learned,
    Share,
    Smoothness,
    Timings,
    Words,
    about_words,
    band_words,
    contrast_words,
    estimate_text,
    missing_words,
    smoother_words,
    solved_words,
    sooner_words,
    spread_words,
    time_words,
    untestable_words,
    values_words,
    wall_time_words,
)
from rlstudy.report.plan import Kind, Outcome, Result
from rlstudy.report.text import fmt_p, fmt_regret
from rlstudy.stats import Interval, fisher_p, probability_of_improvement, wilson

__all__ = ["Claim", "Fmt", "missing_claim", "values_claim", "spread_claim", "band_claim",
           "sooner_claim",
           "about_claim", "time_claim", "solved_claim", "both", "contrast_claim",
           "untestable_claim", "wall_time_claim", "timed_alone", "first_reaching",
           "converged_at", "roughness",
           "smoother_with_more_seeds", "with_holm", "claims_table", "estimate_text",
           "MATRIX_DRAWS"]

MATRIX_DRAWS = 1000  # random seed subsets for the smoothness claim
Fmt = Callable[[float], str]


@dataclass
class Claim:
    """One inference of the original report, checked on one code's runs. ``verdict`` is the
    headline (after Holm over every check of the list), ``raw`` the unadjusted outcome."""

    id: str  # stable across the two codes, e.g. "dqn-cartpole/type1-lower"
    section: str  # e.g. "Dueling DQN on CartPole-v1"
    text: str  # the original's statement, paraphrased
    result: Result
    sentence: str  # one short finding, read from the result
    runs: tuple[str, ...] = ()  # the run ids compared
    estimate: str = "–"  # the estimate with its 95% interval, in the claim's unit
    original: str = "–"  # what the original's own tables or figures say
    poi: float = math.nan  # P(a random seed of the claimed side beats one of the other)
    effect: Interval | None = None  # relative effect in the claimed direction (forest plot)
    verdict: Outcome = "inconclusive"  # headline: after Holm
    p_holm: float = math.nan
    numbers: dict[str, Any] = field(default_factory=dict)
    awaiting: str = ""  # the runs a claim without them awaits ('' when it has its runs)
    level: float = plan.ALPHA  # the level Holm demands of it in the worst case: α / checks
    words: str = ""  # the claim's words without where the original says them (its spec's)

    @property
    def raw(self) -> Outcome:
        """The unadjusted outcome."""
        return self.result.outcome

    @property
    def p_value(self) -> float:
        return self.result.p

    @property
    def kind(self) -> Kind:
        return self.result.kind

    @property
    def reason(self) -> str:
        """Why the headline is inconclusive (what it would need), else ''."""
        return plan.with_reason(self.result, self.verdict, self.p_holm, self.level)

    @property
    def seeds_needed(self) -> int | None:
        """Seeds per side (repeats) that would decide an undecided headline at the worst-case
        Holm level (None: decided, or no number can be given)."""
        return None if self.verdict != "inconclusive" else plan.needed(self.result, self.level)


def _claim(cid: str, section: str, text: str, r: Result, words: Words, runs: Sequence[str],
           original: str, **extra: Any) -> Claim:
    return Claim(cid, section, text, r, words.sentence, tuple(runs), words.estimate, original,
                 verdict=r.outcome, **extra)


def missing_claim(cid: str, section: str, text: str, what: str, original: str = "–") -> Claim:
    """A claim whose runs are missing: inconclusive, awaiting its runs."""
    r = plan.no_test("–", "–", "inconclusive", f"awaiting its runs: {what}", (0, 0))
    return _claim(cid, section, text, r, missing_words(what), (), original, awaiting=what)


def untestable_claim(cid: str, section: str, text: str, why: str, runs: Sequence[str],
                     original: str = "–") -> Claim:
    """A claim these runs cannot test (e.g. wall time taken on a shared machine)."""
    r = plan.no_test("–", "none", "inconclusive", f"not testable from these runs: {why}",
                     (0, 0))
    return _claim(cid, section, text, r, untestable_words(why), runs, original)


def _wall_time_facts(times: pd.DataFrame, claim: Literal["longer", "same"],
                     steps: tuple[float, float]) -> tuple[Result, Timings]:
    """The wall-time test of b against a and the timings its sentence names."""
    side = {k: g.sort_values("repeat") for k, g in times.groupby("side")}
    a, b = side["a"]["wall_s"].to_numpy(float), side["b"]["wall_s"].to_numpy(float)
    sa, sb = (side[k]["seed_steps"].to_numpy(float) for k in ("a", "b"))
    r = plan.wall_time(a / sa, b / sb, claim)
    first = side["a"].iloc[0]

    def spread(x: np.ndarray) -> tuple[float, float, float]:
        return float(np.median(x)), float(x.min()), float(x.max())

    band = ((1 - plan.ABOUT, 1 + plan.ABOUT) if claim == "same" else
            (1 / (1 + plan.NEGLIGIBLE), 1 + plan.NEGLIGIBLE))
    return r, Timings(a.size, int(first["episodes"]), int(first["n_seeds"]),
                      float(times["load_before"].max()), spread(a), spread(b), band,
                      steps[1] / steps[0], float(np.median(sb / sa)),
                      float(np.median(b / a)))


def wall_time_claim(cid: str, section: str, text: str, times: pd.DataFrame,
                    labels: tuple[str, str], runs: tuple[str, str],
                    claim: Literal["longer", "same"],
                    steps: tuple[float, float], original: str = "–") -> Claim:
    """Claim on the wall time of run b (``runs[1]``) against run a: "longer" or "same",
    from their isolated timings (:mod:`rlstudy.timing`'s frame, this claim's rows: side,
    repeat, wall_s, episodes, n_seeds, load_before); ``steps``: the whole runs' seed-steps,
    for context."""
    r, timings = _wall_time_facts(times, claim, steps)
    return _claim(cid, section, text, r, wall_time_words(r, timings, labels, claim), runs,
                  original)


def timed_alone(claims: Sequence[Claim]) -> bool:
    """Whether some wall-time claim of ``claims`` is judged on isolated timings."""
    return any(c.id.endswith("/wall-time") and c.result.unit == "repeats" for c in claims)


def _learned(la: np.ndarray, lb: np.ndarray) -> Learned:
    """The seeds that learn on each side, with Wilson's intervals and Fisher's p."""
    ka, kb = int(la.sum()), int(lb.sum())
    wa, wb = wilson(ka, la.size), wilson(kb, lb.size)
    return Learned(Share(ka, la.size, wa.low, wa.high), Share(kb, lb.size, wb.low, wb.high),
                   fisher_p(ka, la.size, kb, lb.size))


def _values_facts(a: np.ndarray, b: np.ndarray, learned: tuple[np.ndarray, np.ndarray],
                  what: str) -> tuple[Result, Learned | None]:
    """The test of 'a lower than b' and, on a mixture, the seeds that learn."""
    la, lb = (np.asarray(x, bool) for x in learned)
    mixture = not (la.all() and lb.all())
    r = plan.lower(a, b, mixture, what)
    return r, _learned(la, lb) if mixture else None


def values_claim(cid: str, section: str, text: str, a: np.ndarray, b: np.ndarray,
                 learned: tuple[np.ndarray, np.ndarray], labels: tuple[str, str],
                 runs: Sequence[str], what: str = "regret", fmt: Fmt = fmt_regret,
                 original: str = "–") -> Claim:
    """Claim 'a has lower ``what`` than b': per-seed values a[S_a], b[S_b]; learned: which
    seeds learn, per side ([S] bool; a seed that never learns makes the side a mixture)."""
    r, shares = _values_facts(a, b, learned, what)
    words = values_words(r, labels, what, fmt, shares)
    scale = abs(r.numbers["mean b"]) or 1.0
    effect = Interval(-r.estimate / scale, -r.high / scale, -r.low / scale)
    return _claim(cid, section, text, r, words, runs, original,
                  poi=probability_of_improvement(a, b), effect=effect)


def spread_claim(cid: str, section: str, text: str, a: np.ndarray, b: np.ndarray,
                 labels: tuple[str, str], claim: str, runs: Sequence[str],
                 original: str = "–") -> Claim:
    """Claim 'a varies less than b' (``claim`` "lower") or 'about equally' ("same"),
    per-seed regrets a[S_a], b[S_b]; Brown–Forsythe."""
    r = plan.spread(a, b, "lower" if claim == "lower" else "same")
    effect = Interval(1 - r.estimate, math.nan, math.nan) if claim == "lower" else None
    return _claim(cid, section, text, r, spread_words(r, labels), runs, original,
                  effect=effect)


def band_claim(cid: str, section: str, text: str, a: np.ndarray, b: np.ndarray,
               labels: tuple[str, str], claim: Literal["much lower", "same"],
               runs: Sequence[str], original: str = "–") -> Claim:
    """Claim on the width of the ±1 std curve band the original drew: run a's much narrower
    than run b's ("much lower") or about as wide ("same"); a[S_a, E], b[S_b, E] returns
    over the same episodes; :func:`plan.band`."""
    r = plan.band(a, b, claim)
    effect = Interval(1 - r.estimate, 1 - r.high, 1 - r.low) if claim == "much lower" else None
    return _claim(cid, section, text, r, band_words(r, labels), runs, original, effect=effect)


def first_reaching(matrix: np.ndarray, threshold: float, window: int
                   ) -> tuple[np.ndarray, np.ndarray]:
    """Per seed, the first episode whose trailing ``window``-episode mean return reaches
    ``threshold``, and whether it does: [S, E] -> (times[S], reached[S]); a seed that never
    does is censored at the run's length E."""
    m = np.asarray(matrix, np.float64)
    first = first_solved_episode(m, threshold, window).astype(np.float64)
    reached = first >= 0
    first[~reached] = m.shape[1]
    return first, reached


def converged_at(matrix: np.ndarray, span: float, window: int = 100) -> np.ndarray:
    """Per seed, the first episode whose trailing ``window``-episode mean return comes within
    5% of the return's ``span`` of that seed's final level (its last ``window`` episodes'
    mean): where its curve levels off. [S, E] -> [S]."""
    m = np.asarray(matrix, np.float64)
    w = min(window, m.shape[1])
    return np.array([first_reaching(row[None], row[-w:].mean() - 0.05 * span, w)[0][0]
                     for row in m])


def _sooner_facts(mat_a: np.ndarray, mat_b: np.ndarray, threshold: float, window: int
                  ) -> tuple[Result, tuple[Share, Share]]:
    """The log-rank test of 'a reaches ``threshold`` sooner' and the seeds that reach it."""
    (ta, ra), (tb, rb) = first_reaching(mat_a, threshold, window), \
        first_reaching(mat_b, threshold, window)
    horizon = float(min(np.shape(mat_a)[1], np.shape(mat_b)[1]))
    r = plan.sooner(ta, ra, tb, rb, horizon)
    return r, (Share(int(ra.sum()), ra.size), Share(int(rb.sum()), rb.size))


def sooner_claim(cid: str, section: str, text: str, mat_a: np.ndarray, mat_b: np.ndarray,
                 labels: tuple[str, str], threshold: float, window: int, runs: Sequence[str],
                 original: str = "–") -> Claim:
    """Claim 'a converges sooner than b': first episode of a trailing ``window``-episode
    mean return at ``threshold``, censored at the run's length; log-rank. mat_*: [S, E]."""
    r, reached = _sooner_facts(mat_a, mat_b, threshold, window)
    return _claim(cid, section, text, r, sooner_words(r, labels, threshold, window, reached),
                  runs, original)


def both(parts: Sequence[Result]) -> Result:
    """One result for 'both groups ...': confirmed (or equivalent) when every part is, with
    the largest p (an intersection-union test); refuted when a part is, Bonferroni over the
    parts; else inconclusive. Its estimate is the part with the largest p (the weakest)."""
    outcomes = [r.outcome for r in parts]
    ps = [r.p for r in parts]
    finite = [p for p in ps if math.isfinite(p)]
    weakest = max(parts, key=lambda r: r.p if math.isfinite(r.p) else -1.0)
    p: float
    out: Outcome
    if all(o == outcomes[0] for o in outcomes) and outcomes[0] in ("confirmed", "equivalent"):
        p, out = (max(finite) if len(finite) == len(ps) else math.nan), outcomes[0]
    elif "refuted" in outcomes:
        ref = [r for r in parts if r.outcome == "refuted"]
        weakest = ref[0]
        p = min(1.0, len(parts) * min(r.p for r in ref)) if all(
            math.isfinite(r.p) for r in ref) else math.nan
        out = "refuted" if not math.isfinite(p) or p < plan.ALPHA else "inconclusive"
    else:
        p, out = (max(finite) if finite else math.nan), "inconclusive"
    reason = "" if out != "inconclusive" else "; ".join(r.reason for r in parts if r.reason)
    return replace(weakest, p=p, outcome=out, reason=reason or weakest.reason)


def _about_facts(values: Mapping[str, np.ndarray], target: float,
                 limits: tuple[float, float] | None
                 ) -> tuple[Result, dict[str, Result], tuple[float, float]]:
    """Each group's TOST about ``target``, their intersection and the band of 'about'."""
    parts = {k: plan.about_mean(v, target, limits) for k, v in values.items()}
    lo, hi = sorted((target * (1 - plan.ABOUT), target * (1 + plan.ABOUT)))
    return both(list(parts.values())), parts, (lo, hi)


def about_claim(cid: str, section: str, text: str, values: Mapping[str, np.ndarray],
                target: float, what: str, fmt: Fmt, runs: Sequence[str], original: str = "–",
                limits: tuple[float, float] | None = None) -> Claim:
    """Claim 'each group's mean is about ``target``' (±25%; label -> values[S])."""
    r, parts, band = _about_facts(values, target, limits)
    return _claim(cid, section, text, r, about_words(parts, what, fmt, target, band), runs,
                  original)


def _time_facts(mat: np.ndarray, threshold: float, window: int, target: float
                ) -> tuple[Result, Share]:
    """The Kaplan–Meier median's check against ``target`` and the seeds that reach it."""
    t, reached = first_reaching(mat, threshold, window)
    r = plan.about_time(t, reached, target, float(np.shape(mat)[1]))
    return r, Share(int(reached.sum()), reached.size)


def time_claim(cid: str, section: str, text: str, mat: np.ndarray, label: str,
               threshold: float, window: int, target: float, runs: Sequence[str],
               original: str = "–") -> Claim:
    """Claim 'reaches ``threshold`` by about episode ``target``': the Kaplan–Meier median
    of the first episode of a trailing ``window``-episode mean there. mat: [S, E]."""
    r, reached = _time_facts(mat, threshold, window, target)
    return _claim(cid, section, text, r,
                  time_words(r, label, threshold, window, target, reached), runs, original)


def _solved_facts(finals: Mapping[str, np.ndarray], learned: Mapping[str, np.ndarray],
                  bar: float, limits: tuple[float, float] | None
                  ) -> tuple[Result, dict[str, Result]]:
    """Each group's check against ``bar`` and their intersection."""
    parts = {k: plan.above(v, bar, not np.asarray(learned[k], bool).all(), limits)
             for k, v in finals.items()}
    return both(list(parts.values())), parts


def solved_claim(cid: str, section: str, text: str, finals: Mapping[str, np.ndarray],
                 learned: Mapping[str, np.ndarray], bar: float, fmt: Fmt, runs: Sequence[str],
                 original: str = "–", limits: tuple[float, float] | None = None) -> Claim:
    """Claim 'every group solves the env': label -> per-seed last-100 mean returns [S]; a
    group with a seed that never learns is judged on the fraction of its seeds that clear
    the bar (Wilson), else on its mean (t)."""
    r, parts = _solved_facts(finals, learned, bar, limits)
    return _claim(cid, section, text, r, solved_words(parts, bar, fmt), runs, original)


def contrast_claim(cid: str, section: str, text: str, r: Result, labels: tuple[str, str],
                   runs: Sequence[str], detail: str, original: str = "–") -> Claim:
    """Claim 'a lower than b across rows', from :func:`plan.ratio_contrast`; ``detail``:
    what the per-row or per-factor contrasts add (e.g. that the effect depends on a factor)."""
    effect = Interval(1 - r.estimate, 1 - r.high, 1 - r.low)
    return _claim(cid, section, text, r, contrast_words(r, labels, detail), runs, original,
                  effect=effect)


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


def _smoothness_facts(few: Mapping[str, np.ndarray], many: Mapping[str, np.ndarray]
                      ) -> tuple[Result, tuple[Smoothness, ...]] | None:
    """Per label, the many-seed curve's roughness against its few-seed subsets' and the
    outcome over the labels; None without a label that has both runs."""
    outs: list[Outcome] = []
    parts = []
    for k in [k for k in few if k in many]:
        f, m = np.asarray(few[k], np.float64), np.asarray(many[k], np.float64)
        if f.shape[0] >= m.shape[0]:
            continue
        low, high = np.quantile(_subset_roughness(m, f.shape[0]), [0.025, 0.975])
        rm = roughness(m)
        outs.append("confirmed" if rm < low else "refuted" if rm > high else "inconclusive")
        parts.append(Smoothness(k, rm, m.shape[0], f.shape[0], float(low), float(high)))
    if not parts:
        return None
    out: Outcome = ("confirmed" if all(o == "confirmed" for o in outs) else
                    "refuted" if "refuted" in outs else "inconclusive")
    return plan.no_test("roughness of the mean curve", "against random seed subsets", out,
                        "" if out != "inconclusive" else "inside its subsets' range",
                        (0, 0)), tuple(parts)


def smoother_with_more_seeds(cid: str, section: str, text: str, few: Mapping[str, np.ndarray],
                             many: Mapping[str, np.ndarray], runs: Sequence[str],
                             original: str = "–") -> Claim:
    """Claim 'averaging over more seeds gives a smoother mean curve' (label -> [S, E]): per
    label, the many-seed mean curve's roughness against the central 95% of its own k-seed
    subsets' (k: the few-seed run's seeds); below it confirmed, above refuted. No p-value:
    a comparison with the spread of its own subsets, not a test."""
    facts = _smoothness_facts(few, many)
    if facts is None:
        return missing_claim(cid, section, text, "a few-seed and a many-seed run", original)
    r, parts = facts
    return _claim(cid, section, text, r, smoother_words(parts), runs, original)


def with_holm(claims: list[Claim]) -> list[Claim]:
    """The claims with Holm's adjustment over every one with a p-value: ``p_holm`` and the
    headline ``verdict`` (:func:`plan.adjust`)."""
    p_holm, heads = plan.adjust([c.result for c in claims])
    m = max(1, sum(math.isfinite(c.result.p) for c in claims))
    return [replace(c, verdict=h, p_holm=float(q), level=plan.ALPHA / m)
            for c, h, q in zip(claims, heads, p_holm)]


def claims_table(claims: list[Claim]) -> pd.DataFrame:
    """One line per claim: claim, what the original says, our estimate [95% CI], test,
    p (Holm-adjusted beside), the headline verdict and the unadjusted one."""
    return pd.DataFrame({
        "Claim": [c.text for c in claims],
        "The original": [c.original for c in claims],
        "Our estimate [95% CI]": [c.estimate for c in claims],
        "Test": [c.result.test for c in claims],
        "p / Holm": [f"{fmt_p(c.p_value)} / {fmt_p(c.p_holm)}" if math.isfinite(c.p_value)
                     else "none" for c in claims],
        "Verdict": [c.verdict for c in claims],
        "Unadjusted": [c.raw for c in claims],
    })
