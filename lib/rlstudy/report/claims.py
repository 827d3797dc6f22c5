"""Claims: each check of :mod:`rlstudy.report.checks` takes plain numbers (per-seed values
[S], censored first-reaching times [S], per-seed log values of table rows [N]) and returns a
:class:`Claim`: the original's statement, what its own tables say, the analysis plan's
:class:`~rlstudy.report.plan.Result` (computed once) and one sentence read from it. The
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
from rlstudy.report.plan import Kind, Outcome, Result
from rlstudy.report.text import fmt_bar, fmt_p, fmt_regret, interval_text
from rlstudy.stats import Interval, fisher_p, probability_of_improvement, wilson

__all__ = ["Claim", "Fmt", "missing_claim", "values_claim", "spread_claim", "sooner_claim",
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
        return plan.with_reason(self.result, self.verdict, self.p_holm)


def _claim(cid: str, section: str, text: str, r: Result, sentence: str, runs: Sequence[str],
           estimate: str, original: str, **extra: Any) -> Claim:
    return Claim(cid, section, text, r, sentence, tuple(runs), estimate, original,
                 verdict=r.outcome, **extra)


def missing_claim(cid: str, section: str, text: str, what: str, original: str = "–") -> Claim:
    """A claim whose runs are missing: inconclusive, awaiting its runs."""
    r = plan.no_test("–", "–", "inconclusive", f"awaiting its runs: {what}", (0, 0))
    return _claim(cid, section, text, r, f"Cannot be checked: {what}.", (), "–", original,
                  awaiting=what)


def untestable_claim(cid: str, section: str, text: str, why: str, runs: Sequence[str],
                     original: str = "–") -> Claim:
    """A claim these runs cannot test (e.g. wall time taken on a shared machine)."""
    r = plan.no_test("–", "none", "inconclusive", f"not testable from these runs: {why}",
                     (0, 0))
    return _claim(cid, section, text, r, f"Not testable from these runs: {why}.", runs, "–",
                  original)


def wall_time_claim(cid: str, section: str, text: str, times: pd.DataFrame,
                    labels: tuple[str, str], runs: tuple[str, str],
                    claim: Literal["longer", "same"],
                    steps: tuple[float, float], original: str = "–") -> Claim:
    """Claim on the wall time of run b (``runs[1]``) against run a: "longer" or "same",
    from their isolated timings (:mod:`rlstudy.timing`'s frame, this claim's rows: side,
    repeat, wall_s, episodes, n_seeds, load_before); ``steps``: the whole runs' seed-steps,
    for context."""
    side = {k: g.sort_values("repeat") for k, g in times.groupby("side")}
    a, b = side["a"]["wall_s"].to_numpy(float), side["b"]["wall_s"].to_numpy(float)
    r = plan.wall_time(a, b, claim)
    band = f"{1 / (1 + plan.NEGLIGIBLE):.2f}–{1 + plan.NEGLIGIBLE:.2f}"
    first = side["a"].iloc[0]
    load = float(times["load_before"].max())
    ratio = estimate_text(r, lambda x: f"{x:.2f}")
    sentence = (f"Timed alone, one run at a time ({a.size} alternating repeats of the first "
                f"{int(first['episodes'])} episodes, all {int(first['n_seeds'])} seeds; the "
                f"load average before each at most {load:.1f}, the timing itself about 1 of it"
                f"): {labels[0]} {np.median(a):.1f} s "
                f"(median; {a.min():.1f}–{a.max():.1f}), {labels[1]} {np.median(b):.1f} s "
                f"({b.min():.1f}–{b.max():.1f}); {labels[1]} / {labels[0]} {ratio} "
                + (f"('about the same': {band})" if claim == "same" else
                   f"({band} counts as negligible)") + ". The whole runs took "
                f"{steps[1] / steps[0]:.2f}× the seed-steps.")
    return _claim(cid, section, text, r, sentence, runs, f"{labels[1]} / {labels[0]} {ratio}",
                  original)


def timed_alone(claims: Sequence[Claim]) -> bool:
    """Whether some wall-time claim of ``claims`` is judged on isolated timings."""
    return any(c.id.endswith("/wall-time") and c.result.unit == "repeats" for c in claims)


def estimate_text(r: Result, fmt: Fmt) -> str:
    """'12.3k [4.5k, 20.1k]', a point alone without an interval, '†' on a clipped one."""
    if not math.isfinite(r.estimate) and not math.isfinite(r.low):
        return "–"
    if not (math.isfinite(r.low) and math.isfinite(r.high)):
        return fmt(r.estimate) if math.isfinite(r.estimate) else "–"
    return (f"{fmt(r.estimate)} [{fmt(r.low)}, {fmt(r.high)}]" if not math.isfinite(r.estimate)
            else interval_text(Interval(r.estimate, r.low, r.high), fmt)) + \
        (" †" if r.clipped else "")


def _learned_text(label_a: str, la: np.ndarray, label_b: str, lb: np.ndarray) -> str:
    """'seeds that learn: a 15 of 20 [0.53, 0.89], b 16 of 20 [...], Fisher p 1.0'."""
    ka, kb = int(la.sum()), int(lb.sum())
    wa, wb = wilson(ka, la.size), wilson(kb, lb.size)
    return (f"seeds that learn: {label_a} {ka} of {la.size} [{wa.low:.2f}, {wa.high:.2f}], "
            f"{label_b} {kb} of {lb.size} [{wb.low:.2f}, {wb.high:.2f}], Fisher p "
            f"{fmt_p(fisher_p(ka, la.size, kb, lb.size))}")


def values_claim(cid: str, section: str, text: str, a: np.ndarray, b: np.ndarray,
                 learned: tuple[np.ndarray, np.ndarray], labels: tuple[str, str],
                 runs: Sequence[str], what: str = "regret", fmt: Fmt = fmt_regret,
                 original: str = "–") -> Claim:
    """Claim 'a has lower ``what`` than b': per-seed values a[S_a], b[S_b]; learned: which
    seeds learn, per side ([S] bool; a seed that never learns makes the side a mixture)."""
    la, lb = (np.asarray(x, bool) for x in learned)
    mixture = not (la.all() and lb.all())
    r = plan.lower(a, b, mixture, what)
    (na, nb), (ma, mb) = labels, (r.numbers["mean a"], r.numbers["mean b"])
    said = {"confirmed": f"{na} lower", "refuted": f"{nb} lower",
            "equivalent": "no difference beyond ±10%", "inconclusive": "undecided"}[r.outcome]
    sentence = (f"{na} {fmt(ma)} vs {nb} {fmt(mb)} mean {what} ({r.n_a} vs {r.n_b} seeds, "
                f"{r.test}): {said}")
    sentence += f"; {_learned_text(na, la, nb, lb)}." if mixture else "."
    scale = abs(mb) or 1.0
    effect = Interval(-r.estimate / scale, -r.high / scale, -r.low / scale)
    return _claim(cid, section, text, r, sentence, runs,
                  f"{estimate_text(r, fmt)} ({na} − {nb})", original,
                  poi=probability_of_improvement(a, b), effect=effect)


def spread_claim(cid: str, section: str, text: str, a: np.ndarray, b: np.ndarray,
                 labels: tuple[str, str], claim: str, runs: Sequence[str],
                 original: str = "–") -> Claim:
    """Claim 'a varies less than b' (``claim`` "lower") or 'about equally' ("same"),
    per-seed regrets a[S_a], b[S_b]; Brown–Forsythe."""
    r = plan.spread(a, b, "lower" if claim == "lower" else "same")
    sentence = (f"Spread of the per-seed regret (mean absolute deviation from the median) "
                f"{labels[0]} / {labels[1]} = {r.estimate:.2f} ({r.n_a} vs {r.n_b} seeds, "
                f"Brown–Forsythe p {fmt_p(r.p)}).")
    effect = Interval(1 - r.estimate, math.nan, math.nan) if claim == "lower" else None
    return _claim(cid, section, text, r, sentence, runs, f"{r.estimate:.2f} (ratio)", original,
                  effect=effect)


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


def sooner_claim(cid: str, section: str, text: str, mat_a: np.ndarray, mat_b: np.ndarray,
                 labels: tuple[str, str], threshold: float, window: int, runs: Sequence[str],
                 original: str = "–") -> Claim:
    """Claim 'a converges sooner than b': first episode of a trailing ``window``-episode
    mean return at ``threshold``, censored at the run's length; log-rank. mat_*: [S, E]."""
    (ta, ra), (tb, rb) = first_reaching(mat_a, threshold, window), \
        first_reaching(mat_b, threshold, window)
    horizon = float(min(np.shape(mat_a)[1], np.shape(mat_b)[1]))
    r = plan.sooner(ta, ra, tb, rb, horizon)
    med = [("not reached by half" if not math.isfinite(r.numbers[k]) else
            f"{r.numbers[k]:,.0f}") for k in ("median a", "median b")]
    sentence = (f"Median first episode with a {window}-episode mean ≥ {fmt_bar(threshold)} "
                f"(Kaplan–Meier): {labels[0]} {med[0]}, {labels[1]} {med[1]}; seeds that "
                f"reach it: {int(ra.sum())} of {ra.size} and {int(rb.sum())} of {rb.size} "
                f"(log-rank p {fmt_p(r.p)}); episodes count from 0, so the earliest possible "
                f"is {window - 1}, the first with {window} episodes behind it.")
    return _claim(cid, section, text, r, sentence, runs,
                  f"{labels[0]} {med[0]} vs {labels[1]} {med[1]}", original)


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


