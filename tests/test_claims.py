"""Claims: each verdict follows the data: opposite data, opposite verdict; thin or equal data,
inconclusive (three outcomes, one rule)."""

import math

import numpy as np
import pandas as pd
import pytest

from rlstudy.report import claims as C
from rlstudy.report.verdicts import (at_least, combine, compare_means, directional, within)
from rlstudy.stats import Interval

RNG = np.random.default_rng(0)
LOW, HIGH = [100.0, 110, 90, 105, 95], [200.0, 210, 190, 205, 195]
NOISY_A, NOISY_B = [100.0, 300, 50, 250, 150], [160.0, 120, 310, 90, 200]


def curves(level: float, noise: float, seeds: int = 5, episodes: int = 200,
           start: int | None = None) -> np.ndarray:
    """[seeds, episodes]: a step from -500 to ``level`` at episode ``start`` (None: flat)."""
    m = np.full((seeds, episodes), float(level))
    if start is not None:
        m[:, :start] = -500.0
    return m + noise * RNG.standard_normal(m.shape)


def test_the_rule_by_hand():
    assert directional(Interval(-2, -3, -1), "below") == "confirmed"
    assert directional(Interval(2, 1, 3), "below") == "refuted"
    assert directional(Interval(0, -1, 1), "below") == "inconclusive"
    assert directional(Interval(2, 1, 3), "above") == "confirmed"
    assert within(Interval(1, 0.9, 1.1), 0.5, 2) == "confirmed"
    assert within(Interval(5, 4, 6), 0.5, 2) == "refuted"
    assert within(Interval(1.5, 1, 3), 0.5, 2) == "inconclusive"
    assert at_least(Interval(300, 250, 350), 195) == "confirmed"
    assert at_least(Interval(100, 50, 150), 195) == "refuted"
    assert combine(["confirmed", "confirmed"], "all") == "confirmed"
    assert combine(["confirmed", "refuted"], "all") == "refuted"
    assert combine(["confirmed", "inconclusive"], "all") == "inconclusive"
    assert combine(["confirmed", "confirmed", "refuted"], "majority") == "confirmed"
    assert combine(["confirmed", "refuted", "inconclusive"], "majority") == "inconclusive"


def test_compare_means_by_hand():
    c = compare_means([1.0, 2.0, 3.0], [2.0, 3.0, 4.0])
    assert c.diff.estimate == pytest.approx(-1.0) and c.diff.low < 0 < c.diff.high
    assert c.poi == pytest.approx(7 / 9)  # 1<2,3,4; 2<3,4; 3<4; ties 2=2, 3=3 half
    assert 0.2 < c.p_value < 0.5 and c.verdict == "inconclusive"
    far = compare_means([1, 1.1, 0.9], [10, 10.1, 9.9])
    assert far.verdict == "confirmed" and far.poi == 1.0 and far.p_value < 0.05
    one = compare_means([1.0], [2.0])
    assert math.isnan(one.p_value) and one.verdict == "inconclusive"  # one seed decides nothing
    assert far.relative.estimate == pytest.approx(0.9, abs=0.01)  # (10 - 1) / 10, as claimed


@pytest.mark.parametrize(("a", "b", "want"), [(LOW, HIGH, "confirmed"), (HIGH, LOW, "refuted"),
                                              (NOISY_A, NOISY_B, "inconclusive")])
def test_lower_values_three_outcomes(a, b, want):
    claim = C.lower_values("s", "a beats b", a, b, "a", "b")
    assert claim.verdict == want
    assert claim.estimate.endswith("(a − b)") and "k [" in claim.estimate
    assert (claim.p_value < 0.05) == (want != "inconclusive")
    assert "0.1k vs b 0.2k" in claim.sentence or want != "confirmed"


@pytest.mark.parametrize("flip", [False, True])
def test_lower_spread_follows_data(flip):
    quiet = [100.0, 101, 99, 100.5, 99.5]
    loud = [50.0, 150, 100, 200, 0]
    a, b = (loud, quiet) if flip else (quiet, loud)
    claim = C.lower_spread("s", "baseline lowers variance", a, b, "with", "without")
    assert claim.verdict == ("refuted" if flip else "confirmed")
    assert (claim.effect.estimate > 0) is (not flip)


