"""Claims: each check reads the analysis plan's result and says what it found; opposite data,
opposite verdict; thin data, inconclusive with what it would need; Holm over the list."""

import math
from dataclasses import replace as _replace

import numpy as np
import pytest

from rlstudy.report import claims as C
from rlstudy.report import claims_words as W
from rlstudy.report import plan
from rlstudy.report.plan import Result
from rlstudy.report.text import fmt_regret

RNG = np.random.default_rng(0)
LOW, HIGH = np.array([100.0, 110, 90, 105, 95]), np.array([200.0, 210, 190, 205, 195])
ALL = np.ones(5, bool)


def curves(level: float, noise: float, seeds: int = 5, episodes: int = 200,
           start: int | None = None) -> np.ndarray:
    """[seeds, episodes]: a step from -500 to ``level`` at episode ``start`` (None: flat)."""
    m = np.full((seeds, episodes), float(level))
    if start is not None:
        m[:, :start] = -500.0
    return m + noise * RNG.standard_normal(m.shape)


@pytest.mark.parametrize(("a", "b", "want"), [(LOW, HIGH, "confirmed"), (HIGH, LOW, "refuted")])
def test_values_claim_follows_the_data(a, b, want):
    c = C.values_claim("x/y", "s", "a beats b", a, b, (ALL, ALL), ("a", "b"), ("r1", "r2"))
    assert c.verdict == c.raw == want and c.runs == ("r1", "r2")
    assert c.estimate.endswith("(a − b)") and "k [" in c.estimate
    assert (c.effect.estimate > 0) is (want == "confirmed")
    assert "Welch" in c.sentence and "Fisher" not in c.sentence


def test_a_side_with_a_seed_that_never_learns_is_a_mixture():
    dead = np.array([True, True, True, True, False])
    c = C.values_claim("x/y", "s", "t", LOW, HIGH, (ALL, dead), ("a", "b"), ())
    assert c.result.test.startswith("permutation")
    assert "seeds that learn: a 5 of 5" in c.sentence and "b 4 of 5" in c.sentence
    assert "Fisher p" in c.sentence


def test_sooner_claim_censors_seeds_that_never_reach():
    early, late = curves(480, 5, seeds=10, start=40), curves(480, 5, seeds=10, start=150)
    late[:4] = -500.0  # four seeds never get there: censored at the run's length
    c = C.sooner_claim("x/y", "s", "a sooner", early, late, ("a", "b"), 195, 20, ())
    assert c.verdict == "confirmed" and "6 of 10" in c.sentence and "log-rank" in c.sentence
    times, reached = C.first_reaching(late, 195, 20)
    assert (times[:4] == 200).all() and not reached[:4].any()


def test_about_and_solved_claims_four_ways():
    near, far = curves(250, 5, seeds=10), curves(480, 5, seeds=10)
    about = lambda m: C.about_claim("x/y", "s", "t", {"a": m.mean(axis=1)}, 250.0,  # noqa
                                    "return", str, ())
    assert (about(near).verdict, about(far).verdict) == ("equivalent", "refuted")
    finals = {"a": far[:, -100:].mean(axis=1), "b": near[:, -100:].mean(axis=1)}
    learned = {"a": np.ones(10, bool), "b": np.ones(10, bool)}
    ok = C.solved_claim("x/y", "s", "t", finals, learned, 195.0, str, ())
    assert ok.verdict == "confirmed" and "mean" in ok.sentence
    dead = {"a": np.ones(10, bool), "b": np.arange(10) < 1}
    mixed = {"a": finals["a"], "b": np.where(np.arange(10) < 1, 250.0, -500.0)}
    no = C.solved_claim("x/y", "s", "t", mixed, dead, 195.0, str, ())
    assert no.verdict == "refuted" and "1 of 10 seeds clear it" in no.sentence


