"""rlstudy.stats on inputs whose answers can be worked out by hand."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from scipy import stats as sp_stats

from rlstudy.stats import (
    Interval,
    bootstrap,
    difference_ci,
    final_returns,
    holm,
    iqm,
    iqm_ci,
    is_number,
    mean_ci,
    poi_ci,
    probability_of_improvement,
    t_interval,
    variance_ratio_interval,
    welch_interval,
    welch_p_value,
)


def test_is_number_is_a_real_number_that_is_not_nan():
    for x in (0, 3, -1.5, math.inf, -math.inf, np.float64(2.5), np.int64(7), np.float32(1)):
        assert is_number(x), x
    for x in (math.nan, np.nan, np.float64("nan"), None, True, np.True_, "1", [1], pd.NA):
        assert not is_number(x), x


def test_iqm_is_the_mean_of_the_middle_half():
    assert iqm(np.array([1, 2, 3, 4, 100, 200, 300, 400])) == pytest.approx(76.75)  # 3,4,100,200
    assert iqm(np.array([[1, 9, 5, 7], [0, 0, 0, 4]]), axis=1).tolist() == [6.0, 0.0]


def test_final_returns_takes_each_seeds_last_window():
    m = np.arange(12).reshape(2, 6)
    assert final_returns(m, 2).tolist() == [[4, 5], [10, 11]]
    assert final_returns(m, 100).shape == (2, 6)


def test_mean_ci_of_two_seeds_is_the_whole_range():
    # resampled means of [0, 10]: 0 (1/4), 5 (1/2), 10 (1/4): the central 95% spans 0..10
    ci = mean_ci([0.0, 10.0])
    assert (ci.estimate, ci.low, ci.high) == (5.0, 0.0, 10.0)
    assert mean_ci([3.0, 3.0, 3.0]) == Interval(3.0, 3.0, 3.0)


def test_mean_ci_matches_the_normal_approximation_for_many_seeds():
    x = np.arange(100.0)  # mean 49.5, standard error 29.01 / 10
    ci = mean_ci(x, n_boot=20000)
    half = 1.96 * x.std(ddof=1) / 10
    assert ci.estimate == 49.5
    assert ci.low == pytest.approx(49.5 - half, abs=0.8)
    assert ci.high == pytest.approx(49.5 + half, abs=0.8)


def test_iqm_ci_keeps_a_seeds_episodes_together():
    final = np.array([[1.0, 2, 3, 4], [5, 6, 7, 8]])
    ci = iqm_ci(final)
    assert ci.estimate == pytest.approx(4.5)  # 1..8 trimmed to 3..6
    # resamples: seed 0 twice (IQM 2.5), seed 1 twice (6.5) or one of each (4.5)
    assert (ci.low, ci.high) == (2.5, 6.5)


def test_iqm_pools_the_seeds_returns():
    # pooled 0,0,0,1,2,3,4,100 -> middle 0,1,2,3 = 1.5 (per-seed IQMs: 0 and 2.5, mean 1.25)
    assert iqm_ci(np.array([[0.0, 0, 0, 100], [1, 2, 3, 4]])).estimate == pytest.approx(1.5)


def test_difference_ci():
    assert difference_ci([10.0, 10.0], [0.0, 0.0]) == Interval(10.0, 10.0, 10.0)
    d = difference_ci([0.0, 10.0], [0.0, 0.0])
    assert (d.estimate, d.low, d.high) == (5.0, 0.0, 10.0) and not d.excludes(0.0)
    # unequal groups: each side resampled on its own; one seed of b is a fixed point
    u = difference_ci([0.0, 10.0, 20.0, 30.0], [5.0])
    assert u.estimate == 10.0 and u.low >= -5.0 and u.high <= 25.0 and u.low < u.high


@pytest.mark.parametrize(("a", "b", "p"), [
    ([1, 2], [3, 4], 1.0), ([3, 4], [1, 2], 0.0), ([1, 3], [2, 2], 0.5), ([1], [1], 0.5),
    ([1, 2, 3], [2], 0.5), ([1, 2, 5], [3, 4], 4 / 6)])
def test_probability_of_improvement_counts_pairs(a, b, p):
    assert probability_of_improvement(a, b) == pytest.approx(p)


def test_poi_ci():
    assert poi_ci([1.0, 2.0], [3.0, 4.0]) == Interval(1.0, 1.0, 1.0)
    ci = poi_ci([1.0, 3.0], [2.0, 2.0])  # resamples give 0, 0.5 or 1
    assert ci.estimate == 0.5 and (ci.low, ci.high) == (0.0, 1.0) and not ci.excludes(0.5)


def test_welch_p_value_by_the_formula():
    a, b = np.array([1.0, 2, 3, 4, 5]), np.array([2.0, 4, 6, 8, 10])
    va, vb = a.var(ddof=1) / 5, b.var(ddof=1) / 5  # 0.5, 2.0
    t = (a.mean() - b.mean()) / math.sqrt(va + vb)
    df = (va + vb) ** 2 / (va**2 / 4 + vb**2 / 4)  # Welch-Satterthwaite: 5.88
    assert welch_p_value(a, b) == pytest.approx(2 * sp_stats.t.sf(abs(t), df))
    assert math.isnan(welch_p_value([1.0], [1.0, 2.0]))
    assert welch_p_value([2.0, 2.0], [2.0, 2.0]) == 1.0
    assert welch_p_value([2.0, 2.0], [3.0, 3.0]) == 0.0


def test_bootstrap_is_seeded_and_checks_its_input():
    x = np.random.default_rng(1).normal(size=7)
    assert mean_ci(x, seed=3) == mean_ci(x, seed=3)
    assert mean_ci(x, seed=3) != mean_ci(x, seed=4)
    with pytest.raises(ValueError, match="at least one seed"):
        bootstrap([np.array([])], lambda g: g.mean(axis=1))


def test_interval_excludes_and_format():
    ci = Interval(1.0, 0.5, 2.0)
    assert ci.excludes(0.0) and ci.excludes(2.5) and not ci.excludes(1.0)
    assert ci.format() == "1.0 [0.5, 2.0]"


def test_welch_interval_covers_the_true_difference_at_5_seeds():
    """The verdict rule's interval: normal data, n = 5 a side, unequal spreads; at least 93%
    of 95% intervals must cover the true difference (the percentile bootstrap's would not)."""
    rng = np.random.default_rng(7)
    n_sim, covered, boot_covered = 2000, 0, 0
    for _ in range(n_sim):
        a = rng.normal(1.0, 1.0, 5)
        b = rng.normal(0.0, 2.0, 5)
        ci = welch_interval(a, b)
        covered += ci.low <= 1.0 <= ci.high
        if _ < 300:
            boot = difference_ci(a, b, n_boot=500)
            boot_covered += boot.low <= 1.0 <= boot.high
    assert covered / n_sim >= 0.93
    assert boot_covered / 300 < 0.93  # why the bootstrap is not used to decide


def test_welch_interval_agrees_with_welch_p():
    rng = np.random.default_rng(3)
    for _ in range(200):
        a, b = rng.normal(0, 1, 5), rng.normal(rng.uniform(0, 2), 1.5, 6)
        assert welch_interval(a, b).excludes(0.0) == (welch_p_value(a, b) < 0.05)


def test_t_and_welch_intervals_by_hand():
    ci = t_interval([1.0, 2.0, 3.0])  # mean 2, se 1/sqrt(3), t(0.975, 2) = 4.303
    assert ci.estimate == 2.0 and ci.high - 2.0 == pytest.approx(4.3027 / math.sqrt(3), rel=1e-4)
    assert welch_interval([1.0, 1.0], [0.0, 0.0]) == Interval(1.0, 1.0, 1.0)
    assert math.isinf(welch_interval([1.0], [0.0, 2.0]).high)


def test_variance_ratio_interval_covers_and_is_exact_for_normal_data():
    rng = np.random.default_rng(11)
    covered = 0
    for _ in range(2000):
        ci = variance_ratio_interval(rng.normal(0, 2, 5), rng.normal(0, 1, 5))
        covered += ci.low <= 2.0 <= ci.high
    assert 0.93 <= covered / 2000 <= 0.97


def test_holm_by_hand():
    adj = holm([0.01, 0.04, 0.03, math.nan])  # sorted 0.01, 0.03, 0.04: x3, x2, x1
    assert adj[:3].tolist() == pytest.approx([0.03, 0.06, 0.06]) and math.isnan(adj[3])


def test_an_interval_is_clipped_to_what_the_quantity_can_take():
    ci = Interval(407.9, 284.7, 531.1)
    assert ci.clipped((0.0, 500.0)) == Interval(407.9, 284.7, 500.0)
    assert Interval(-190.2, -405.5, 25.1).clipped((-500.0, 0.0)).high == 0.0
    assert ci.clipped(None) is ci


def test_contrast_weights_average_each_stratums_difference_of_means():
    from rlstudy.stats import contrast_weights

    w = contrast_weights({1: (["a1", "a2"], ["b1"]), 2: (["a3"], ["b2", "b3"]),
                          3: (["a4"], [])})  # stratum 3 has one side only: left out
    assert w == pytest.approx({"a1": 0.25, "a2": 0.25, "b1": -0.5, "a3": 0.5,
                               "b2": -0.25, "b3": -0.25})
    assert sum(w.values()) == pytest.approx(0.0)