def test_similar_spread():
    same = C.similar_spread("s", "t", list(np.linspace(0, 10, 40)), list(np.linspace(0, 10.5, 40)),
                            "a", "b")
    assert same.verdict == "confirmed"
    apart = C.similar_spread("s", "t", list(np.linspace(0, 1, 40)), list(np.linspace(0, 10, 40)),
                             "a", "b")
    assert apart.verdict == "refuted"
    thin = C.similar_spread("s", "t", [1.0, 2, 3], [1.0, 2.5, 3.5], "a", "b")
    assert thin.verdict == "inconclusive"
    assert C.similar_spread("s", "t", [1.0], [2.0, 3.0], "a", "b").verdict == "inconclusive"


@pytest.mark.parametrize("flip", [False, True])
def test_sooner_follows_data(flip):
    early, late = curves(480, 5, start=40), curves(480, 5, start=150)
    a, b = (late, early) if flip else (early, late)
    claim = C.sooner("s", "a converges sooner", a, b, "a", "b", threshold=195, window=20)
    assert claim.verdict == ("refuted" if flip else "confirmed")


def test_sooner_is_inconclusive_when_never_reached():
    claim = C.sooner("s", "t", curves(0, 5), curves(0, 5), "a", "b", threshold=195, window=20)
    assert claim.verdict == "inconclusive" and "no seed reaches" in claim.sentence


def test_about_and_solved_three_outcomes():
    near, far = curves(250, 5), curves(480, 5)
    wide = np.vstack([curves(100, 5, seeds=2), curves(400, 5, seeds=2)])
    about = lambda m: C.about("s", "t", {"a": m.mean(axis=1)}, 250.0, "return", str)  # noqa
    assert (about(near).verdict, about(far).verdict, about(wide).verdict) == (
        "confirmed", "refuted", "inconclusive")
    solved = lambda m: C.solved("s", "t", {"a": m}, 195.0)  # noqa: E731
    assert (solved(far).verdict, solved(curves(50, 5)).verdict, solved(wide).verdict) == (
        "confirmed", "refuted", "inconclusive")
    ev = C.solved("s", "t", {"a": far}, 195.0, evaluation={"a": np.array([100.0, 90, 110])})
    assert "greedy evaluation 100.0: refuted" in ev.sentence


def _rows(soft, eps, table=1):
    out = []
    for k, (policy, regrets) in enumerate([("softmax", r) for r in soft] +
                                          [("epsilon_greedy", r) for r in eps]):
        out.append({"table": table, "row": k + 1, "policy": policy,
                    "regret_mean": float(np.mean(regrets)), "seed_regrets": np.asarray(regrets)})
    return pd.DataFrame(out)


@pytest.mark.parametrize(("soft", "eps", "want"), [([LOW], [HIGH, HIGH], "confirmed"),
                                                   ([HIGH], [LOW, LOW], "refuted"),
                                                   ([NOISY_A], [NOISY_B, NOISY_B], "inconclusive")])
def test_pairs_claim_three_outcomes(soft, eps, want):
    rows = _rows(soft, eps)
    pairs = [("T1", compare_means(s["seed_regrets"], e["seed_regrets"]))
             for _, s in rows[rows["policy"] == "softmax"].iterrows()
             for _, e in rows[rows["policy"] == "epsilon_greedy"].iterrows()]
    claim = C.pairs_claim("s", "softmax better", pairs, "softmax", "epsilon-greedy")
    assert claim.verdict == want and claim.numbers["pairs"] == 2


def test_best_row_relation():
    rows = pd.DataFrame({"row": [1, 2], "learning_rate": [1e-2, 1e-2],
                         "critic_learning_rate": [5e-3, 1e-2],
                         "regret_mean": [np.mean(LOW), np.mean(HIGH)],
                         "seed_regrets": [np.asarray(LOW), np.asarray(HIGH)]})
    assert C.best_row_relation("s", "t", rows, "lower").verdict == "confirmed"
    assert C.best_row_relation("s", "t", rows, "equal").verdict == "refuted"
    close = rows.assign(seed_regrets=[np.asarray(NOISY_A), np.asarray(NOISY_B)],
                        regret_mean=[np.mean(NOISY_A), np.mean(NOISY_B)])
    assert C.best_row_relation("s", "t", close, "lower").verdict == "inconclusive"


