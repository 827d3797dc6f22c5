"""The ablations' comparison of two groups of per-seed values and its three-way rule (the
original's claims are decided by the analysis plan, :mod:`rlstudy.report.plan`).

Three outcomes, decided on a 95% interval whose coverage holds at 5 seeds (Welch's t
interval for a difference of means, Student's t for one mean, the F interval for a ratio of
spreads; :mod:`rlstudy.stats`):

- *confirmed*: the whole interval lies on the side the original report claims;
- *refuted*: the whole interval lies on the other side;
- *inconclusive*: the interval reaches both sides (the data cannot tell).

For a claim of "about" a value or "about the same", the sides are inside and outside a
stated band. P(improvement) and Welch's p-value are shown beside a difference, never used
to decide on their own. With a Welch interval the verdict and p agree: confirmed or refuted
exactly when p < 0.05.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

from rlstudy.stats import Interval, probability_of_improvement, welch_interval, welch_p_value

__all__ = ["Verdict", "VERDICTS", "Comparison", "compare_means", "directional", "within",
           "at_least", "combine"]

Verdict = Literal["confirmed", "refuted", "inconclusive"]
VERDICTS: tuple[Verdict, ...] = ("confirmed", "refuted", "inconclusive")


def directional(ci: Interval, claimed: Literal["below", "above"], zero: float = 0.0) -> Verdict:
    """Claimed: the quantity is below (or above) ``zero``; decided on ``ci``."""
    below, above = ci.high < zero, ci.low > zero
    if claimed == "above":
        below, above = above, below
    return "confirmed" if below else "refuted" if above else "inconclusive"


def within(ci: Interval, low: float, high: float) -> Verdict:
    """Claimed: the quantity lies in [low, high] ("about x", "about the same")."""
    if low <= ci.low and ci.high <= high:
        return "confirmed"
    if ci.high < low or ci.low > high:
        return "refuted"
    return "inconclusive"


def at_least(ci: Interval, threshold: float) -> Verdict:
    """Claimed: the quantity reaches ``threshold`` (e.g. a solved criterion)."""
    return directional(ci, "above", threshold) if ci.low != threshold else "confirmed"


def combine(verdicts: Sequence[Verdict], rule: Literal["all", "majority"]) -> Verdict:
    """One verdict from several: ``all`` (every part must be confirmed; any refuted part
    refutes) or ``majority`` (more than half confirmed, or more than half refuted)."""
    n = len(verdicts)
    if n == 0:
        return "inconclusive"
    yes, no = verdicts.count("confirmed"), verdicts.count("refuted")
    if rule == "all":
        return "confirmed" if yes == n else "refuted" if no else "inconclusive"
    return "confirmed" if 2 * yes > n else "refuted" if 2 * no > n else "inconclusive"


@dataclass(frozen=True)
class Comparison:
    """Two groups of per-seed values (a: the side claimed lower, e.g. its regret): a - b with
    Welch's interval, P(a < b) and Welch's p-value."""

    mean_a: float
    mean_b: float
    std_a: float
    std_b: float
    n_a: int
    n_b: int
    diff: Interval  # mean_a - mean_b, Welch's t interval
    poi: float  # P(a's value < b's value) for a random seed of each (ties half)
    p_value: float  # Welch's two-sided; nan with fewer than 2 seeds a side

    @property
    def verdict(self) -> Verdict:
        """The claim 'a is lower than b', decided on the interval."""
        return directional(self.diff, "below")

    @property
    def relative(self) -> Interval:
        """The difference as a fraction of |mean_b|, in the claimed direction (positive: a
        lower than b, as claimed): for the forest plots."""
        scale = abs(self.mean_b) or 1.0
        d = self.diff
        return Interval(-d.estimate / scale, -d.high / scale, -d.low / scale, d.confidence)

    @property
    def seeds(self) -> str:
        return f"{self.n_a}" if self.n_a == self.n_b else f"{self.n_a} vs {self.n_b}"


def compare_means(a: Sequence[float] | np.ndarray, b: Sequence[float] | np.ndarray
                  ) -> Comparison:
    """Compare per-seed values: a[S_a], b[S_b] -> :class:`Comparison`."""
    x, y = np.asarray(a, np.float64), np.asarray(b, np.float64)
    sa = float(x.std(ddof=1)) if x.size > 1 else 0.0
    sb = float(y.std(ddof=1)) if y.size > 1 else 0.0
    p = welch_p_value(x, y)
    return Comparison(float(x.mean()), float(y.mean()), sa, sb, x.size, y.size,
                      welch_interval(x, y), probability_of_improvement(x, y),
                      p if not (isinstance(p, float) and math.isnan(p)) else math.nan)
