"""Honest statistics over seeds, in the manner of rliable (Agarwal et al. 2021), in numpy.

Every function takes per-seed values (``[S]``) or per-seed returns (``[S, E]``) and gives a
point estimate with a confidence interval (:class:`Interval`). The t-based intervals
(:func:`welch_interval`, :func:`t_interval`) hold their coverage at 5 seeds, and so does
the F interval (:func:`variance_ratio_interval`) on normal data; the percentile
bootstrap (:func:`bootstrap` and the ``*_ci`` functions, rliable's interval estimates, stratified:
each group resampled on its own, seeded) is too narrow to decide on at 5 seeds (tested) and
stays for exploring many-seed runs.

The report's analysis plan (:mod:`rlstudy.report.plan`) decides on the thin wrappers at the
end, each over a test of ``scipy.stats`` or ``statsmodels`` and each checked by simulation on
data shaped like the study's (tests/test_stats.py): Welch's interval, TOST, a permutation
test valid on a mixture of seeds that learn and seeds that never do, Brown–Forsythe for
spreads, Kaplan–Meier and the log-rank test for censored first-reaching times, Wilson's
interval, Fisher's exact test, Holm's adjustment and a cell-means regression for claims
across rows.
"""

from __future__ import annotations

import math
import numbers
import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy import stats as sp_stats

__all__ = ["is_number", "Interval", "bootstrap", "iqm", "final_returns", "mean_ci", "iqm_ci",
           "difference_ci", "probability_of_improvement", "poi_ci", "welch_p_value",
           "welch_interval", "t_interval", "variance_ratio_interval", "f_test_p", "holm", "N_BOOT",
           "CONFIDENCE", "Test", "welch_test", "tost_ind", "one_sample_test", "tost_mean",
           "permutation_diff", "brown_forsythe", "Survival", "km_median", "logrank_test",
           "wilson", "exact_interval", "score_p", "fisher_p", "Contrast", "cell_contrast",
           "contrast_weights"]

N_BOOT = 5000  # bootstrap resamples per interval
CONFIDENCE = 0.95


def is_number(x: object) -> bool:
    """True when ``x`` is a real number that is not NaN: an int, a float or a numpy integer or
    float, finite or infinite. False for NaN, None, a bool, a string or anything else. The one
    test for "is there a value here" where a missing one is NaN or None (not ``x == x``)."""
    return (isinstance(x, numbers.Real) and not isinstance(x, (bool, np.bool_))
            and not math.isnan(x))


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
    """Holm-Bonferroni adjusted p-values (family-wise error; statsmodels' multipletests), in
    the input's order; nan stays nan and does not count towards the family's size."""
    from statsmodels.stats.multitest import multipletests

    p = np.asarray(p_values, np.float64)
    out = np.full(p.shape, math.nan)
    ok = np.isfinite(p)
    if ok.any():
        out[ok] = multipletests(p[ok], method="holm")[1]
    return out


# --- the analysis plan's tests: thin wrappers over scipy.stats and statsmodels -------------


@dataclass(frozen=True)
class Test:
    """One test's result: an estimate with its 95% interval (nan where the test gives none)
    and a two-sided p-value (nan where there is none)."""

    estimate: float
    low: float
    high: float
    p: float