def test_best_row_relation_compares_across_the_relation():
    """Rows 1 and 2 both have equal rates and cannot be told apart; row 3 (unequal) is clearly
    worse: 'the best row has equal rates' is confirmed against row 3, not left open by the
    tie between 1 and 2 (which would hold the claim whichever won)."""
    rows = pd.DataFrame({"row": [1, 2, 3], "learning_rate": [1e-2, 1e-3, 1e-2],
                         "critic_learning_rate": [1e-2, 1e-3, 1e-3],
                         "regret_mean": [np.mean(LOW), np.mean(LOW) + 1, np.mean(HIGH)],
                         "seed_regrets": [np.asarray(LOW), np.asarray(LOW)[::-1] + 1,
                                          np.asarray(HIGH)]})
    claim = C.best_row_relation("s", "t", rows, "equal")
    assert claim.verdict == "confirmed" and "row 3" in claim.sentence
    assert claim.estimate.startswith(f"row {int(rows.sort_values('regret_mean').iloc[0]['row'])} − row 3")
    assert C.best_row_relation("s", "t", rows, "lower").verdict == "refuted"


def test_short_rows_best():
    rows = pd.DataFrame({"table": [5, 5], "row": [1, 2], "episodes": [1000, 500],
                         "regret_per_episode_mean": [np.mean(HIGH) / 1000, np.mean(LOW) / 500],
                         "seed_regrets": [np.asarray(HIGH) * 10, np.asarray(LOW)]})
    assert C.short_rows_best("s", "t", rows).verdict == "confirmed"
    flipped = rows.assign(seed_regrets=[np.asarray(LOW), np.asarray(HIGH) * 10],
                          regret_per_episode_mean=[np.mean(LOW) / 1000, np.mean(HIGH) / 50])
    assert C.short_rows_best("s", "t", flipped).verdict == "refuted"


def test_smoother_with_more_seeds():
    few = {"a": curves(-100, 40, seeds=5)}
    many = {"a": curves(-100, 40, seeds=20)}
    assert C.smoother_with_more_seeds("s", "t", few, many).verdict == "confirmed"
    rough = {"a": curves(-100, 40, seeds=20) * np.where(np.arange(200) % 2, 3, -1)}
    assert C.smoother_with_more_seeds("s", "t", few, rough).verdict != "confirmed"


def test_wall_time():
    assert C.wall_time("s", "t", 1.0, 1.1, "a", "b", "similar").verdict == "confirmed"
    assert C.wall_time("s", "t", 3.0, 1.0, "a", "b", "similar").verdict == "refuted"
    assert C.wall_time("s", "t", 2.0, 1.0, "a", "b", "longer").verdict == "confirmed"
    assert C.wall_time("s", "t", 1.0, 2.0, "a", "b", "longer").verdict == "refuted"
    assert C.wall_time("s", "t", 1.05, 1.0, "a", "b", "longer").verdict == "inconclusive"


def test_holm_keeps_only_what_survives_the_family():
    strong = C.lower_values("s", "strong", [1, 1.1, 0.9, 1.05], [10, 10.1, 9.9, 10.05], "a", "b")
    weak = C.lower_values("s", "weak", [1.0, 2, 3, 1.5, 2.5], [2.2, 3.1, 4.2, 2.8, 3.6], "a", "b")
    assert weak.verdict == "confirmed" and 0.01 < weak.p_value < 0.05
    family = C.with_holm([strong] + [weak] * 5)
    assert family[0].holm == "confirmed" and family[1].holm == "inconclusive"
    table = C.claims_table(family)
    assert list(table.columns) == ["Claim", "The original", "Our estimate [95% CI]", "P(impr.)",
                                   "p", "Verdict", "Holm"]
