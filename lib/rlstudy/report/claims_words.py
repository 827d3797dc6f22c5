"""The claims' words: each check of :mod:`rlstudy.report.claims` computes its facts once (the
analysis plan's :class:`~rlstudy.report.plan.Result` and the few counts its sentence names,
in the frozen dataclasses here), and one function per check words them: a sentence and an
estimate text. The functions here only read and format; they take no arrays and compute
no test, so the same facts always give the same words.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Literal

from rlstudy.report.plan import Result
from rlstudy.report.text import fmt_bar, fmt_p, interval_text
from rlstudy.stats import Interval

__all__ = ["band_words", "Words", "Share", "Learned", "Timings", "Smoothness", "estimate_text",
           "missing_words", "untestable_words", "wall_time_words", "values_words",
           "spread_words", "sooner_words", "about_words", "time_words", "solved_words",
           "contrast_words", "smoother_words"]

Fmt = Callable[[float], str]


@dataclass(frozen=True)
class Words:
    """A claim's words: its one sentence and its estimate text ('–': none)."""

    sentence: str
    estimate: str = "–"


@dataclass(frozen=True)
class Share:
    """k of n seeds, with Wilson's 95% interval [low, high] (nan: not asked for)."""

    k: int
    n: int
    low: float = math.nan
    high: float = math.nan


@dataclass(frozen=True)
class Learned:
    """The seeds that learn on each side (a, b) and Fisher's exact p of the two shares."""

    a: Share
    b: Share
    p: float


@dataclass(frozen=True)
class Timings:
    """A wall-time claim's isolated timings: the repeats, the episodes and seeds each timed,
    the largest load average before one, each side's (median, min, max) seconds, the
    band of the ratio the claim's words allow, the whole runs' seed-steps ratio b / a, and
    the timed prefixes' own steps and total wall time ratios b / a (medians over repeats)."""

    repeats: int
    episodes: int
    seeds: int
    load: float
    a: tuple[float, float, float]
    b: tuple[float, float, float]
    band: tuple[float, float]
    steps: float
    prefix_steps: float = math.nan
    prefix_time: float = math.nan


@dataclass(frozen=True)
class Smoothness:
    """One label's smoothness: the many-seed mean curve's roughness and seeds, the few-seed
    run's seeds and the central 95% [low, high] of its seed subsets' roughness."""

    label: str
    roughness: float
    seeds: int
    few: int
    low: float
    high: float


def estimate_text(r: Result, fmt: Fmt) -> str:
    """'12.3k [4.5k, 20.1k]', a point alone without an interval, '†' on a clipped one."""
    if not math.isfinite(r.estimate) and not math.isfinite(r.low):
        return "–"
    if not (math.isfinite(r.low) and math.isfinite(r.high)):
        return fmt(r.estimate) if math.isfinite(r.estimate) else "–"
    return (f"{fmt(r.estimate)} [{fmt(r.low)}, {fmt(r.high)}]" if not math.isfinite(r.estimate)
            else interval_text(Interval(r.estimate, r.low, r.high), fmt)) + \
        (" †" if r.clipped else "")


def missing_words(what: str) -> Words:
    """A claim awaiting its runs (``what``)."""
    return Words(f"Cannot be checked: {what}.")


def untestable_words(why: str) -> Words:
    """A claim these runs cannot test, and ``why``."""
    return Words(f"Not testable from these runs: {why}.")