def test_both_is_an_intersection_union_test():
    yes = plan.lower(LOW, HIGH, False)
    maybe = plan.lower(np.array([100.0, 300, 50, 250, 150]), np.array([160.0, 120, 310, 90, 200]),
                       False)
    assert C.both([yes, yes]).outcome == "confirmed"
    assert C.both([yes, maybe]).outcome == "inconclusive" and C.both([yes, maybe]).p == maybe.p
    no = plan.lower(HIGH, LOW, False)
    assert C.both([yes, no]).outcome == "refuted" and C.both([yes, no]).p == 2 * no.p


def test_time_claim_marks_a_censored_interval():
    m = curves(-80, 5, seeds=10, episodes=300, start=200)
    m[:6] = -500.0  # most seeds never reach -100: the median lies past the run
    c = C.time_claim("x/y", "s", "t", m, "a", -100.0, 20, 200.0, ())
    assert c.verdict == "inconclusive" and c.result.clipped and "†" in c.estimate


def test_smoother_with_more_seeds():
    few, many = {"a": curves(-100, 40, seeds=5)}, {"a": curves(-100, 40, seeds=20)}
    c = C.smoother_with_more_seeds("x/y", "s", "t", few, many, ())
    assert c.verdict == "confirmed" and math.isnan(c.p_value)
    rough = {"a": curves(-100, 40, seeds=20) * np.where(np.arange(200) % 2, 3, -1)}
    assert C.smoother_with_more_seeds("x/y", "s", "t", few, rough, ()).verdict != "confirmed"


def test_missing_and_untestable_claims_say_why():
    m = C.missing_claim("x/y", "s", "t", "params/x-fresh.yaml")
    assert m.verdict == "inconclusive" and m.reason == "awaiting its runs: params/x-fresh.yaml"
    u = C.untestable_claim("x/z", "s", "t", "timed once on a shared machine", ("r",))
    assert u.reason.startswith("not testable from these runs") and u.result.test == "none"


def test_holm_sets_the_headline_and_the_table_shows_both():
    strong = C.values_claim("x/a", "s", "strong", LOW, HIGH, (ALL, ALL), ("a", "b"), ())
    weak = C.values_claim("x/b", "s", "weak", np.array([1.0, 2, 3, 1.5, 2.5]),
                          np.array([2.2, 3.1, 4.2, 2.8, 3.6]), (ALL, ALL), ("a", "b"), ())
    family = C.with_holm([strong] + [weak] * 5)
    assert family[0].verdict == "confirmed"
    assert family[1].raw == "confirmed" and family[1].verdict == "inconclusive"
    assert family[1].reason.startswith("confirmed before Holm")
    table = C.claims_table(family)
    assert list(table.columns) == ["Claim", "The original", "Our estimate [95% CI]", "Test",
                                   "p / Holm", "Verdict", "Unadjusted"]



def _timings(cid: str, runs: tuple[str, str], factor: float, hashes: tuple[str, str],
             series: str = "study", repeats: int = 6):
    import pandas as pd

    rng = np.random.default_rng(3)
    rows = []
    for r in range(repeats):
        base = 10.0 * rng.lognormal(0, 0.02)
        for side, run, f, h in (("a", runs[0], 1.0, hashes[0]), ("b", runs[1], factor,
                                                                   hashes[1])):
            rows.append({"claim_id": cid, "series": series, "side": side, "run_id": run,
                         "repeat": r, "episodes": 40, "n_seeds": 5, "seed_steps": 100,
                         "wall_s": base * f * rng.lognormal(0, 0.01), "cpu_s": 1.0,
                         "load_before": 0.2, "inputs_hash": h})
    return pd.DataFrame(rows)


