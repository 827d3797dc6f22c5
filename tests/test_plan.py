"""The analysis plan's rule on hand-made data: each of the four outcomes, a clipped interval,
a censored side, a bimodal side, Holm over the checks and the two codes' plain reading."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rlstudy.report import plan

RNG = np.random.default_rng(0)
LOW = np.array([100.0, 110, 90, 105, 95])
HIGH = np.array([200.0, 210, 190, 205, 195])
NOISY_A, NOISY_B = np.array([100.0, 300, 50, 250, 150]), np.array([160.0, 120, 310, 90, 200])


def test_the_rule_by_hand():
    assert plan.decide("directional", True, 0.01, math.nan) == ("confirmed", 0.01)
    assert plan.decide("directional", False, 0.01, math.nan) == ("refuted", 0.01)
    assert plan.decide("directional", True, 0.5, 0.02) == ("equivalent", 0.02)
    assert plan.decide("directional", True, 0.5, 0.3) == ("inconclusive", 0.3)
    assert plan.decide("same", True, 0.01, 0.6) == ("refuted", 0.01)
    assert plan.decide("same", True, 0.6, 0.01) == ("equivalent", 0.01)
    assert plan.decide("same", True, math.nan, math.nan)[0] == "inconclusive"


@pytest.mark.parametrize(("a", "b", "want"), [(LOW, HIGH, "confirmed"), (HIGH, LOW, "refuted"),
                                              (NOISY_A, NOISY_B, "inconclusive")])
def test_lower_three_outcomes_on_unimodal_seeds(a, b, want):
    r = plan.lower(a, b, mixture=False)
    assert r.outcome == want and r.test.startswith("Welch")
    assert (r.p < 0.05) == (want != "inconclusive")
    assert r.low < r.estimate < r.high
    if want == "inconclusive":
        assert r.reason.startswith("would need about")


def test_a_negligible_difference_is_equivalent():
    a, b = 1000 + RNG.normal(0, 10, 20), 1000 + RNG.normal(0, 10, 20)
    r = plan.lower(a, b, mixture=False)
    assert r.outcome == "equivalent" and r.p < 0.05  # TOST at ±10% of b's mean


def test_a_bimodal_side_is_decided_by_a_permutation_test_and_never_equivalent():
    never = 250e3
    a = np.array([80e3, 82e3, 79e3, 81e3, 80.5e3, 79.5e3, 80.2e3, 80.8e3, 81.5e3, 78.8e3])
    b = np.where(np.arange(10) < 5, never, a + 20e3)  # half its seeds never learn
    r = plan.lower(a, b, mixture=True)
    assert r.test.startswith("permutation") and r.outcome == "confirmed"
    same = plan.lower(a, a[::-1], mixture=True)
    assert same.outcome == "inconclusive"  # no TOST on a mixture, however close


def test_about_a_value_four_ways_and_a_clipped_interval():
    near, far = 250 + RNG.normal(0, 5, 10), 480 + RNG.normal(0, 5, 10)
    assert plan.about_mean(near, 250.0).outcome == "equivalent"
    assert plan.about_mean(far, 250.0).outcome == "refuted"
    assert plan.about_mean(np.array([100.0, 400, 150, 380]), 250.0).outcome == "inconclusive"
    cut = plan.about_mean(np.array([500.0, 500, 480, 200, 500]), 450.0, limits=(0.0, 500.0))
    assert cut.clipped and cut.high == 500.0 and cut.outcome == "inconclusive"
    assert "past the possible values" in cut.reason


def test_above_a_bar_by_the_mean_or_by_the_fraction_of_seeds():
    assert plan.above(np.array([300.0, 320, 310, 305, 290]), 195.0, False).outcome == "confirmed"
    assert plan.above(np.array([100.0, 120, 110, 105, 90]), 195.0, False).outcome == "refuted"
    mix = np.array([-80.0] * 3 + [-500.0] * 17)
    r = plan.above(mix, -100.0, mixture=True)
    assert r.outcome == "refuted" and r.test.startswith("Wilson") and r.high < 0.5
    clipped = plan.above(np.array([500.0, 500, 499, 200, 500]), 195.0, False, (0.0, 500.0))
    assert clipped.clipped and clipped.outcome == "inconclusive"


def _times(first: list[int], horizon: int = 500) -> tuple[np.ndarray, np.ndarray]:
    t = np.array(first, np.float64)
    return np.minimum(t, horizon), t < horizon


def test_sooner_on_censored_times_uses_log_rank():
    early, late = _times([40, 50, 45, 60, 55, 48, 52, 58, 43, 61]), _times([500] * 8 + [300, 350])
    r = plan.sooner(*early, *late, 500.0)
    assert r.test == "log-rank" and r.outcome == "confirmed"
    assert r.clipped and not math.isfinite(r.estimate)  # late's median lies past the run
    assert plan.sooner(*late, *early, 500.0).outcome == "refuted"
    none = plan.sooner(*_times([500] * 5), *_times([500] * 5), 500.0)
    assert none.outcome == "inconclusive" and "no seed" in none.reason


def test_about_a_time_with_a_censored_upper_end_decides_nothing():
    inside = plan.about_time(*_times(list(range(190, 211))), 200.0, 500.0)
    assert inside.outcome == "equivalent" and not inside.clipped and math.isnan(inside.p)
    half = plan.about_time(*_times([150, 180, 200, 220, 250] + [500] * 5), 200.0, 500.0)
    assert half.clipped and half.outcome == "inconclusive"
    late = plan.about_time(*_times(list(range(440, 461))), 200.0, 500.0)
    assert late.outcome == "refuted"


def test_spread_needs_ten_seeds_and_is_robust_to_one_outlier():
    quiet, loud = RNG.normal(0, 1, 20), RNG.normal(0, 5, 20)
    assert plan.spread(quiet, loud, "lower").outcome == "confirmed"
    assert plan.spread(loud, quiet, "lower").outcome == "refuted"
    few = plan.spread(quiet[:5], loud[:5], "lower")
    assert few.outcome == "inconclusive" and "10 seeds" in few.reason
    one = quiet.copy()
    one[0] = 40.0  # one outlier does not make a spread "larger"
    assert plan.spread(one, RNG.normal(0, 1, 20), "lower").outcome == "inconclusive"
    assert plan.spread(quiet, loud, "same").outcome == "refuted"


def test_holm_over_every_check_and_the_headline():
    strong = plan.lower(LOW, HIGH, False)
    weak = plan.lower(np.array([1.0, 2, 3, 1.5, 2.5]), np.array([2.2, 3.1, 4.2, 2.8, 3.6]), False)
    assert weak.outcome == "confirmed" and 0.01 < weak.p < 0.05
    none = plan.no_test("x", "none", "confirmed", "decided otherwise", (0, 0))
    p_holm, heads = plan.adjust([strong, weak, weak, weak, none])
    assert heads == ["confirmed", "inconclusive", "inconclusive", "inconclusive", "confirmed"]
    assert math.isnan(p_holm[-1]) and p_holm[0] == pytest.approx(4 * strong.p)
    why = plan.with_reason(weak, heads[1], p_holm[1])
    assert why.startswith("confirmed before Holm") and "would need" in why


@pytest.mark.parametrize(("kind", "ours", "replica", "want"), [
    ("directional", "confirmed", "confirmed", "true of both codes"),
    ("directional", "refuted", "confirmed", "true of the original's code only"),
    ("directional", "confirmed", "equivalent", "true of the corrected code only"),
    ("same", "refuted", "refuted", "true of neither"),
    ("same", "equivalent", "equivalent", "true of both codes"),
    ("directional", "confirmed", "inconclusive", "undecided"),
    ("directional", "confirmed", None, "undecided")])
def test_the_plain_reading_of_both_codes(kind, ours, replica, want):
    assert plan.reading(kind, ours, replica) == want


def test_seeds_needed_grows_as_the_effect_fades():
    assert plan.seeds_needed(0.2, 5).startswith("about")
    assert int(plan.seeds_needed(0.5, 5).split()[1]) > int(plan.seeds_needed(0.2, 5).split()[1])
    assert plan.seeds_needed(math.nan, 5) == "more seeds"


def test_wall_time_four_ways_on_paired_repeats():
    a = np.array([10.0, 10.4, 9.8, 10.1, 10.2, 9.9])
    noise = np.array([1.01, 0.99, 1.02, 0.98, 1.0, 1.01])
    same = plan.wall_time(a, a * noise, "same")
    assert same.outcome == "equivalent" and 0.95 < same.estimate < 1.05
    assert same.low < same.estimate < same.high
    slower = plan.wall_time(a, 1.3 * a * noise, "same")
    assert slower.outcome == "refuted" and slower.estimate == pytest.approx(1.3, rel=0.02)
    assert plan.wall_time(a, 1.3 * a * noise, "longer").outcome == "confirmed"
    assert plan.wall_time(a, a / 1.3 * noise, "longer").outcome == "refuted"
    assert plan.wall_time(a, a * noise, "longer").outcome == "equivalent"  # negligible
    wild = plan.wall_time(a, a * np.array([0.7, 1.4, 0.9, 1.3, 0.8, 1.2]), "longer")
    assert wild.outcome == "inconclusive" and wild.reason.endswith("repeats")


def test_band_width_is_what_the_original_drew_and_its_ratio_is_bootstrapped():
    """The ±1 std band's width (mean over episodes of the across-seed std): a much narrower
    band is confirmed, a wider one refuted; two alike are equivalent within ±25% once there
    are enough seeds; the same runs give the same interval."""
    g = np.random.default_rng(7)
    wide = g.normal(0.0, 10.0, (20, 200))
    narrow = g.normal(0.0, 3.0, (20, 200))
    same = g.normal(0.0, 10.0, (20, 200))
    assert plan.band_width(wide) == pytest.approx(wide.std(axis=0, ddof=1).mean())
    r = plan.band(narrow, wide, "much lower")
    assert r.outcome == "confirmed" and r.high < 0.75 and r.n_a == 20
    assert plan.band(wide, narrow, "much lower").outcome == "refuted"
    eq = plan.band(same, wide, "same")
    assert eq.outcome == "equivalent" and 0.75 < eq.low < eq.high < 1.25
    assert plan.band(narrow, wide, "same").outcome == "refuted"
    assert plan.band(same, wide, "same") == eq  # a fixed bootstrap stream


def test_wall_time_is_compared_per_environment_step_with_the_about_margin():
    """b takes twice as long over twice the steps: the same per step, so 'about the same'
    is equivalent (±25%) and 'longer' is not confirmed."""
    g = np.random.default_rng(3)
    per_step = 1e-3 * (1 + 0.02 * g.standard_normal(12))
    a, b = per_step, per_step * (1 + 0.02 * g.standard_normal(12))
    same = plan.wall_time(a, b, "same")
    assert same.outcome == "equivalent" and "±25%" in same.test and "per step" in same.test
    assert plan.wall_time(a, b, "longer").outcome != "confirmed"
    assert plan.wall_time(a, 1.5 * b, "same").outcome == "refuted"


def test_a_slightly_claim_is_not_contradicted_by_a_negligible_difference():
    assert plan.supports("slightly", "equivalent") is True
    assert plan.supports("directional", "equivalent") is False
    assert plan.supports("slightly", "refuted") is False
    assert plan.reading("slightly", "equivalent", "confirmed") == "true of both codes"


def test_the_seeds_a_claim_would_need_decide_it_at_holms_worst_case_level():
    """Data shaped like a 5-seed row pair whose difference Welch's test leaves undecided:
    at the seeds :func:`plan.seeds_for` names (from the observed p, at α / m), the real
    check function (:func:`plan.lower`) decides at least 80% of simulated studies whose
    true effect and spread are the observed ones."""
    g = np.random.default_rng(11)
    mean_a, mean_b, sd = 100_000.0, 130_000.0, 25_000.0  # a 1.2-sd effect, like T1.1 / T2.1
    a, b = g.normal(mean_a, sd, 5), g.normal(mean_b, sd, 5)
    r = plan.lower(a, b, mixture=False)
    level = plan.ALPHA / 30  # Holm's worst case over 30 checks with a p-value
    n = plan.seeds_for(r.p, 5, level, r.one_sided)
    assert n is not None and 5 < n < 200
    # the effect the check saw, taken as true (its own estimate and pooled spread)
    d, s = float(a.mean() - b.mean()), float(np.sqrt((a.var(ddof=1) + b.var(ddof=1)) / 2))
    decided = [plan.lower(g.normal(mean_b + d, s, n), g.normal(mean_b, s, n), False).p < level
               for _ in range(300)]
    assert np.mean(decided) >= 0.8, (n, np.mean(decided))
    # and fewer seeds than that would not do
    fewer = max(3, n // 2)
    short = [plan.lower(g.normal(mean_b + d, s, fewer), g.normal(mean_b, s, fewer), False).p
             < level for _ in range(300)]
    assert np.mean(short) < 0.8


def test_seeds_for_reads_a_one_sided_p_as_one_sided():
    two = plan.seeds_for(0.10, 10, 0.01, one_sided=False)
    one = plan.seeds_for(0.10, 10, 0.01, one_sided=True)
    assert two is not None and one is not None and one > two  # weaker evidence: more seeds
    assert plan.seeds_for(float("nan"), 10) is None and plan.seeds_for(0.5, 1) is None
    assert plan.seeds_for(0.04, 10, 0.05) > 10  # never fewer seeds than it has
