"""Claims: each verdict follows the data (opposite data, opposite verdict)."""

import numpy as np
import pandas as pd
import pytest

from rlstudy.report import claims as C

RNG = np.random.default_rng(0)


def curves(level: float, noise: float, seeds: int = 5, episodes: int = 200,
           start: int | None = None) -> np.ndarray:
    """[seeds, episodes]: a step from -500 to ``level`` at episode ``start`` (None: flat)."""
    m = np.full((seeds, episodes), float(level))
    if start is not None:
        m[:, :start] = -500.0
    return m + noise * RNG.standard_normal(m.shape)


def test_compare_means_by_hand():
    c = C.compare_means([1.0, 2.0, 3.0], [2.0, 3.0, 4.0])
    assert c.diff.estimate == pytest.approx(-1.0) and c.diff.low < 0 < c.diff.high
    assert c.std_a == pytest.approx(1.0) and c.pooled_std == pytest.approx(1.0)
    assert c.poi.estimate == pytest.approx(7 / 9)  # 1<2,3,4; 2<3,4; 3<4; ties 2=2, 3=3 half
    assert 0.2 < c.p_value < 0.5 and c.evidence == "not resolved with 3 seeds"
    far = C.compare_means([1, 1.1, 0.9], [10, 10.1, 9.9])
    assert far.evidence == "resolved" and far.poi.estimate == 1.0 and far.diff.high < 0
    one = C.compare_means([1.0], [2.0])
    assert np.isnan(one.p_value) and not one.resolved  # one seed a side resolves nothing
    assert C.compare_means([1.0] * 5, [2.0] * 20).evidence == "resolved"
    assert C.compare_means([1.0, 3.0], [2.0] * 20).evidence == "not resolved with 2 vs 20 seeds"


@pytest.mark.parametrize("flip", [False, True])
def test_lower_regret_follows_data(flip):
    a, b = [100.0, 110, 90, 105, 95], [200.0, 210, 190, 205, 195]
    if flip:
        a, b = b, a
    claim = C.lower_regret("s", "a beats b", a, b, "a", "b")
    assert claim.verdict is (not flip)
    assert claim.evidence == "resolved"
    assert "100.0" in claim.sentence and "200.0" in claim.sentence
    assert "95% bootstrap CI" in claim.sentence and "P(a lower)" in claim.sentence


def test_thin_evidence_is_said():
    claim = C.lower_regret("s", "t", [100.0, 300, 50, 250, 150], [160.0, 120, 310, 90, 200],
                           "a", "b")
    assert claim.evidence == "not resolved with 5 seeds"
    assert "not resolved with 5 seeds" in claim.sentence and "Welch p" in claim.sentence


@pytest.mark.parametrize("flip", [False, True])
def test_lower_variance_follows_data(flip):
    quiet, loud = curves(-100, 5.0), curves(-100, 80.0)
    a, b = (loud, quiet) if flip else (quiet, loud)
    claim = C.lower_variance("s", "baseline lowers variance", a, b, "with", "without")
    assert claim.verdict is (not flip)
    assert claim.numbers["band with"] < claim.numbers["band without"] or flip
    assert claim.evidence == "resolved"  # 5 vs 80 across-seed std
    same = C.lower_variance("s", "t", curves(-100, 40.0), curves(-100, 41.0), "a", "b")
    assert same.evidence == "not resolved with 5 seeds"


def test_similar_variance():
    assert C.similar_variance("s", "t", curves(0, 10.0), curves(0, 11.0), "a", "b").verdict
    assert not C.similar_variance("s", "t", curves(0, 10.0), curves(0, 40.0), "a", "b").verdict


@pytest.mark.parametrize("flip", [False, True])
def test_converges_sooner_follows_data(flip):
    fast, slow = curves(-80, 1.0, start=20), curves(-80, 1.0, start=120)
    a, b = (slow, fast) if flip else (fast, slow)
    claim = C.converges_sooner("s", "a sooner", a, b, "a", "b", threshold=-100.0, window=10)
    assert claim.verdict is (not flip)
    assert claim.numbers["median episode a"] == (129 if flip else 29)  # window 10: 20..29


def test_converges_sooner_undecided_when_never_reached():
    claim = C.converges_sooner("s", "t", curves(-300, 1.0), curves(-300, 1.0), "a", "b", -100.0)
    assert claim.verdict is None and "Neither" in claim.sentence


def test_solved():
    ok = C.solved("s", "t", {"a": curves(-80, 1.0), "b": curves(-90, 1.0)}, -100.0)
    assert ok.verdict and ok.evidence == "resolved" and "IQM" in ok.sentence
    claim = C.solved("s", "t", {"a": curves(-80, 1.0), "b": curves(-150, 1.0)}, -100.0)
    assert claim.verdict is False and "-150" in claim.sentence
    spread = np.array([-150.0, -50, -120, -80, -100])[:, None] * np.ones((1, 20))  # mean -100
    near = C.solved("s", "t", {"a": spread}, -100.0, window=5)
    assert near.evidence == "not resolved with 5 seeds"


def _dqn_rows(soft: list[float], eps: list[float]) -> pd.DataFrame:
    rows = [{"table": 1, "policy": "softmax", "regret_mean": r} for r in soft]
    rows += [{"table": 1, "policy": "epsilon_greedy", "regret_mean": r} for r in eps]
    return pd.DataFrame(rows)


def test_softmax_beats_epsilon_follows_data():
    assert C.softmax_beats_epsilon("s", "t", _dqn_rows([1, 2], [3, 4])).verdict is True
    claim = C.softmax_beats_epsilon("s", "t", _dqn_rows([3, 4], [1, 2]))
    assert claim.verdict is False and "0/4" in claim.sentence and claim.evidence == ""