def _parts_text(parts: Mapping[str, Result], fmt: Fmt) -> str:
    return "; ".join(f"{k} {estimate_text(r, fmt)}" for k, r in parts.items())


def about_claim(cid: str, section: str, text: str, values: Mapping[str, np.ndarray],
                target: float, what: str, fmt: Fmt, runs: Sequence[str], original: str = "–",
                limits: tuple[float, float] | None = None) -> Claim:
    """Claim 'each group's mean is about ``target``' (±25%; label -> values[S])."""
    parts = {k: plan.about_mean(v, target, limits) for k, v in values.items()}
    r = both(list(parts.values()))
    lo, hi = sorted((target * (1 - plan.ABOUT), target * (1 + plan.ABOUT)))
    sentence = (f"Mean {what}: {_parts_text(parts, fmt)}; 'about {fmt_bar(target)}' is "
                f"{fmt_bar(lo)}–{fmt_bar(hi)} (TOST).")
    return _claim(cid, section, text, r, sentence, runs, _parts_text(parts, fmt), original)


def time_claim(cid: str, section: str, text: str, mat: np.ndarray, label: str,
               threshold: float, window: int, target: float, runs: Sequence[str],
               original: str = "–") -> Claim:
    """Claim 'reaches ``threshold`` by about episode ``target``': the Kaplan–Meier median
    of the first episode of a trailing ``window``-episode mean there. mat: [S, E]."""
    t, reached = first_reaching(mat, threshold, window)
    r = plan.about_time(t, reached, target, float(np.shape(mat)[1]))
    lo, hi = r.numbers["low edge"], r.numbers["high edge"]
    sentence = (f"Median first episode with a {window}-episode mean ≥ {fmt_bar(threshold)} "
                f"(Kaplan–Meier, {int(reached.sum())} of {reached.size} seeds reach it): "
                f"{label} {estimate_text(r, _episodes)}; 'about {target:.0f}' is "
                f"{lo:.0f}–{hi:.0f}" + ("; † the interval's upper end lies past the run"
                                        if r.clipped else "")
                + f"; the earliest possible is episode {window - 1} (counted from 0).")
    return _claim(cid, section, text, r, sentence, runs,
                  f"{label} {estimate_text(r, _episodes)}", original)


