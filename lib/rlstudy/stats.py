"""Honest statistics over seeds, in the manner of rliable (Agarwal et al. 2021), in numpy.

Every function takes per-seed values (``[S]``) or per-seed returns (``[S, E]``) and gives a
point estimate with a percentile-bootstrap confidence interval (:class:`Interval`).
The bootstrap is *stratified*: each group (a config's seeds; for a comparison, each side)
is resampled on its own, seeds with replacement, so a group never borrows another's seeds.
Resampling is seeded (``seed``), so a report's intervals are reproducible.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from scipy import stats as sp_stats

__all__ = ["Interval", "bootstrap", "iqm", "final_returns", "mean_ci", "iqm_ci",
           "difference_ci", "probability_of_improvement", "poi_ci", "welch_p_value", "N_BOOT",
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