def test_wall_time_claim_reads_isolated_timings():
    runs = ("a-run", "b-run")
    t = _timings("x/wall-time", runs, 1.3, ("h", "h"))
    longer = C.wall_time_claim("x/wall-time", "s", "t", t, ("without", "with"), runs, "longer",
                               (1000.0, 1500.0))
    assert longer.verdict == "confirmed" and 1.2 < longer.result.estimate < 1.4
    assert "6 alternating repeats of the first 40 episodes, all 5 seeds" in longer.sentence
    assert "1.50× the seed-steps" in longer.sentence
    same = C.wall_time_claim("x/wall-time", "s", "t", _timings("x/wall-time", runs, 1.0,
                                                               ("h", "h")),
                             ("type 1", "type 2"), runs, "same", (1000.0, 1000.0))
    assert same.verdict == "equivalent" and C.timed_alone([same])
    assert not C.timed_alone([C.untestable_claim("x/wall-time", "s", "t", "why", runs)])


def test_the_checks_use_timings_of_the_runs_as_they_are_only(tmp_path):
    """The wall-time checks read <runs root>/../timings/isolated.csv, and only rows whose
    runs and inputs hashes are today's: a retrained run's old timings decide nothing."""
    from report_fixtures import write_all_runs
    from rlstudy import report as R
    from rlstudy.report.checks import check_claims
    from rlstudy.timing import write_timings

    root = write_all_runs(tmp_path / "runs")
    store = R.load_runs(root)
    before = {c.id: c for c in check_claims(store)}
    wall = [c for c in before.values() if c.id.endswith("/wall-time")]
    assert wall and all(c.result.test == "none" for c in wall)
    cid, runs = wall[0].id, wall[0].runs
    hashes = tuple(store.meta[r].get("inputs_hash") for r in runs)
    write_timings(_timings(cid, runs, 1.3, hashes), R.timings_path(root), {})
    after = {c.id: c for c in check_claims(R.load_runs(root))}[cid]
    assert after.result.test.startswith("paired t-test") and after.raw != "inconclusive"
    write_timings(_timings(cid, runs, 1.3, ("old", "old")), R.timings_path(root), {})
    stale = {c.id: c for c in check_claims(R.load_runs(root))}[cid]
    assert stale.result.test == "none"


# The words: each builder computes its facts, then a function of claims_words words them
# from those facts alone (a hand-made Result here, no arrays): the same facts give the same
# words, changed numbers change them.
R = Result("difference of mean regret", "Welch t-test, TOST ±10%", -2000.0, -3000.0, -1000.0,
           0.01, "confirmed", 5, 5, numbers={"mean a": 1000.0, "mean b": 3000.0})


def _same_and_changed(words, r: Result, changed: Result):
    """The words read twice from one Result agree; from a changed one they differ."""
    assert words(r) == words(r) and isinstance(words(r), W.Words)
    assert words(changed) != words(r)
    return words(r)


def test_values_words_read_only_the_result():
    w = _same_and_changed(lambda r: W.values_words(r, ("a", "b"), "regret", str, None), R,
                          _replace(R, numbers={"mean a": 1500.0, "mean b": 3000.0}))
    assert w.sentence == ("a 1000.0 vs b 3000.0 mean regret (5 vs 5 seeds, Welch t-test, "
                          "TOST ±10%): a lower.")
    assert w.estimate.endswith("(a − b)")
    learned = W.Learned(W.Share(5, 5, 0.57, 1.0), W.Share(4, 5, 0.38, 0.96), 1.0)
    mixed = W.values_words(_replace(R, outcome="refuted"), ("a", "b"), "regret", str, learned)
    assert "b lower; seeds that learn: a 5 of 5 [0.57, 1.00], b 4 of 5 [0.38, 0.96]" in \
        mixed.sentence and "Fisher p" in mixed.sentence


def test_spread_and_contrast_words_read_only_the_result():
    r = _replace(R, estimate=0.5, p=0.2)
    w = _same_and_changed(lambda x: W.spread_words(x, ("a", "b")), r, _replace(r, estimate=0.7))
    assert "a / b = 0.50 (5 vs 5 seeds" in w.sentence and w.estimate == "0.50 (ratio)"
    c = _replace(R, estimate=0.8, low=0.7, high=0.9)
    w = _same_and_changed(lambda x: W.contrast_words(x, ("a", "b"), "it depends on lr"), c,
                          _replace(c, high=0.95))
    assert w.sentence.endswith("; it depends on lr.") and w.estimate.endswith("(ratio)")


