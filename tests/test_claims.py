"""Claims: each check reads the analysis plan's result and says what it found; opposite data,
opposite verdict; thin data, inconclusive with what it would need; Holm over the list."""

import math

import numpy as np
import pytest

from rlstudy.report import claims as C
from rlstudy.report import plan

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