def welch_test(a: Values, b: Values) -> Test:
    """mean(a) - mean(b), Welch's 95% interval and p (scipy's ttest_ind): a[S_a], b[S_b]."""
    x, y = np.asarray(a, np.float64), np.asarray(b, np.float64)
    d = float(x.mean() - y.mean())
    if x.size < 2 or y.size < 2:
        return Test(d, -math.inf, math.inf, math.nan)
    if x.std() == 0 and y.std() == 0:
        return Test(d, d, d, 1.0 if d == 0 else 0.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        r = sp_stats.ttest_ind(x, y, equal_var=False)
        ci = r.confidence_interval(CONFIDENCE)
    return Test(d, float(ci.low), float(ci.high), float(r.pvalue))


def tost_ind(a: Values, b: Values, margin: float) -> float:
    """TOST p-value (statsmodels' ttost_ind, Welch) that |mean(a) - mean(b)| < ``margin``:
    below 0.05 exactly when the 90% Welch interval lies inside (-margin, margin)."""
    from statsmodels.stats.weightstats import ttost_ind

    x, y = np.asarray(a, np.float64), np.asarray(b, np.float64)
    if x.size < 2 or y.size < 2 or not margin > 0 or (x.std() == 0 and y.std() == 0):
        return math.nan
    return float(ttost_ind(x, y, -margin, margin, usevar="unequal")[0])


def one_sample_test(values: Values, value: float) -> Test:
    """mean - ``value`` with Student's 95% interval and the two-sided t-test's p: values[S]."""
    x = np.asarray(values, np.float64)
    d = float(x.mean() - value)
    if x.size < 2 or x.std() == 0:
        return Test(d, d if x.size > 1 else -math.inf, d if x.size > 1 else math.inf,
                    (1.0 if d == 0 else 0.0) if x.size > 1 else math.nan)
    r = sp_stats.ttest_1samp(x, value)
    ci = r.confidence_interval(CONFIDENCE)  # scipy's interval is of the mean itself
    return Test(d, float(ci.low) - value, float(ci.high) - value, float(r.pvalue))


def tost_mean(values: Values, low: float, high: float) -> float:
    """TOST p-value (statsmodels' DescrStatsW.ttost_mean) that low < mean(values) < high."""
    from statsmodels.stats.weightstats import DescrStatsW

    x = np.asarray(values, np.float64)
    if x.size < 2 or x.std() == 0:
        return math.nan if x.size < 2 else (0.0 if low < x.mean() < high else 1.0)
    return float(DescrStatsW(x).ttost_mean(low, high)[0])


def _diff_of_means(x: np.ndarray, y: np.ndarray, axis: int) -> np.ndarray:
    return x.mean(axis=axis) - y.mean(axis=axis)


def permutation_diff(a: Values, b: Values, resamples: int = 9999, seed: int = 0) -> float:
    """Two-sided permutation test's p of mean(a) = mean(b) (scipy's permutation_test; exact
    when the splits are few): valid for any shape of the per-seed values, a mixture of seeds
    that learn and seeds that never do included, as a test of equal distributions."""
    x, y = np.asarray(a, np.float64), np.asarray(b, np.float64)
    if x.size < 2 or y.size < 2:
        return math.nan
    r = sp_stats.permutation_test((x, y), _diff_of_means, vectorized=True,
                                  n_resamples=resamples, random_state=seed)
    return float(r.pvalue)


def brown_forsythe(a: Values, b: Values) -> Test:
    """Spread of a against b, robust to one outlier: the ratio of the mean absolute
    deviations from each side's median, and Brown–Forsythe's p (scipy's levene,
    center='median'); no interval (nan)."""
    x, y = np.asarray(a, np.float64), np.asarray(b, np.float64)
    dx, dy = np.abs(x - np.median(x)).mean(), np.abs(y - np.median(y)).mean()
    ratio = float(dx / dy) if dy > 0 else math.inf
    if x.size < 2 or y.size < 2 or (dx == 0 and dy == 0):
        return Test(ratio, math.nan, math.nan, math.nan)
    with warnings.catch_warnings():  # no spread on one side: scipy warns, the test stands
        warnings.simplefilter("ignore", RuntimeWarning)
        p = float(sp_stats.levene(x, y, center="median").pvalue)
    return Test(ratio, math.nan, math.nan, p)


@dataclass(frozen=True)
class Survival:
    """Kaplan–Meier median of a censored time with its 95% interval: ``high`` is the
    horizon and ``censored_high`` True when the interval's upper end lies past it;
    ``estimate`` is nan when fewer than half reach it."""

    estimate: float
    low: float
    high: float
    censored_high: bool
    reached: int
    n: int


def _censored(times: np.ndarray, reached: np.ndarray) -> Any:
    return sp_stats.CensoredData(uncensored=times[reached], right=times[~reached])


def km_median(times: Values, reached: Sequence[bool] | np.ndarray, horizon: float) -> Survival:
    """The median of times[S] (reached[S]: False where a seed never gets there by
    ``horizon``, its time censored there), Kaplan–Meier (scipy's ecdf), with the interval of
    the times whose pointwise 95% interval of S(t) holds 0.5 (Brookmeyer–Crowley, linear)."""
    t, r = np.asarray(times, np.float64), np.asarray(reached, bool)
    if not r.any():
        return Survival(math.nan, math.nan, float(horizon), True, 0, t.size)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        sf = sp_stats.ecdf(_censored(t, r)).sf
        ci = sf.confidence_interval(CONFIDENCE, method="linear")
    grid = np.arange(0.0, float(horizon) + 1.0)
    s, lo, hi = sf.evaluate(grid), ci.low.evaluate(grid), ci.high.evaluate(grid)
    below = np.flatnonzero(s <= 0.5)
    est = float(grid[below[0]]) if below.size else math.nan
    lo, hi = np.where(np.isnan(lo), s, lo), np.where(np.isnan(hi), s, hi)  # undefined: S itself
    inside = np.flatnonzero((lo < 0.5) & (hi > 0.5))
    if not inside.size:
        return Survival(est, est, est, False, int(r.sum()), t.size)
    censored = bool(inside[-1] == grid.size - 1)
    high = float(horizon) if censored else float(grid[inside[-1]]) + 1.0
    return Survival(est, float(grid[inside[0]]), high, censored, int(r.sum()), t.size)


def logrank_test(times_a: Values, reached_a: np.ndarray, times_b: Values,
                 reached_b: np.ndarray) -> tuple[float, float]:
    """(statistic, two-sided p) of the log-rank test (scipy's logrank) on censored times;
    the statistic is positive when a reaches sooner than b. nan without any event."""
    ta, tb = np.asarray(times_a, np.float64), np.asarray(times_b, np.float64)
    ra, rb = np.asarray(reached_a, bool), np.asarray(reached_b, bool)
    if not (ra.any() or rb.any()):
        return math.nan, math.nan
    r = sp_stats.logrank(_censored(ta, ra), _censored(tb, rb))
    return float(r.statistic), float(r.pvalue)


def wilson(k: int, n: int) -> Interval:
    """The fraction k / n with Wilson's 95% interval (statsmodels' proportion_confint)."""
    from statsmodels.stats.proportion import proportion_confint

    if n == 0:
        return Interval(math.nan, 0.0, 1.0)
    low, high = proportion_confint(k, n, alpha=1 - CONFIDENCE, method="wilson")
    return Interval(k / n, float(low), float(high))


def exact_interval(k: int, n: int) -> Interval:
    """The fraction k / n with its Clopper-Pearson (exact) 95% interval (scipy's binomtest)."""
    if n == 0:
        return Interval(math.nan, 0.0, 1.0)
    ci = sp_stats.binomtest(k, n).proportion_ci(confidence_level=CONFIDENCE, method="exact")
    return Interval(k / n, float(ci.low), float(ci.high))


def score_p(k: int, n: int, p0: float = 0.5) -> float:
    """Two-sided score test's p of fraction k / n = p0: the test Wilson's interval inverts
    (it excludes p0 exactly when this is below 0.05)."""
    if n == 0:
        return math.nan
    z = (k / n - p0) / math.sqrt(p0 * (1 - p0) / n)
    return float(2 * sp_stats.norm.sf(abs(z)))


def fisher_p(k_a: int, n_a: int, k_b: int, n_b: int) -> float:
    """Fisher's exact test (scipy), two-sided, of k_a / n_a against k_b / n_b."""
    return float(sp_stats.fisher_exact([[k_a, n_a - k_a], [k_b, n_b - k_b]]).pvalue)


@dataclass(frozen=True)
class Contrast:
    """A contrast of cell means (log scale): the estimate with its 95% interval and p, the
    TOST p for |estimate| < a margin, and the residual degrees of freedom."""

    estimate: float
    low: float
    high: float
    p: float
    se: float
    dof: float

    def tost(self, margin: float) -> float:
        """TOST p-value that |contrast| < margin (t with the model's residual dof)."""
        if not (self.se > 0 and margin > 0):
            return math.nan
        lo = sp_stats.t.sf((self.estimate + margin) / self.se, self.dof)
        hi = sp_stats.t.cdf((self.estimate - margin) / self.se, self.dof)
        return float(max(lo, hi))


def cell_contrast(y: np.ndarray, cells: Sequence[str], weights: dict[str, float]) -> Contrast:
    """OLS of y[N] on one mean per cell (statsmodels; HC2 standard errors, which for cell
    means are each cell's own variance over its size: a cell's spread may differ from
    another's) and the contrast sum_c weights[c] * mean_c of the cells named in
    ``weights`` (e.g. +1/2 on two softmax rows, -1/2 on two epsilon-greedy rows, within
    one stratum and averaged over strata); its t with Welch–Satterthwaite degrees of
    freedom, as Welch's test has for two cells."""
    import statsmodels.api as sm

    y = np.asarray(y, np.float64)
    names = sorted(set(cells))
    X = np.array([[c == n for n in names] for c in cells], np.float64)
    res = sm.OLS(y, X).fit(cov_type="HC2")
    w = np.array([weights.get(n, 0.0) for n in names])
    t = res.t_test(w[None])
    est, se = float(np.squeeze(t.effect)), float(np.squeeze(t.sd))
    size = X.sum(axis=0)
    var = np.array([y[X[:, k] > 0].var(ddof=1) if size[k] > 1 else 0.0
                    for k in range(len(names))])
    part = w**2 * var / size
    dof = float(part.sum() ** 2 / np.sum(part**2 / np.maximum(size - 1, 1))) \
        if part.sum() > 0 else float(res.df_resid)
    half = float(sp_stats.t.ppf(0.5 + CONFIDENCE / 2, dof)) * se
    p = float(2 * sp_stats.t.sf(abs(est / se), dof)) if se > 0 else math.nan
    return Contrast(est, est - half, est + half, p, se, dof)


def contrast_weights(groups: Mapping[Any, tuple[Sequence[str], Sequence[str]]]
                     ) -> dict[str, float]:
    """Weights of a contrast of cell means (:func:`cell_contrast`): per stratum
    {stratum: (side a's cells, side b's cells)}, +mean of side a's cells − mean of side b's,
    averaged over the strata that have both sides."""
    used = {s: g for s, g in groups.items() if g[0] and g[1]}
    out: dict[str, float] = {}
    for a, b in used.values():
        for c in a:
            out[c] = out.get(c, 0.0) + 1.0 / (len(a) * len(used))
        for c in b:
            out[c] = out.get(c, 0.0) - 1.0 / (len(b) * len(used))
    return out