def _episodes(x: float) -> str:
    return f"{x:,.0f}" if math.isfinite(x) else "past the run"


def solved_claim(cid: str, section: str, text: str, finals: Mapping[str, np.ndarray],
                 learned: Mapping[str, np.ndarray], bar: float, fmt: Fmt, runs: Sequence[str],
                 original: str = "–", limits: tuple[float, float] | None = None) -> Claim:
    """Claim 'every group solves the env': label -> per-seed last-100 mean returns [S]; a
    group with a seed that never learns is judged on the fraction of its seeds that clear
    the bar (Wilson), else on its mean (t)."""
    parts = {k: plan.above(v, bar, not np.asarray(learned[k], bool).all(), limits)
             for k, v in finals.items()}
    r = both(list(parts.values()))
    said = "; ".join(
        f"{k} {int(p.numbers['cleared'])} of {p.n_a} seeds clear it "
        f"[{p.low:.2f}, {p.high:.2f}]" if "cleared" in p.numbers
        else f"{k} mean {estimate_text(p, fmt)}" for k, p in parts.items())
    sentence = f"Last-100 training mean against the bar {fmt_bar(bar)}: {said}."
    return _claim(cid, section, text, r, sentence, runs, said, original)


def contrast_claim(cid: str, section: str, text: str, r: Result, labels: tuple[str, str],
                   runs: Sequence[str], detail: str, original: str = "–") -> Claim:
    """Claim 'a lower than b across rows', from :func:`plan.ratio_contrast`; ``detail``:
    what the per-row or per-factor contrasts add (e.g. that the effect depends on a factor)."""
    sentence = (f"{labels[0]} / {labels[1]} regret, ratio of geometric means over the rows: "
                f"{estimate_text(r, _ratio)} (one regression, row as stratum, p "
                f"{fmt_p(r.p)})" + (f"; {detail}" if detail else "") + ".")
    effect = Interval(1 - r.estimate, 1 - r.high, 1 - r.low)
    return _claim(cid, section, text, r, sentence, runs, f"{estimate_text(r, _ratio)} (ratio)",
                  original, effect=effect)


