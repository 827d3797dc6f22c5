"""Honest statistics over seeds, in the manner of rliable (Agarwal et al. 2021), in numpy.

Every function takes per-seed values (``[S]``) or per-seed returns (``[S, E]``) and gives a
point estimate with a confidence interval (:class:`Interval`). The report decides on the
t-based intervals (:func:`welch_interval`, :func:`t_interval`) and the F interval
(:func:`variance_ratio_interval`), whose coverage holds at 5 seeds; the percentile
bootstrap (:func:`bootstrap` and the ``*_ci`` functions, rliable's interval estimates, stratified:
each group resampled on its own, seeded) is too narrow to decide on at 5 seeds (tested) and
stays for exploring many-seed runs.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from scipy import stats as sp_stats

__all__ = ["Interval", "bootstrap", "iqm", "final_returns", "mean_ci", "iqm_ci",
           "difference_ci", "probability_of_improvement", "poi_ci", "welch_p_value",
           "welch_interval", "t_interval", "variance_ratio_interval", "f_test_p", "holm", "N_BOOT",
           "CONFIDENCE"]

N_BOOT = 5000  # bootstrap resamples per interval
CONFIDENCE = 0.95


@dataclass(frozen=True)
class Interval:
    """A point estimate with a ``confidence`` interval [low, high]."""

    estimate: float
    low: float
    high: float
    confidence: float = CONFIDENCE

    def excludes(self, value: float) -> bool:
        """True when ``value`` lies outside [low, high] (the data resolve it)."""
        return bool(value < self.low or value > self.high)

    def format(self, fmt: Callable[[float], str] = "{:,.1f}".format) -> str:
        """'12.3 [10.1, 14.2]'."""
        return f"{fmt(self.estimate)} [{fmt(self.low)}, {fmt(self.high)}]"

    def clipped(self, limits: tuple[float, float] | None) -> Interval:
        """This interval cut at the values the quantity can take, (lowest, highest), e.g.
        the returns an episode can have; None: unchanged."""
        if limits is None:
            return self
        return Interval(self.estimate, max(self.low, limits[0]), min(self.high, limits[1]),
                        self.confidence)


Statistic = Callable[..., np.ndarray]  # resampled groups [B, S_k, ...] -> [B]


def bootstrap(groups: Sequence[np.ndarray], statistic: Statistic, n_boot: int = N_BOOT,
              confidence: float = CONFIDENCE, seed: int = 0) -> Interval:
    """Stratified percentile bootstrap of ``statistic`` over ``groups``.

    groups: arrays [S_k, ...] (first axis: seeds), each resampled on its own; statistic:
    called with one array [B, S_k, ...] per group, returns [B]. The estimate is the
    statistic of the data themselves; the interval holds the central ``confidence`` mass
    of the resampled statistics.
    """
    data = [np.asarray(g, np.float64) for g in groups]
    if any(len(g) == 0 for g in data):
        raise ValueError("bootstrap: every group needs at least one seed")
    rng = np.random.default_rng(seed)
    resampled = [g[rng.integers(0, len(g), size=(n_boot, len(g)))] for g in data]
    dist = np.asarray(statistic(*resampled), np.float64)
    estimate = float(np.asarray(statistic(*[g[None] for g in data]))[0])
    tail = (1.0 - confidence) / 2.0
    low, high = np.quantile(dist, [tail, 1.0 - tail])
    return Interval(estimate, float(low), float(high), confidence)


def iqm(values: np.ndarray, axis: int | None = None) -> np.ndarray:
    """Interquartile mean: the mean of the middle 50% (25% trimmed at each end)."""
    return np.asarray(sp_stats.trim_mean(np.asarray(values, np.float64), 0.25, axis=axis))


def final_returns(matrix: np.ndarray, window: int = 100) -> np.ndarray:
    """The last ``window`` episodes of each seed: [S, E] -> [S, min(window, E)]."""
    m = np.atleast_2d(np.asarray(matrix, np.float64))
    return m[:, -min(window, m.shape[1]):]


def _flat(x: np.ndarray) -> np.ndarray:
    """[B, S, ...] -> [B, S * ...]."""
    return x.reshape(x.shape[0], -1)


Values = Sequence[float] | np.ndarray


def mean_ci(values: Values, n_boot: int = N_BOOT, confidence: float = CONFIDENCE,
            seed: int = 0) -> Interval:
    """Mean over seeds with its interval: values[S] (e.g. per-seed regret)."""
    return bootstrap([np.asarray(values)], lambda x: x.mean(axis=1), n_boot, confidence, seed)


def iqm_ci(final: np.ndarray, n_boot: int = N_BOOT, confidence: float = CONFIDENCE,
           seed: int = 0) -> Interval:
    """IQM of final performance: final[S, W] (each seed's last W returns) -> the IQM over
    all S*W returns pooled, seeds resampled (a seed's episodes stay together)."""
    return bootstrap([np.asarray(final)], lambda x: iqm(_flat(x), axis=1), n_boot, confidence,
                     seed)


def difference_ci(a: Values, b: Values, n_boot: int = N_BOOT, confidence: float = CONFIDENCE,
                  seed: int = 0) -> Interval:
    """mean(a) - mean(b) with its interval; a[S_a], b[S_b] resampled independently."""
    return bootstrap([np.asarray(a), np.asarray(b)],
                     lambda x, y: x.mean(axis=1) - y.mean(axis=1), n_boot, confidence, seed)


def _poi(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """[B, S_a], [B, S_b] -> [B]: P(X < Y) + P(X = Y) / 2 over all pairs."""
    less = (x[:, :, None] < y[:, None, :]).mean(axis=(1, 2))
    ties = (x[:, :, None] == y[:, None, :]).mean(axis=(1, 2))
    return less + 0.5 * ties


def probability_of_improvement(a: Sequence[float] | np.ndarray,
                               b: Sequence[float] | np.ndarray) -> float:
    """P(a's value < b's value) for a random seed of each (ties count half).

    For regret (lower is better) this is the probability that a improves on b; 0.5 means
    neither. a[S_a], b[S_b].
    """
    x, y = np.asarray(a, np.float64)[None], np.asarray(b, np.float64)[None]
    return float(_poi(x, y)[0])


def poi_ci(a: Values, b: Values, n_boot: int = N_BOOT, confidence: float = CONFIDENCE,
           seed: int = 0) -> Interval:
    """:func:`probability_of_improvement` with its interval (both sides resampled)."""
    return bootstrap([np.asarray(a), np.asarray(b)], _poi, n_boot, confidence, seed)


def welch_p_value(a: Sequence[float] | np.ndarray, b: Sequence[float] | np.ndarray) -> float:
    """Two-sided Welch t-test p-value for mean(a) != mean(b); nan with < 2 seeds a side;
    with no spread on either side, 1.0 for equal means and 0.0 otherwise."""
    x, y = np.asarray(a, np.float64), np.asarray(b, np.float64)
    if x.size < 2 or y.size < 2:
        return math.nan
    if x.std() == 0 and y.std() == 0:
        return 1.0 if x.mean() == y.mean() else 0.0
    with warnings.catch_warnings():  # one side without spread: scipy warns, the test stands
        warnings.simplefilter("ignore", RuntimeWarning)
        return float(sp_stats.ttest_ind(x, y, equal_var=False).pvalue)


def t_interval(values: Values, confidence: float = CONFIDENCE) -> Interval:
    """Mean over seeds with Student's t interval: values[S]. One seed, or no spread: the
    interval is the point itself only without spread; one seed gives (-inf, inf)."""
    x = np.asarray(values, np.float64)
    m = float(x.mean())
    if x.size < 2:
        return Interval(m, -math.inf, math.inf, confidence)
    se = float(x.std(ddof=1)) / math.sqrt(x.size)
    half = float(sp_stats.t.ppf(0.5 + confidence / 2, x.size - 1)) * se
    return Interval(m, m - half, m + half, confidence)


def welch_interval(a: Values, b: Values, confidence: float = CONFIDENCE) -> Interval:
    """mean(a) - mean(b) with Welch's t interval (unequal variances, Welch-Satterthwaite
    degrees of freedom): a[S_a], b[S_b]. Its coverage holds at 5 seeds a side for normal
    data (tested by simulation), and it excludes 0 exactly when :func:`welch_p_value` is
    below 1 - confidence. Fewer than 2 seeds a side: (-inf, inf)."""
    x, y = np.asarray(a, np.float64), np.asarray(b, np.float64)
    d = float(x.mean() - y.mean())
    if x.size < 2 or y.size < 2:
        return Interval(d, -math.inf, math.inf, confidence)
    va, vb = x.var(ddof=1) / x.size, y.var(ddof=1) / y.size
    se = math.sqrt(va + vb)
    if se == 0:
        return Interval(d, d, d, confidence)
    dof = (va + vb) ** 2 / (va**2 / (x.size - 1) + vb**2 / (y.size - 1))
    half = float(sp_stats.t.ppf(0.5 + confidence / 2, dof)) * se
    return Interval(d, d - half, d + half, confidence)


def variance_ratio_interval(a: Values, b: Values, confidence: float = CONFIDENCE) -> Interval:
    """std(a) / std(b) with the F-distribution interval (exact for normal data): a[S_a],
    b[S_b]. Fewer than 2 seeds a side, or no spread in b: (0, inf)."""
    x, y = np.asarray(a, np.float64), np.asarray(b, np.float64)
    if x.size < 2 or y.size < 2 or y.std() == 0:
        return Interval(math.nan, 0.0, math.inf, confidence)
    r = float(x.var(ddof=1) / y.var(ddof=1))
    lo_q = float(sp_stats.f.ppf(0.5 + confidence / 2, x.size - 1, y.size - 1))
    hi_q = float(sp_stats.f.ppf(0.5 - confidence / 2, x.size - 1, y.size - 1))
    return Interval(math.sqrt(r), math.sqrt(r / lo_q), math.sqrt(r / hi_q), confidence)


def f_test_p(a: Values, b: Values) -> float:
    """Two-sided F-test p-value for equal variances of a[S_a] and b[S_b]; nan with fewer
    than 2 seeds a side or no spread."""
    x, y = np.asarray(a, np.float64), np.asarray(b, np.float64)
    if x.size < 2 or y.size < 2 or x.var() == 0 or y.var() == 0:
        return math.nan
    f = x.var(ddof=1) / y.var(ddof=1)
    cdf = float(sp_stats.f.cdf(f, x.size - 1, y.size - 1))
    return 2 * min(cdf, 1 - cdf)


def holm(p_values: Sequence[float]) -> np.ndarray:
    """Holm-Bonferroni adjusted p-values (family-wise error), in the input's order; nan
    stays nan and does not count towards the family's size."""
    p = np.asarray(p_values, np.float64)
    out = np.full(p.shape, math.nan)
    idx = np.flatnonzero(np.isfinite(p))
    order = idx[np.argsort(p[idx], kind="stable")]
    m = order.size
    running = 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (m - rank) * p[i]))
        out[i] = running
    return out