def test_sooner_and_time_words_read_only_the_result():
    s = _replace(R, numbers={"median a": 40.0, "median b": math.nan})
    reached = (W.Share(10, 10), W.Share(6, 10))
    w = _same_and_changed(lambda x: W.sooner_words(x, ("a", "b"), 195.0, 20, reached), s,
                          _replace(s, numbers={"median a": 41.0, "median b": math.nan}))
    assert "a 40, b not reached by half" in w.sentence and "6 of 10" in w.sentence
    assert w.estimate == "a 40 vs b not reached by half"
    t = _replace(R, estimate=210.0, low=190.0, high=300.0, clipped=True,
                 numbers={"low edge": 150.0, "high edge": 250.0})
    w = _same_and_changed(lambda x: W.time_words(x, "a", -100.0, 20, 200.0, W.Share(4, 10)),
                          t, _replace(t, clipped=False))
    assert "4 of 10 seeds reach it" in w.sentence and "is 150–250; †" in w.sentence
    assert "†" in w.estimate


def test_about_and_solved_words_read_only_their_parts():
    part = _replace(R, estimate=250.0, low=240.0, high=260.0)
    w = _same_and_changed(lambda x: W.about_words({"a": x}, "return", str, 250.0,
                                                  (187.5, 312.5)), part,
                          _replace(part, estimate=255.0))
    assert w.sentence.startswith("Mean return: a ") and w.estimate in w.sentence
    cleared = _replace(part, estimate=0.8, low=0.5, high=0.9, numbers={"cleared": 8}, n_a=10)
    w = _same_and_changed(lambda x: W.solved_words({"a": x, "b": part}, 195.0, str), cleared,
                          _replace(cleared, numbers={"cleared": 7}))
    assert "a 8 of 10 seeds clear it [0.50, 0.90]; b mean" in w.sentence


def test_wall_time_smoother_missing_and_untestable_words():
    r = _replace(R, estimate=1.3, low=1.2, high=1.4)
    t = W.Timings(6, 40, 5, 0.2, (10.0, 9.8, 10.2), (13.0, 12.7, 13.3), (0.91, 1.1), 1.5)
    w = _same_and_changed(lambda x: W.wall_time_words(x, t, ("without", "with"), "longer"), r,
                          _replace(r, estimate=1.25))
    assert "6 alternating repeats of the first 40 episodes, all 5 seeds" in w.sentence
    assert "1.50× the seed-steps" in w.sentence and w.estimate.startswith("with / without")
    assert W.wall_time_words(r, _replace(t, steps=2.0), ("a", "b"), "same") != \
        W.wall_time_words(r, t, ("a", "b"), "same")
    parts = (W.Smoothness("a", 1.5, 20, 5, 2.0, 3.0),)
    assert W.smoother_words(parts) == W.smoother_words(parts)
    assert W.smoother_words(parts).estimate == "a: 1.50 with 20 seeds, 5-seed means 2.00–3.00"
    assert W.missing_words("x.yaml").sentence == "Cannot be checked: x.yaml."
    assert W.untestable_words("why").sentence == "Not testable from these runs: why."


def test_each_builder_says_what_its_words_say():
    c = C.values_claim("x/y", "s", "t", LOW, HIGH, (ALL, ALL), ("a", "b"), ())
    w = W.values_words(c.result, ("a", "b"), "regret", fmt_regret, None)
    assert (c.sentence, c.estimate) == (w.sentence, w.estimate)
    s = C.spread_claim("x/y", "s", "t", LOW, HIGH, ("a", "b"), "lower", ())
    assert s.sentence == W.spread_words(s.result, ("a", "b")).sentence