def wall_time_words(r: Result, t: Timings, labels: tuple[str, str],
                    claim: Literal["longer", "same"]) -> Words:
    """Run b's wall time against run a's, from their isolated timings ``t``."""
    band = f"{t.band[0]:.2f}–{t.band[1]:.2f}"
    ratio = estimate_text(r, _ratio)
    (ma, loa, hia), (mb, lob, hib) = t.a, t.b
    sentence = (f"Timed alone, one run at a time ({t.repeats} alternating repeats of the first "
                f"{t.episodes} episodes, all {t.seeds} seeds; the "
                f"load average before each at most {t.load:.1f}, the timing itself about 1 of "
                f"it): {labels[0]} {ma:.1f} s "
                f"(median; {loa:.1f}–{hia:.1f}), {labels[1]} {mb:.1f} s "
                f"({lob:.1f}–{hib:.1f}), in total {t.prefix_time:.2f}× over "
                f"{t.prefix_steps:.2f}× the environment steps; per step, {labels[1]} / "
                f"{labels[0]} {ratio} "
                + (f"('about the same': {band})" if claim == "same" else
                   f"({band} counts as negligible)") + ". The whole runs took "
                f"{t.steps:.2f}× the seed-steps.")
    return Words(sentence, f"{labels[1]} / {labels[0]} {ratio}")


def _learned_text(labels: tuple[str, str], learned: Learned) -> str:
    """'seeds that learn: a 15 of 20 [0.53, 0.89], b 16 of 20 [...], Fisher p 1.0'."""
    (na, nb), wa, wb = labels, learned.a, learned.b
    return (f"seeds that learn: {na} {wa.k} of {wa.n} [{wa.low:.2f}, {wa.high:.2f}], "
            f"{nb} {wb.k} of {wb.n} [{wb.low:.2f}, {wb.high:.2f}], Fisher p "
            f"{fmt_p(learned.p)}")


def values_words(r: Result, labels: tuple[str, str], what: str, fmt: Fmt,
                 learned: Learned | None) -> Words:
    """'a lower ``what`` than b', from :func:`plan.lower`'s result (its "mean a", "mean b");
    ``learned``: the seeds that learn, on a mixture (None: every seed learns)."""
    (na, nb), (ma, mb) = labels, (r.numbers["mean a"], r.numbers["mean b"])
    said = {"confirmed": f"{na} lower", "refuted": f"{nb} lower",
            "equivalent": "no difference beyond ±10%", "inconclusive": "undecided"}[r.outcome]
    sentence = (f"{na} {fmt(ma)} vs {nb} {fmt(mb)} mean {what} ({r.n_a} vs {r.n_b} seeds, "
                f"{r.test}): {said}")
    sentence += f"; {_learned_text(labels, learned)}." if learned is not None else "."
    return Words(sentence, f"{estimate_text(r, fmt)} ({na} − {nb})")


def spread_words(r: Result, labels: tuple[str, str]) -> Words:
    """The ratio of spreads a / b, from :func:`plan.spread`'s result."""
    return Words(f"Spread of the per-seed regret (mean absolute deviation from the median) "
                 f"{labels[0]} / {labels[1]} = {r.estimate:.2f} ({r.n_a} vs {r.n_b} seeds, "
                 f"Brown–Forsythe p {fmt_p(r.p)}).", f"{r.estimate:.2f} (ratio)")


def band_words(r: Result, labels: tuple[str, str]) -> Words:
    """The ratio of band widths a / b, from :func:`plan.band`'s result."""
    est = estimate_text(r, _ratio)
    return Words(f"Width of the ±1 std band across seeds (the original's figures; the mean "
                 f"over episodes of the across-seed standard deviation of the return) "
                 f"{labels[0]} / {labels[1]}: {est} ({r.n_a} vs {r.n_b} seeds, seed "
                 f"bootstrap p {fmt_p(r.p)}).", f"{est} (ratio)")


