"""rlstudy.report.text: one number format per quantity, intervals and lists as text."""

import math

from rlstudy.report import text as T
from rlstudy.stats import Interval


def test_numbers_are_formatted_one_way_per_quantity():
    from rlstudy.report import text as T

    assert T.fmt_regret(-1234.0) == "\u22121.2k" and T.fmt_regret(160185.8) == "160.2k"
    assert T.fmt_return(-100.0) == "\u2212100.0" and T.fmt_bar(-100.0) == "\u2212100"
    assert T.fmt_bar(475.0) == "475" and T.fmt_pct(-0.5) == "\u221250%"
    assert T.fmt_minutes(3732.0) == "62.2" and T.fmt_minutes(None) == "–"
    assert T.fmt_lr(1e-3) == "1e-3"  # an exponent keeps its hyphen: 1e-3, as in the configs
    assert T.fmt_number(-1e-5) == "\u22121e-05" and T.fmt_return(2.5, signed=True) == "+2.5"
    assert T.fmt_return(-2.5, signed=True) == "\u22122.5"


def test_counts_words_and_lists():
    assert (T.fmt_count(1, "run"), T.fmt_count(0, "item"), T.fmt_count(1800, "run")) == (
        "1 run", "0 items", "1,800 runs")
    assert (T.number_word(3), T.number_word(10), T.number_word(11), T.number_word(1234)) == (
        "Three", "Ten", "11", "1,234")
    assert [T.and_list(x) for x in ([], ["a"], ["a", "b"], ("a", "b", "c"))] == [
        "", "a", "a and b", "a, b and c"]


def test_p_values_probabilities_and_episodes():
    assert [T.fmt_p(p) for p in (0.5, 0.049, 0.0094, 0.0005)] == ["0.50", "0.049", "0.0094",
                                                                 "<0.001"]
    assert T.fmt_p(None) == T.fmt_p(math.nan) == T.fmt_prob(None) == "–"
    assert T.fmt_prob(0.854) == "0.85"
    assert T.fmt_episodes(1234.4) == "1,234" and T.fmt_episodes(-3) == "\u22123"
    assert T.minus("-1.5") == "\u22121.5" and T.minus("1e-05") == "1e-05"


def test_intervals_and_mean_plus_minus_std():
    ci = Interval(12.34, 10.06, 14.2)
    assert T.interval_text(ci) == "12.3 [10.1, 14.2]" and T.bounds_text(ci) == "[10.1, 14.2]"
    assert T.interval_text(Interval(1.0, -math.inf, math.inf)) == "1 [\u2212∞, ∞]"
    assert T.interval_text(None) == "–"
    assert T.interval_text(Interval(-1500.0, -2600.0, 400.0), T.fmt_regret) == \
        "\u22121.5k [\u22122.6k, 0.4k]"
    assert T.fmt_pm(1500.0, 260.0) == "1.5k ± 0.3k"
    assert T.fmt_pm(2.54, 0.31, T.fmt_return) == "2.5 ± 0.3"


def test_a_share_with_its_interval_reads_one_way():
    from rlstudy.report.text import fmt_share_of
    from rlstudy.stats import Interval

    assert fmt_share_of(5, 20, Interval(0.25, 0.0866, 0.4910)) == "5 of 20 (9–49%)"
    assert fmt_share_of(0, 5, Interval(0.0, 0.0, 0.5218)) == "0 of 5 (0–52%)"