def _ratio(x: float) -> str:
    return f"{x:.2f}"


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


def smoother_with_more_seeds(cid: str, section: str, text: str, few: Mapping[str, np.ndarray],
                             many: Mapping[str, np.ndarray], runs: Sequence[str],
                             original: str = "–") -> Claim:
    """Claim 'averaging over more seeds gives a smoother mean curve' (label -> [S, E]): per
    label, the many-seed mean curve's roughness against the central 95% of its own k-seed
    subsets' (k: the few-seed run's seeds); below it confirmed, above refuted. No p-value:
    a comparison with the spread of its own subsets, not a test."""
    outs: list[Outcome] = []
    parts = []
    for k in [k for k in few if k in many]:
        f, m = np.asarray(few[k], np.float64), np.asarray(many[k], np.float64)
        if f.shape[0] >= m.shape[0]:
            continue
        low, high = np.quantile(_subset_roughness(m, f.shape[0]), [0.025, 0.975])
        rm = roughness(m)
        outs.append("confirmed" if rm < low else "refuted" if rm > high else "inconclusive")
        parts.append(f"{k}: {rm:.2f} with {m.shape[0]} seeds, {f.shape[0]}-seed means "
                     f"{low:.2f}–{high:.2f}")
    if not parts:
        return missing_claim(cid, section, text, "a few-seed and a many-seed run", original)
    out: Outcome = ("confirmed" if all(o == "confirmed" for o in outs) else
                    "refuted" if "refuted" in outs else "inconclusive")
    r = plan.no_test("roughness of the mean curve", "against random seed subsets", out,
                     "" if out != "inconclusive" else "inside its subsets' range", (0, 0))
    body = "; ".join(parts)
    return _claim(cid, section, text, r, f"Mean episode-to-episode change of the mean curve: "
                  f"{body}.", runs, body, original)


def with_holm(claims: list[Claim]) -> list[Claim]:
    """The claims with Holm's adjustment over every one with a p-value: ``p_holm`` and the
    headline ``verdict`` (:func:`plan.adjust`)."""
    p_holm, heads = plan.adjust([c.result for c in claims])
    return [replace(c, verdict=h, p_holm=float(q)) for c, h, q in zip(claims, heads, p_holm)]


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