def sooner_words(r: Result, labels: tuple[str, str], threshold: float, window: int,
                 reached: tuple[Share, Share]) -> Words:
    """'a converges sooner than b', from :func:`plan.sooner`'s result (its "median a",
    "median b") and the seeds of each side that reach ``threshold``."""
    med = [("not reached by half" if not math.isfinite(r.numbers[k]) else
            f"{r.numbers[k]:,.0f}") for k in ("median a", "median b")]
    ra, rb = reached
    sentence = (f"Median first episode with a {window}-episode mean ≥ {fmt_bar(threshold)} "
                f"(Kaplan–Meier): {labels[0]} {med[0]}, {labels[1]} {med[1]}; seeds that "
                f"reach it: {ra.k} of {ra.n} and {rb.k} of {rb.n} "
                f"(log-rank p {fmt_p(r.p)}); episodes count from 0, so the earliest possible "
                f"is {window - 1}, the first with {window} episodes behind it.")
    return Words(sentence, f"{labels[0]} {med[0]} vs {labels[1]} {med[1]}")


def _parts_text(parts: Mapping[str, Result], fmt: Fmt) -> str:
    return "; ".join(f"{k} {estimate_text(r, fmt)}" for k, r in parts.items())


def about_words(parts: Mapping[str, Result], what: str, fmt: Fmt, target: float,
                band: tuple[float, float]) -> Words:
    """'each group's mean ``what`` is about ``target``': each group's result and the band
    (low, high) that counts as 'about'."""
    body = _parts_text(parts, fmt)
    return Words(f"Mean {what}: {body}; 'about {fmt_bar(target)}' is "
                 f"{fmt_bar(band[0])}–{fmt_bar(band[1])} (TOST).", body)


def _episodes(x: float) -> str:
    return f"{x:,.0f}" if math.isfinite(x) else "past the run"


def time_words(r: Result, label: str, threshold: float, window: int, target: float,
               reached: Share) -> Words:
    """'reaches ``threshold`` by about episode ``target``', from :func:`plan.about_time`'s
    result (its "low edge", "high edge") and the seeds that reach it."""
    lo, hi = r.numbers["low edge"], r.numbers["high edge"]
    est = estimate_text(r, _episodes)
    sentence = (f"Median first episode with a {window}-episode mean ≥ {fmt_bar(threshold)} "
                f"(Kaplan–Meier, {reached.k} of {reached.n} seeds reach it): "
                f"{label} {est}; 'about {target:.0f}' is "
                f"{lo:.0f}–{hi:.0f}" + ("; † the interval's upper end lies past the run"
                                        if r.clipped else "")
                + f"; the earliest possible is episode {window - 1} (counted from 0).")
    return Words(sentence, f"{label} {est}")


def solved_words(parts: Mapping[str, Result], bar: float, fmt: Fmt) -> Words:
    """'every group solves the env': each group's :func:`plan.above` result (its "cleared"
    on a mixture) against ``bar``."""
    said = "; ".join(
        f"{k} {int(p.numbers['cleared'])} of {p.n_a} seeds clear it "
        f"[{p.low:.2f}, {p.high:.2f}]" if "cleared" in p.numbers
        else f"{k} mean {estimate_text(p, fmt)}" for k, p in parts.items())
    return Words(f"Last-100 training mean against the bar {fmt_bar(bar)}: {said}.", said)


def _ratio(x: float) -> str:
    return f"{x:.2f}"


def contrast_words(r: Result, labels: tuple[str, str], detail: str) -> Words:
    """'a lower than b across rows', from :func:`plan.ratio_contrast`'s result; ``detail``:
    what the per-row or per-factor contrasts add."""
    est = estimate_text(r, _ratio)
    return Words(f"{labels[0]} / {labels[1]} regret, ratio of geometric means over the rows: "
                 f"{est} (one regression, row as stratum, p "
                 f"{fmt_p(r.p)})" + (f"; {detail}" if detail else "") + ".", f"{est} (ratio)")


def smoother_words(parts: Sequence[Smoothness]) -> Words:
    """'more seeds, a smoother mean curve': each label's roughness against its subsets'."""
    body = "; ".join(f"{s.label}: {s.roughness:.2f} with {s.seeds} seeds, {s.few}-seed means "
                     f"{s.low:.2f}–{s.high:.2f}" for s in parts)
    return Words(f"Mean episode-to-episode change of the mean curve: {body}.", body)
