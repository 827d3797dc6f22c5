"""The report's analysis plan: how every claim of the original is decided, in one place.

A check turns per-seed numbers into a :class:`Result` (the quantity, its test, estimate,
95% interval, p-value and the unadjusted outcome); :func:`adjust` applies Holm over every
check with a p-value and gives the headline outcome; :func:`reading` reads a claim's pair of
outcomes (our corrected code, the replica of the original's). Five outcomes:

- *confirmed*: the test rejects "no effect" and the effect lies on the side claimed;
- *refuted*: it rejects and the effect lies on the other side (for an "about" claim: the
  quantity lies outside the stated margin);
- *equivalent*: TOST shows the quantity inside the stated margin (an "about" claim holds;
  a directional claim's effect is negligible);
- *inconclusive*: none of these, with what it would need;
- *depends*: a claim "in general" whose effect goes one way at one level of another factor
  and the other way at another (the verdict at each level in its sentence).

The null hypotheses of a directional test ("no effect") and of TOST ("at least the margin")
cannot both be true, so each check reports the one p-value that decides it (the smaller
when neither does), and a false decision has at most 5% chance per check before Holm.

Tests fit the data's shape, by a rule fixed before looking at outcomes: where a side has a
seed that never learns (store.never_learned) its values are a mixture, and the check uses
a test valid on any shape (a permutation test; the fraction of seeds with Wilson's interval);
first-reaching times are censored at the run's length (Kaplan–Meier, log-rank); spreads use
Brown–Forsythe; an interval cut at the possible values is marked and decides nothing.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Literal

import numpy as np
from scipy import stats as sp_stats

from rlstudy import stats as st

__all__ = ["Outcome", "OUTCOMES", "Kind", "ALPHA", "UNTIMED", "NEGLIGIBLE", "ABOUT",
           "MIN_SPREAD_SEEDS", "Result", "decide", "seeds_needed", "seeds_for", "needed",
           "POWER", "lower", "spread", "sooner",
           "band", "band_width", "BAND_DRAWS",
           "about_mean", "about_time", "above", "ratio_contrast", "wall_time", "no_test",
           "adjust",
           "supports", "reading", "READINGS", "with_reason", "mark", "plan_text"]

#: "depends": a claim "in general" whose effect goes one way at some level of another factor
#: and the other way at another (the verdict at each level is in its sentence)
Outcome = Literal["confirmed", "refuted", "equivalent", "inconclusive", "depends"]
OUTCOMES: tuple[Outcome, ...] = ("confirmed", "refuted", "equivalent", "inconclusive",
                                 "depends")
#: "a lower than b" / "about x", "about the same" / "a slightly lower than b" (a negligible
#: difference of either sign does not contradict "slightly": equivalent supports it)
Kind = Literal["directional", "same", "slightly"]

ALPHA = 0.05  # every test's level; Holm's family-wise error over all checks
#: Why a committed run's own wall time decides no claim (without isolated timings).
UNTIMED = "each run was timed once, while two runs shared a 2-core machine"
NEGLIGIBLE = 0.10  # a difference within ±10% of the other side's mean is negligible
ABOUT = 0.25  # "about x": within ±25% of x (read off a figure)
MIN_SPREAD_SEEDS = 10  # Brown–Forsythe holds its level from 10 seeds a side (simulated)
_POWER_Z = float(sp_stats.norm.ppf(1 - ALPHA / 2) + sp_stats.norm.ppf(0.8))


@dataclass(frozen=True)
class Result:
    """One check: ``estimate`` with its 95% interval [low, high] (nan: none), ``clipped``
    when that interval was cut at the values the quantity can take, the test's two-sided
    ``p`` (nan: none, ``reason`` says why), the unadjusted ``outcome`` and, when it is
    inconclusive, ``reason``: what it would need. ``numbers``: values for the sentences."""

    quantity: str
    test: str
    estimate: float
    low: float
    high: float
    p: float
    outcome: Outcome
    n_a: int
    n_b: int = 0
    kind: Kind = "directional"
    clipped: bool = False
    reason: str = ""
    numbers: Mapping[str, float] = field(default_factory=dict)
    unit: str = "seeds a side"  # what more of would decide it (timings: "repeats")
    one_sided: bool = False  # ``p`` is a one-sided test's (TOST's), not a two-sided one


def decide(kind: Kind, on_claimed_side: bool, p_diff: float, p_equiv: float
           ) -> tuple[Outcome, float]:
    """(outcome, the p-value that decides it): ``p_diff`` tests "no effect" (directional)
    or "inside the margin" (an "about" claim: rejecting it refutes), ``p_equiv`` is TOST's
    (rejecting "outside the margin" shows equivalence)."""
    def sig(p: float) -> bool:
        return math.isfinite(p) and p < ALPHA

    if sig(p_diff):
        return ("confirmed" if on_claimed_side else "refuted") if kind == "directional" \
            else "refuted", p_diff
    if sig(p_equiv):
        return "equivalent", p_equiv
    ps = [p for p in (p_diff, p_equiv) if math.isfinite(p)]
    return "inconclusive", min(ps) if ps else math.nan


#: the power a "would need" aims at
POWER = 0.8


def seeds_for(p: float, n: int, level: float = ALPHA, one_sided: bool = False
              ) -> int | None:
    """The seeds per side (or repeats) at which the effect a test saw at ``n`` with p-value
    ``p`` would be decided at ``level`` with :data:`POWER` (a test whose z grows with the
    square root of the seeds: the observed effect and spread taken as true): n ·
    ((z_{level/2} + z_power) / z_observed)², z_observed from the two-sided ``p`` (or the
    one-sided, TOST's). None where ``p`` shows no effect to scale."""
    if not (math.isfinite(p) and 0 < p < 1) or n < 2:
        return None
    z = float(sp_stats.norm.isf(p if one_sided else p / 2))
    if z <= 0.05:
        return None
    target = float(sp_stats.norm.isf(level / 2) + sp_stats.norm.ppf(POWER))
    return max(n + 1, int(math.ceil(n * (target / z) ** 2)))


def seeds_needed(p: float, n: int, unit: str = "seeds a side", level: float = ALPHA,
                 one_sided: bool = False) -> str:
    """'about 40 seeds a side' (:func:`seeds_for`; another ``unit``: 'repeats')."""
    what = unit.split()[0]
    need = seeds_for(p, n, level, one_sided)
    if need is None:
        return f"more {what}" if not (math.isfinite(p) and 0 < p < 1) or n < 2 else \
            f"far more {what} (no effect is visible)"
    return f"about {need:,} {unit}" if need <= 2000 else f"more than 2,000 {unit}"


def _result(quantity: str, test: str, t: st.Test, kind: Kind, side: bool, p_diff: float,
            p_eq: float, n: tuple[int, int], **extra: object) -> Result:
    outcome, p = decide(kind, side, p_diff, p_eq)
    reason = str(extra.pop("reason", ""))
    unit = str(extra.get("unit", "seeds a side"))
    one_sided = math.isfinite(p_eq) and p == p_eq and outcome != "refuted"
    if outcome == "inconclusive" and not reason:
        reason = (f"would need "
                  f"{seeds_needed(p, min(n[0], n[1]) if n[1] else n[0], unit, ALPHA, one_sided)}")
    return Result(quantity, test, t.estimate, t.low, t.high, p, outcome, n[0], n[1], kind,
                  reason=reason, one_sided=one_sided, **extra)  # type: ignore[arg-type]


def lower(a: np.ndarray, b: np.ndarray, mixture: bool, quantity: str = "regret") -> Result:
    """Claim: mean a < mean b, a[S_a], b[S_b] per-seed values. Estimate a - b with Welch's
    95% interval. Decided by Welch's test and TOST at ±10% of b's mean; on a ``mixture``
    (a seed that never learns) by a permutation test, and equivalence is not tested."""
    a, b = np.asarray(a, np.float64), np.asarray(b, np.float64)
    w = st.welch_test(a, b)
    nums = {"mean a": float(a.mean()), "mean b": float(b.mean())}
    if mixture:
        return _result(f"difference of mean {quantity}", "permutation test (mixture)", w,
                       "directional", w.estimate < 0, st.permutation_diff(a, b), math.nan,
                       (a.size, b.size), numbers=nums)
    margin = NEGLIGIBLE * abs(float(b.mean()))
    return _result(f"difference of mean {quantity}", "Welch t-test, TOST ±10%", w,
                   "directional", w.estimate < 0, w.p, st.tost_ind(a, b, margin),
                   (a.size, b.size), numbers=nums)


def spread(a: np.ndarray, b: np.ndarray, claim: Literal["lower", "same"]) -> Result:
    """Claim: a varies less than b ("lower") or about as much ("same"), per-seed values.
    Estimate: the ratio of mean absolute deviations from the median; Brown–Forsythe's test
    (needs 10 seeds a side to hold its level). It can show a difference, never sameness."""
    a, b = np.asarray(a, np.float64), np.asarray(b, np.float64)
    t = st.brown_forsythe(a, b)
    n = (a.size, b.size)
    kind: Kind = "directional" if claim == "lower" else "same"
    q = "ratio of spreads (mean absolute deviation from the median)"
    if min(n) < MIN_SPREAD_SEEDS:
        return Result(q, "Brown–Forsythe", t.estimate, t.low, t.high, math.nan, "inconclusive",
                      *n, kind, reason=f"a spread test needs {MIN_SPREAD_SEEDS} seeds a side")
    extra = {} if claim == "lower" else {
        "reason": f"Brown–Forsythe can show a difference, not sameness; a difference this "
                  f"large would be shown at {seeds_needed(t.p, min(n))}"}
    return _result(q, "Brown–Forsythe", t, kind, t.estimate < 1, t.p, math.nan, n, **extra)


#: seed-bootstrap draws of a band-width ratio (fixed stream: the same runs, the same interval)
BAND_DRAWS = 4000


def band_width(matrix: np.ndarray) -> float:
    """The width of a ±1 std learning-curve band: the mean over episodes of the across-seed
    standard deviation of the return. [S, E] -> float."""
    return float(np.asarray(matrix, np.float64).std(axis=0, ddof=1).mean())


def band(a: np.ndarray, b: np.ndarray, claim: Literal["much lower", "same"],
         seed: int = 0) -> Result:
    """Claim on what the original drew, its ±1 std band across seeds: run a's band is much
    narrower than run b's ("much lower": a / b below 1 − 25%) or about as wide ("same":
    a / b within ±25%). a[S_a, E], b[S_b, E] returns over the same episodes. Estimate: the
    ratio of :func:`band_width`; its 95% interval and p from a seed bootstrap (seeds drawn
    with replacement within each run, :data:`BAND_DRAWS` draws): "much lower" the one-sided
    test of the ratio against 0.75 (two-sided p), "same" TOST at ±25% (equivalent), or the
    test against the nearer edge when the ratio lies outside (refuted)."""
    a, b = np.asarray(a, np.float64), np.asarray(b, np.float64)
    rng = np.random.default_rng(seed)
    ia = rng.integers(0, a.shape[0], (BAND_DRAWS, a.shape[0]))
    ib = rng.integers(0, b.shape[0], (BAND_DRAWS, b.shape[0]))

    def widths(m: np.ndarray, idx: np.ndarray) -> np.ndarray:  # [draws], in chunks
        return np.concatenate([m[i].std(axis=1, ddof=1).mean(axis=-1)
                               for i in np.array_split(idx, max(1, idx.size // 20_000))])

    with np.errstate(divide="ignore", invalid="ignore"):
        draws = widths(a, ia) / widths(b, ib)  # a draw of one seed repeated has width 0
    draws = np.where(np.isnan(draws), 1.0, draws)
    est = band_width(a) / band_width(b)
    lo, hi = (float(q) for q in np.quantile(draws, [0.025, 0.975]))
    t = st.Test(est, lo, hi, math.nan)

    def p_below(x: float) -> float:  # two-sided bootstrap p of "ratio = x"
        return float(min(1.0, 2 * min((draws >= x).mean(), (draws <= x).mean()) + 1 / BAND_DRAWS))

    n = (a.shape[0], b.shape[0])
    q = "ratio of band widths (mean across-seed std of the return), a / b"
    low_edge, high_edge = 1 - ABOUT, 1 + ABOUT
    if claim == "much lower":
        return _result(q, "seed bootstrap, against 0.75", t, "directional", est < low_edge,
                       p_below(low_edge), math.nan, n)
    near = high_edge if est > high_edge else low_edge if est < low_edge else math.nan
    p_out = p_below(near) if math.isfinite(near) else math.nan
    p_eq = float(max((draws <= low_edge).mean(), (draws >= high_edge).mean()) + 1 / BAND_DRAWS)
    return _result(q, "seed bootstrap, TOST ±25%", t, "same", True, p_out, min(1.0, p_eq), n)


def sooner(ta: np.ndarray, ra: np.ndarray, tb: np.ndarray, rb: np.ndarray, horizon: float
           ) -> Result:
    """Claim: a reaches a threshold sooner than b; times[S] censored at ``horizon`` where
    reached[S] is False. Log-rank test; estimate: the Kaplan–Meier medians' difference
    (nan, marked clipped, while a median lies past the horizon)."""
    ma, mb = st.km_median(ta, ra, horizon), st.km_median(tb, rb, horizon)
    z, p = st.logrank_test(ta, ra, tb, rb)
    d = ma.estimate - mb.estimate
    t = st.Test(d, math.nan, math.nan, p)
    nums = {"median a": ma.estimate, "median b": mb.estimate, "reached a": ma.reached,
            "reached b": mb.reached}
    if not math.isfinite(p):
        return Result("difference of median first episodes", "log-rank", d, math.nan,
                      math.nan, p, "inconclusive", len(ta), len(tb),
                      reason="no seed reaches the threshold", numbers=nums)
    return _result("difference of median first episodes (Kaplan–Meier)", "log-rank", t,
                   "directional", z > 0, p, math.nan, (len(ta), len(tb)),
                   clipped=not math.isfinite(d), numbers=nums)


def _band(target: float) -> tuple[float, float]:
    lo, hi = sorted((target * (1 - ABOUT), target * (1 + ABOUT)))
    return lo, hi


def about_mean(values: np.ndarray, target: float, limits: tuple[float, float] | None = None
               ) -> Result:
    """Claim: mean(values[S]) is about ``target`` (±25%). TOST inside the band
    (equivalent), or the t-test against the nearer edge (outside: refuted). An interval
    that runs past ``limits`` is cut there, marked, and decides nothing."""
    x = np.asarray(values, np.float64)
    lo, hi = _band(target)
    t = st.one_sample_test(x, 0.0)
    clipped = limits is not None and (t.low < limits[0] or t.high > limits[1])
    shown = st.Interval(t.estimate, t.low, t.high).clipped(limits)
    edge = hi if x.mean() > hi else lo if x.mean() < lo else math.nan
    p_out = st.one_sample_test(x, edge).p if math.isfinite(edge) else math.nan
    tt = st.Test(shown.estimate, shown.low, shown.high, math.nan)
    if clipped:
        return Result("mean", "t-test, TOST ±25%", shown.estimate, shown.low, shown.high,
                      math.nan, "inconclusive", x.size, 0, "same", True,
                      "its interval runs past the possible values: the t interval does not "
                      "fit these seeds", {"low edge": lo, "high edge": hi})
    return _result("mean", "t-test, TOST ±25%", tt, "same", True, p_out,
                   st.tost_mean(x, lo, hi), (x.size, 0), numbers={"low edge": lo,
                                                                  "high edge": hi})


def about_time(times: np.ndarray, reached: np.ndarray, target: float, horizon: float
               ) -> Result:
    """Claim: the median first episode reaching a threshold is about ``target`` (±25%);
    times[S] censored at ``horizon``. Kaplan–Meier median with its 95% interval: inside
    the band equivalent, wholly outside refuted; an upper end past the horizon is marked
    clipped and decides nothing. No p-value: the median's interval has no test here."""
    s = st.km_median(times, reached, horizon)
    lo, hi = _band(target)
    if not math.isfinite(s.low):
        outcome: Outcome = "inconclusive"
    elif s.low > hi or (s.high < lo and not s.censored_high):
        outcome = "refuted"
    elif s.low >= lo and s.high <= hi and not s.censored_high:
        outcome = "equivalent"
    else:
        outcome = "inconclusive"
    reason = "" if outcome != "inconclusive" else (
        f"its interval's upper end lies past the run's length ({s.reached} of {s.n} seeds "
        f"reach it): it would need longer runs or more seeds that reach it"
        if s.censored_high else "would need more seeds")
    return Result("median first episode (Kaplan–Meier)", "Kaplan–Meier interval, ±25%",
                  s.estimate, s.low, s.high, math.nan, outcome, s.n, 0, "same",
                  s.censored_high, reason, {"reached": s.reached, "low edge": lo,
                                            "high edge": hi})


def above(values: np.ndarray, bar: float, mixture: bool,
          limits: tuple[float, float] | None = None) -> Result:
    """Claim: the seeds clear ``bar`` (values[S], e.g. last-100 mean returns). Without a
    seed that never learns: the mean against the bar, t-test (an interval cut at
    ``limits`` decides nothing). On a ``mixture``: the fraction of seeds at or above the
    bar against one half, Wilson's interval and its score test (most seeds clear it)."""
    x = np.asarray(values, np.float64)
    if mixture:
        k = int((x >= bar).sum())
        ci = st.wilson(k, x.size)
        t = st.Test(ci.estimate, ci.low, ci.high, math.nan)
        return _result("fraction of seeds at or above the bar", "Wilson score test", t,
                       "directional", ci.estimate > 0.5, st.score_p(k, x.size), math.nan,
                       (x.size, 0), numbers={"cleared": k})
    t = st.one_sample_test(x, bar)
    shown = st.Interval(float(x.mean()), t.low + bar, t.high + bar).clipped(limits)
    clipped = (shown.low, shown.high) != (t.low + bar, t.high + bar)
    tt = st.Test(shown.estimate, shown.low, shown.high, t.p)
    if clipped:
        return Result("mean", "t-test", shown.estimate, shown.low, shown.high, math.nan,
                      "inconclusive", x.size, 0, clipped=True,
                      reason="its interval runs past the possible values")
    return _result("mean", "t-test", tt, "directional", x.mean() > bar, t.p, math.nan,
                   (x.size, 0))


def ratio_contrast(c: st.Contrast, n: tuple[int, int], test: str) -> Result:
    """Claim: the contrast of log values is below 0 (a lower than b across rows), from a
    cell-means regression; shown as a ratio of geometric means with its 95% interval;
    TOST at ±10% (log 1.1) for a negligible effect."""
    t = st.Test(math.exp(c.estimate), math.exp(c.low), math.exp(c.high), c.p)
    return _result("ratio of geometric means", test, t, "directional", c.estimate < 0, c.p,
                   c.tost(math.log1p(NEGLIGIBLE)), n)


def wall_time(a: np.ndarray, b: np.ndarray, claim: Literal["longer", "same"]) -> Result:
    """Claim: run b takes longer than run a per unit of work ("longer") or about as long
    ("same"), from isolated timings a[R], b[R] of the same R repeats (paired), each the
    seconds per environment step of its repeat (a run that takes more steps is not slower
    for it). Estimate: the geometric mean of b/a over the repeats with Student's 95%
    interval of the mean log ratio. "longer": the t-test of log(b/a) = 0, TOST at ±10% for
    a negligible difference; "same" ("about the same", the words of every "about" claim):
    TOST at ±25% (equivalent), or the t-test against the nearer edge when the ratio lies
    outside (refuted)."""
    d = np.log(np.asarray(b, np.float64) / np.asarray(a, np.float64))
    t = st.one_sample_test(d, 0.0)
    ratio = st.Test(math.exp(t.estimate), math.exp(t.low), math.exp(t.high), t.p)
    n = (d.size, d.size)
    quantity = "ratio of wall time per environment step (b / a), isolated"
    if claim == "longer":
        edge = math.log1p(NEGLIGIBLE)
        return _result(quantity, "paired t-test of log times per step, TOST ±10%", ratio,
                       "directional", t.estimate > 0, t.p, st.tost_mean(d, -edge, edge), n,
                       unit="repeats")
    lo, hi = math.log(1 - ABOUT), math.log1p(ABOUT)
    near = hi if d.mean() > hi else lo if d.mean() < lo else math.nan
    p_out = st.one_sample_test(d, near).p if math.isfinite(near) else math.nan
    return _result(quantity, "paired t-test of log times per step, TOST ±25%", ratio, "same",
                   True, p_out, st.tost_mean(d, lo, hi), n, unit="repeats")


def no_test(quantity: str, test: str, outcome: Outcome, reason: str, n: tuple[int, int],
            estimate: float = math.nan, low: float = math.nan, high: float = math.nan,
            kind: Kind = "directional") -> Result:
    """A check without a p-value (decided otherwise, awaiting runs or not testable):
    ``reason`` says why."""
    return Result(quantity, test, estimate, low, high, math.nan, outcome, n[0], n[1], kind,
                  reason=reason)


def adjust(results: Sequence[Result]) -> tuple[np.ndarray, list[Outcome]]:
    """Holm over every result with a p-value: (adjusted p [N], headline outcomes [N]). A
    decided outcome stays only while its adjusted p is below 5%; a result without a p-value
    keeps its outcome (its reason says how it was decided)."""
    p_holm = st.holm([r.p for r in results])
    heads: list[Outcome] = [r.outcome if not math.isfinite(q) or q < ALPHA else "inconclusive"
                            for r, q in zip(results, p_holm)]
    return p_holm, heads


def needed(r: Result, level: float) -> int | None:
    """The seeds per side (repeats) that would decide ``r`` at ``level`` (:func:`seeds_for`
    from its own, unadjusted p), None where no number can be given."""
    return seeds_for(r.p, min(r.n_a, r.n_b) if r.n_b else r.n_a, level, r.one_sided)


def with_reason(r: Result, headline: Outcome, p_holm: float, level: float = ALPHA) -> str:
    """Why a headline is inconclusive: the result's own reason (what it would need, at the
    level Holm demands in the worst case, ``level``: α over the checks with a p-value), or
    that Holm undid it."""
    n = min(r.n_a, r.n_b) if r.n_b else r.n_a
    need = f"would need {seeds_needed(r.p, n, r.unit, level, r.one_sided)}"
    if headline != "inconclusive":
        return r.reason
    if r.outcome == "inconclusive":
        return need if r.reason.startswith("would need") or not r.reason else r.reason
    return f"{r.outcome} before Holm (p {r.p:.2g}, adjusted {p_holm:.2g}); {need}"


def supports(kind: Kind, outcome: Outcome | None) -> bool | None:
    """Does the outcome say the claim is true (True), false (False) or neither (None)?"""
    if outcome in (None, "inconclusive", "depends"):
        return None
    if outcome == "equivalent":
        return kind in ("same", "slightly")
    return outcome == "confirmed"


READINGS = ("true of both codes", "true of the original's code only",
            "true of the corrected code only", "true of neither", "undecided",
            "depends on a factor")


def reading(kind: Kind, ours: Outcome, replica: Outcome | None) -> str:
    """The plain reading of a claim's two headline outcomes: ours (the corrected code, the
    algorithm as described) and the replica's (the original's code, defects and all)."""
    if "depends" in (ours, replica):
        return READINGS[5]
    o, r = supports(kind, ours), supports(kind, replica)
    if o is None or r is None:
        return "undecided"
    return READINGS[0 if o and r else 1 if r else 2 if o else 3]


def mark(r: Result, **changes: object) -> Result:
    """A copy of ``r`` with fields changed (e.g. a reason)."""
    return replace(r, **changes)  # type: ignore[arg-type]


def plan_text(n_checks: int, n_tests: int, timed: bool) -> str:
    """The analysis plan in words, for the Method: stated once, here. ``timed``: the
    wall-time claims have isolated timings (:mod:`rlstudy.timing`)."""
    return (
        f"One check per claim of the original, on every seed the study has for the "
        f"configuration it is about (Figure 4's 10 seeds for Figure 3's claims, the 20-seed "
        f"runs for Figures 5–6's; 5 where that is all there is), fixed before looking at "
        f"outcomes, with the same seeds on the replica's runs as on ours. Five outcomes: "
        f"confirmed (the test rejects “no effect” and the effect lies "
        f"on the side claimed), refuted (it lies on the other side; for an “about” claim, "
        f"outside its margin), equivalent (two one-sided tests, TOST, put the quantity inside "
        f"its margin: an “about” claim holds, or a directional claim's effect is negligible), "
        f"inconclusive, with the seeds it would need, and “depends on” a factor (a claim "
        f"“in general” whose effect goes one way at one level of another factor and the other "
        f"way at another: the verdict at each level). Margins, chosen here from the "
        f"claims' words: “about x” and “about the same” within ±{ABOUT:.0%} (a value read "
        f"off a figure); a difference of regret within ±{NEGLIGIBLE:.0%} of the other side's "
        f"mean (or a ratio of geometric means within 1.1×) is negligible, which does not "
        f"contradict “slightly lower” (it supports it); “almost 500” is one-sided, at least "
        f"gymnasium's solved bar (475); “much lower” variance is a band at least {ABOUT:.0%} "
        f"narrower. Tests fit the data: a side with a "
        f"seed that never learns is a mixture, and its regret is compared by a permutation "
        f"test (valid on any shape; the fraction of seeds that learn is given beside, with "
        f"Wilson's interval and Fisher's exact test) and “solved” by the fraction of seeds "
        f"that clear the bar (Wilson's interval, most seeds); otherwise Welch's t-test. The "
        f"first episode reaching a return is censored at the run's length: Kaplan–Meier "
        f"medians and the log-rank test. Variance, as the original drew it: the width of the "
        f"±1 std band across seeds (the mean over episodes of the across-seed standard "
        f"deviation of the return), a ratio with a seed-bootstrap interval. A claim across "
        f"rows (“in general”, “row for row”) is one regression of log regret on one mean per "
        f"row, over the seeds that learn (a row's stuck seeds are named and the fractions "
        f"compared by Fisher's test), the claim a contrast of rows within each table or row "
        f"number (the stratum) at matched levels of any other factor the rows differ in (a "
        f"row with no partner at its level is left out and named); where the effect flips "
        f"with that factor the check says so. A “best row” claim is checked on seeds that did "
        f"not pick the row, and a confound the design cannot remove is named. “More seeds "
        f"give a smoother curve” is true by construction: a note with its numbers, not a "
        f"verdict. An undecided claim names the seeds a side that would decide it with 80% "
        f"power at the level Holm demands in the worst case (5% over the checks with a "
        f"p-value), from its own p. " + (
            "A claim about wall time is judged on isolated timings: the first episodes of "
            "both runs (every seed), one run at a time, the two alternating, repeated "
            "(tools/time_isolated.py); per environment step, the ratio of times is the "
            "geometric mean over the repeats with a paired t interval of the log times "
            "(the total beside); within ±25% is “about the same”, within 1.1× negligible "
            "for “takes longer”. " if timed else
            f"A claim about wall time is not tested: {UNTIMED}. ") +
        f"An interval cut at the values the quantity can take is marked † and decides "
        f"nothing. Each test's size or coverage was checked by simulation on data shaped like "
        f"these runs' (within 2 points of nominal; the band widths' seed bootstrap is "
        f"conservative: 98% coverage for a 95% interval). {n_checks} checks, {n_tests} with a "
        f"p-value; Holm's adjustment runs over all {n_tests} and the headline verdict is the "
        f"adjusted one (unadjusted beside it); a check without a p-value says how it is "
        f"decided. Every claim is judged on our corrected runs and on the replica's, and the "
        f"pair is read plainly: true of both codes, of the original's code only (a defect's "
        f"effect), of the corrected code only, of neither, or undecided.")
