"""The analysis plan's tests, each checked by simulation on data shaped like the study's:
per-seed regrets that are a mixture (some seeds never learn and score the worst regret),
first-reaching times censored at the run's length, spreads with an outlier, rows with
their own levels. A test's size (or an interval's coverage) must lie within 2 points of
nominal. Seeded generators, a few seconds each."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rlstudy import stats as st

NOMINAL, TOL = 0.05, 0.02


def _mixture(rng: np.random.Generator, sims: int, n: int, learn: float = 0.75) -> np.ndarray:
    """[sims, n] per-seed regrets: a learning seed ~ lognormal around 80k, a seed that never
    learns at the worst regret, 250k (as Acrobot-v1's REINFORCE rows)."""
    ok = rng.random((sims, n)) < learn
    return np.where(ok, rng.lognormal(math.log(80e3), 0.3, (sims, n)), 250e3)


def _censored(rng: np.random.Generator, sims: int, n: int, horizon: int = 500
              ) -> tuple[np.ndarray, np.ndarray]:
    """[sims, n] first-reaching episodes (whole episodes) and whether reached: a quarter of
    the seeds never get there, the others around episode 250; censored at ``horizon``."""
    t = np.ceil(rng.normal(250, 60, (sims, n)))
    t[rng.random((sims, n)) < 0.25] = horizon + 1
    reached = t <= horizon
    return np.minimum(t, horizon), reached


def test_welch_interval_covers_at_5_seeds_with_unequal_spreads():
    rng = np.random.default_rng(1)
    cover = [(lambda t: t.low <= 0 <= t.high)(st.welch_test(rng.normal(0, 1, 5),
                                                             rng.normal(0, 2, 5)))
             for _ in range(2000)]
    assert abs(np.mean(cover) - (1 - NOMINAL)) <= TOL


@pytest.mark.parametrize("n", [5, 10])
def test_the_permutation_test_holds_its_size_on_a_mixture(n):
    rng = np.random.default_rng(2)
    a, b = _mixture(rng, 600, n), _mixture(rng, 600, n)
    rate = np.mean([st.permutation_diff(x, y, resamples=499) < NOMINAL for x, y in zip(a, b)])
    assert abs(rate - NOMINAL) <= TOL


def test_tost_rejects_at_the_margin_no_more_than_nominal():
    """At the margin TOST's size is 5% when the margin is wide against the noise (here 6
    standard errors); with noisier data it is smaller still (conservative)."""
    rng = np.random.default_rng(3)
    margin = 10.0  # the true difference is exactly the margin: "equivalent" is false
    rate = np.mean([st.tost_ind(rng.normal(margin, 5, 20), rng.normal(0, 5, 20), margin)
                    < NOMINAL for _ in range(2000)])
    assert abs(rate - NOMINAL) <= TOL


@pytest.mark.parametrize(("n", "heavy"), [(10, False), (20, False), (20, True)])
def test_brown_forsythe_holds_its_size_from_10_seeds_with_an_outlier(n, heavy):
    rng = np.random.default_rng(4)
    draw = (lambda: rng.standard_t(3, n)) if heavy else (lambda: rng.normal(0, 1, n))
    rate = np.mean([st.brown_forsythe(draw(), draw() + 3).p < NOMINAL for _ in range(2000)])
    assert abs(rate - NOMINAL) <= TOL


@pytest.mark.parametrize("n", [10, 20])
def test_logrank_holds_its_size_on_censored_times(n):
    rng = np.random.default_rng(5)
    (ta, ra), (tb, rb) = _censored(rng, 1000, n), _censored(rng, 1000, n)
    rate = np.mean([st.logrank_test(*z)[1] < NOMINAL for z in zip(ta, ra, tb, rb)])
    assert abs(rate - NOMINAL) <= TOL


def test_kaplan_meier_median_interval_covers_censored_times_at_20_seeds():
    rng = np.random.default_rng(6)
    t, r = _censored(rng, 1000, 20)
    true = 250 + 60 * 0.4307  # 0.75 * Phi((m - 250) / 60) = 0.5
    cover = [(lambda s: s.low <= true <= s.high)(st.km_median(x, y, 500)) for x, y in zip(t, r)]
    assert abs(np.mean(cover) - (1 - NOMINAL)) <= TOL


def test_wilson_interval_covers_a_fraction_of_20_seeds_on_average():
    """Exact, by enumerating every count: Wilson's coverage, averaged over the fractions a
    study's runs show (0.1-0.9), and the score test's size at one half."""
    from scipy import stats as sp_stats

    n, ks = 20, np.arange(21)
    hit = np.array([[(w := st.wilson(int(k), n)).low <= p <= w.high for k in ks]
                    for p in np.linspace(0.1, 0.9, 81)])
    cover = (hit * np.array([sp_stats.binom.pmf(ks, n, p) for p in np.linspace(0.1, 0.9, 81)])
             ).sum(axis=1)
    assert abs(cover.mean() - (1 - NOMINAL)) <= TOL
    size = sum(sp_stats.binom.pmf(k, n, 0.5) for k in ks if st.score_p(int(k), n) < NOMINAL)
    assert abs(size - NOMINAL) <= TOL


def test_fisher_exact_test_never_exceeds_its_size():
    """Fisher's test (shown beside a comparison, deciding nothing) is conservative: its size
    at 20 seeds a side and three in four learning stays below 5%."""
    rng = np.random.default_rng(7)
    k = rng.binomial(20, 0.75, (2000, 2))
    rate = np.mean([st.fisher_p(int(a), 20, int(b), 20) < NOMINAL for a, b in k])
    assert rate <= NOMINAL


def test_the_cell_means_regression_holds_its_size_across_rows():
    """Eight rows (two tables of four, two 'policies' a table), each with its own level and
    spread of log regret, 5 seeds a row, and no policy effect (the contrast's true value is
    0): the regression's contrast rejects at 5%."""
    rng = np.random.default_rng(8)
    names = [f"T{t}.{r}" for t in (1, 2) for r in range(4)]
    cells = [c for c in names for _ in range(5)]
    weights = {c: 0.25 if int(c[-1]) < 2 else -0.25 for c in names}
    level = {c: rng.normal(11, 0.5) for c in names}
    shift = sum(weights[c] * level[c] for c in names)
    level = {c: v + (shift if weights[c] < 0 else 0.0) for c, v in level.items()}
    spread = {c: rng.uniform(0.1, 0.4) for c in names}
    ps = [st.cell_contrast(np.array([level[c] + spread[c] * rng.standard_normal()
                                     for c in cells]), cells, weights).p for _ in range(1000)]
    assert abs(np.mean(np.array(ps) < NOMINAL) - NOMINAL) <= TOL


@pytest.mark.parametrize("stall", [0.0, 0.1])
def test_the_wall_time_rule_holds_its_size_and_coverage_on_noisy_timings(stall):
    """Isolated timings of two runs of the same cost: lognormal noise of 3% per measurement
    and a drift of 5% shared by the pair's two measurements; with ``stall``, one measurement
    in ten also takes 40% longer (the machine busy for a moment). Over 6-repeat samples a
    difference either way is decided in 5% of them and the ratio's interval covers 1 in 95%
    (within 2 points); stalls make the rule more cautious, never less."""
    from rlstudy.report import plan

    rng = np.random.default_rng(7)
    decided, covered = [], []
    for _ in range(3000):
        drift = rng.lognormal(0, 0.05, 6)
        a, b = (drift * rng.lognormal(0, 0.03, 6) * np.where(rng.random(6) < stall, 1.4, 1.0)
                for _ in range(2))
        r = plan.wall_time(10 * a, 10 * b, "longer")
        decided.append(r.outcome in ("confirmed", "refuted"))
        covered.append(r.low <= 1.0 <= r.high)
    if stall == 0:
        assert abs(np.mean(decided) - NOMINAL) <= TOL
        assert abs(np.mean(covered) - (1 - NOMINAL)) <= TOL
    else:
        assert np.mean(decided) <= NOMINAL and np.mean(covered) >= 1 - NOMINAL


def test_the_band_width_bootstrap_covers_at_least_nominally():
    """The seed bootstrap of a band-width ratio (report.plan.band), on two runs with equal
    bands (20 seeds, 100 episodes): its 95% interval holds the true ratio 1 in at least 93%
    of simulated studies (measured: 98%, conservative), so it does not decide more often
    than its level says."""
    from rlstudy.report import plan

    rng = np.random.default_rng(0)
    hits = [1.0 >= (r := plan.band(rng.normal(0, 10, (20, 100)), rng.normal(0, 10, (20, 100)),
                                   "same", seed=i)).low and r.high >= 1.0 for i in range(150)]
    assert np.mean(hits) >= 0.93, np.mean(hits)