def test_softmax_beats_epsilon_counts_resolved_pairs():
    rows = _dqn_rows([1, 2], [3, 4])
    rows["seed_regrets"] = [np.array([1.0, 1.1, 0.9]), np.array([2.0, 2.1, 1.9]),
                            np.array([3.0, 3.1, 2.9]), np.array([4.0, 0.0, 8.0])]
    claim = C.softmax_beats_epsilon("s", "t", rows)
    assert claim.numbers["resolved wins"] == 2  # the spread-out epsilon row resolves nothing
    assert claim.numbers["resolved losses"] == 0
    assert "2 pairs for softmax, 0 for epsilon-greedy, 2 not resolved" in claim.sentence
    assert claim.evidence == "not resolved with 3 seeds"


def test_resolved_pairs_that_favour_the_other_side_do_not_support_a_claim():
    # softmax wins 3 of 5 pairs by a hair, loses 2 clearly: supported, but not resolved
    rows = pd.DataFrame([{"table": 1, "policy": "softmax", "regret_mean": m,
                          "seed_regrets": np.array([m - 1, m, m + 1])}
                         for m in (99.0, 99.5, 99.8, 200.0, 300.0)]
                        + [{"table": 1, "policy": "epsilon_greedy", "regret_mean": 100.0,
                            "seed_regrets": np.array([60.0, 100.0, 140.0])}])
    claim = C.softmax_beats_epsilon("s", "t", rows)
    assert claim.verdict is True and claim.numbers["resolved wins"] == 0
    assert claim.numbers["resolved losses"] == 2 and claim.evidence.startswith("not resolved")


def test_spread_claims_need_two_seeds_and_treat_no_spread_as_equal():
    one, flat = curves(0, 5.0, seeds=1), np.zeros((4, 50))
    assert C.lower_variance("s", "t", one, curves(0, 5.0), "a", "b").verdict is None
    assert C.similar_variance("s", "t", curves(0, 5.0), one, "a", "b").verdict is None
    same = C.similar_variance("s", "t", flat, flat, "a", "b")
    assert same.verdict is True and same.numbers["ratio"] == 1.0


def test_equal_means_are_said_so():
    claim = C.lower_regret("s", "t", [1.0, 2.0], [2.0, 1.0], "a", "b")
    assert claim.verdict is False and claim.sentence.startswith("The mean regrets are equal")


def test_best_row_relation():
    """Ranked by total regret (the seed's measure); per episode only named beside it."""
    rows = pd.DataFrame({"row": [1, 2], "learning_rate": [1e-2, 1e-2],
                         "critic_learning_rate": [1e-2, 5e-3],
                         "regret_mean": [10.0, 5.0], "regret_per_episode_mean": [1.0, 2.0]})
    claim = C.best_row_relation("s", "t", rows, "lower")
    assert claim.verdict is True and "the best is row 1 (1 per episode)" in claim.sentence
    assert C.best_row_relation("s", "t", rows, "equal").verdict is False
    rows["regret_mean"] = [5.0, 10.0]
    assert C.best_row_relation("s", "t", rows, "equal").verdict is True
    by_episode = C.best_row_relation("s", "t", rows, "equal", score="regret_per_episode_mean")
    assert by_episode.verdict is True


def test_short_rows_lowest_regret_per_episode():
    rows = pd.DataFrame({"table": [5, 5], "row": [1, 2], "episodes": [1000, 500],
                         "regret_per_episode_mean": [300.0, 100.0]})
    assert C.short_rows_lowest_regret_per_episode("s", "t", rows).verdict is True
    rows["regret_per_episode_mean"] = [100.0, 300.0]
    assert C.short_rows_lowest_regret_per_episode("s", "t", rows).verdict is False
    rows["episodes"] = [500, 500]
    assert C.short_rows_lowest_regret_per_episode("s", "t", rows).verdict is None


def test_smoother_with_more_seeds():
    few, many = curves(0, 50.0, seeds=2), curves(0, 50.0, seeds=40)
    assert C.roughness(many) < C.roughness(few)
    claim = C.smoother_with_more_seeds("s", "t", {"a": few}, {"a": many})
    assert claim.verdict is True and claim.evidence == "resolved"
    assert "2-seed subsets of the 40-seed run" in claim.sentence
    assert C.smoother_with_more_seeds("s", "t", {"a": many}, {"a": few}).verdict is False
    assert C.smoother_with_more_seeds("s", "t", {"a": few}, {"b": many}).verdict is None
    # a quiet 5-seed run against a noisy 10-seed one: clearly not smoother with more seeds
    quiet = C.smoother_with_more_seeds("s", "t", {"a": curves(0, 5.0)}, {"a": many[:10]})
    assert quiet.verdict is False and quiet.evidence == "resolved"
    # two runs alike: the 10-seed mean is smoother than some 5-seed means of it, not most
    alike = C.smoother_with_more_seeds("s", "t", {"a": many[:5]}, {"a": many[5:10]})
    assert alike.evidence == "not resolved with 5 seeds"


def test_wall_time_relation():
    assert C.wall_time_relation("s", "t", 2.0, 1.0, "a", "b", "longer").verdict is True
    assert C.wall_time_relation("s", "t", 1.0, 2.0, "a", "b", "longer").verdict is False
    assert C.wall_time_relation("s", "t", 1.0, 1.1, "a", "b", "similar").verdict is True
    assert C.wall_time_relation("s", "t", 1.0, 3.0, "a", "b", "similar").verdict is False


def test_band_width_by_hand():
    m = np.array([[0.0, 0.0], [2.0, 4.0]])
    assert C.band_width(m) == pytest.approx((np.sqrt(2) + np.sqrt(8)) / 2)
    assert C.band_width(m[:1]) == 0.0
