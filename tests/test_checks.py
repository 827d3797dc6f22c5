"""rlstudy.report.checks: which runs each claim reads, and the verdicts they give.

Verdicts follow the data, one check per claim, and a best-row claim waits for its fresh seeds.
"""

import shutil
from pathlib import Path

from report_fixtures import write_run
from rlstudy import report as R
from rlstudy.metrics import regret
from rlstudy.report.checks import fresh_params


def _fig2_claim(tmp_path: Path, type1_speed: float, type2_speed: float, noise: float = 0.02,
                seeds: int = 5):
    for name, agg, table, speed in [("t1", "mean", 1, type1_speed), ("t2", "max", 2, type2_speed)]:
        write_run(tmp_path / "dqn/cartpole" / name,
                  dict(algorithm="dqn", env="CartPole-v1", aggregation=agg, episodes=200,
                       table=table, row=1, figure=2, seeds=list(range(seeds))),
                  speed=speed, noise=noise, seed=1)
    store = R.load_runs(tmp_path)
    claims = [c for c in R.check_claims(store) if c.id == "dqn-cartpole/type1-lower"]
    return store, claims[0]


def test_claim_verdict_follows_the_data(tmp_path):
    """Opposite data, opposite verdicts; equal data with few seeds: inconclusive."""
    store, good = _fig2_claim(tmp_path / "a", 2.0, 1.0)
    _, bad = _fig2_claim(tmp_path / "b", 1.0, 2.0)
    _, same = _fig2_claim(tmp_path / "c", 1.0, 1.0, noise=0.3, seeds=2)
    assert (good.verdict, bad.verdict, same.verdict) == ("confirmed", "refuted", "inconclusive")
    t1 = regret(store.returns["dqn/cartpole/t1"], 500.0).mean()
    assert f"{t1 / 1000:,.1f}k" in good.sentence and good.p_value < 0.05
    assert good.effect.estimate > 0 > bad.effect.estimate


def test_one_check_per_claim_never_the_same_runs_twice(store):
    """Every claim is checked once: ids are unique, and no two checks of one claim text
    read the same runs; a figure's claims read its widest runs (the 8-seed runs of
    Figure 5 here), never its 5-seed rows beside them."""
    claims = R.check_claims(store)
    ids = [c.id for c in claims]
    assert len(ids) == len(set(ids))
    seen = {(c.text.split(" (")[0], c.runs) for c in claims if c.runs}
    assert len(seen) == sum(1 for c in claims if c.runs)
    assert sum(c.id == "reinforce-cartpole/baseline-spread" for c in claims) == 1
    spread = next(c for c in claims if c.id == "reinforce-cartpole/baseline-spread")
    assert all("fig5-" in r for r in spread.runs) and spread.result.n_a == 8


def test_a_best_row_claim_awaits_its_fresh_seeds(store):
    best = [c for c in R.check_claims(store) if c.id.endswith("/best-row")]
    assert best and all(c.verdict == "inconclusive" for c in best)
    assert any(c.reason.startswith("awaiting its runs: params/") and "-fresh.yaml" in c.reason
               for c in best)


def test_a_best_row_claim_is_decided_on_its_fresh_seeds_once_they_are_run(tmp_path, runs_root,
                                                                          store):
    """Run the awaited '-fresh' rows (seeds 5-9) and the claim reads them, not seeds 0-4."""
    root = tmp_path / "runs"
    shutil.copytree(runs_root, root)
    for c in R.check_claims(store):
        if not c.id.endswith("/best-row") or not c.reason.startswith("awaiting"):
            continue
        for path in c.reason.split(": ", 1)[1].split(", "):
            run_id = path[len("params/"):-len(".yaml")]
            cfg = dict(store.config(run_id[:-len("-fresh")]), seeds=[5, 6, 7, 8, 9])
            for k in ("table", "row", "figure", "published_regret"):
                cfg.pop(k, None)
            write_run(root / run_id, cfg, seed=5)
    fresh = R.load_runs(root)
    best = [c for c in R.check_claims(fresh) if c.id.endswith("/best-row")]
    assert best and all(not c.reason.startswith("awaiting") for c in best)
    assert all(c.sentence.startswith("On fresh seeds") for c in best)
    assert all(any(r.endswith("-fresh") for r in c.runs) for c in best)


def test_fresh_params_names_the_rows_fresh_seed_file():
    assert fresh_params("reinforce/cartpole/baseline_row5") == \
        "params/reinforce/cartpole/baseline_row5-fresh.yaml"


def test_softmax_against_epsilon_greedy_is_compared_at_matched_learning_rates():
    """A row whose learning rate has no row of the other policy in its table is left out
    (the original's Tables 1-2: softmax at lr 1e-4 has no epsilon-greedy row), not pooled."""
    import pandas as pd

    from rlstudy.report.checks import _matched_rows

    rows = pd.DataFrame({"table": [1, 1, 1, 2, 2],
                         "policy": ["softmax", "softmax", "epsilon_greedy", "softmax",
                                    "epsilon_greedy"],
                         "learning_rate": [1e-4, 1e-3, 1e-3, 1e-4, 1e-3]})
    matched, unmatched = _matched_rows(rows, "policy", ("softmax", "epsilon_greedy"),
                                       "learning_rate")
    assert list(matched.index) == [1, 2] and list(unmatched.index) == [0, 3, 4]


def test_the_softmax_claim_names_the_rows_it_leaves_out(store):
    c = next(c for c in R.check_claims(store) if c.id == "dqn-cartpole/softmax-general")
    assert "compared at matched learning rates" in c.sentence


def test_more_seeds_smoother_is_a_note_never_a_verdict(store):
    """True by construction: not among the checked claims (nor Holm's family), but a note
    with the roughness the runs measure."""
    claims = R.check_claims(store)
    assert not any(c.id.endswith("/smoother") for c in claims)
    notes = R.construction_notes(store)
    assert notes and all(c.id.endswith("/smoother") for c in notes)
    said = R.construction_sentence(notes)
    assert "true by construction" in said and all(c.section in said for c in notes)
    assert R.construction_sentence([]) == ""


def test_almost_500_is_one_sided_against_gymnasiums_bar(store):
    c = next(c for c in R.check_claims(store) if c.id == "reinforce-cartpole/about-500")
    assert c.sentence.startswith("“Almost 500” read as at least gymnasium's solved bar, 475")
    assert c.result.test in ("t-test", "Wilson score test")


def test_a_slightly_lower_claim_is_marked_so(store):
    kinds = {c.id: c.kind for c in R.check_claims(store)}
    assert kinds["dqn-cartpole/type1-lower"] == kinds["dqn-acrobot/type1-rows"] == "slightly"


def _short_rows(root):
    return next(c for c in R.check_claims(R.load_runs(root))
                if c.id == "reinforce-acrobot/short-rows")


def _never_learning(tmp_path, runs_root, every_seed: bool):
    """A copy of the runs whose first row of the short-rows claim has its first seed (or
    every seed) never reach the goal: (runs root, that run's folder, the claim before)."""
    import shutil

    import pandas as pd

    from report_fixtures import rewrite

    root = tmp_path / "runs"
    shutil.copytree(runs_root, root)
    before = _short_rows(root)
    run = root / before.runs[0]
    returns = pd.read_csv(run / "returns.csv")
    stuck = (returns["seed"] == returns["seed"].min()) if not every_seed else slice(None)
    returns.loc[stuck, "return"] = -500.0
    rewrite(run, "returns.csv", returns)
    return root, run, before


def test_a_regression_across_rows_leaves_out_the_seeds_that_never_learn(tmp_path, runs_root):
    """The mixture rule in the regressions over rows: a stuck seed's regret does not stand
    among the learners'; the claim names the rows it affects and tests the fractions."""
    root, _, before = _never_learning(tmp_path, runs_root, every_seed=False)
    after = _short_rows(root)
    assert after.result.n_a + after.result.n_b == before.result.n_a + before.result.n_b - 1
    assert "left out of the regression (the mixture rule): 1 of" in after.sentence
    assert "Fisher p" in after.sentence


def test_an_effect_that_flips_with_another_factor_depends_on_it(tmp_path):
    """Softmax far better at one learning rate and far worse at the other, in both tables:
    not one verdict but "depends on the learning rate", with the verdict at each level."""
    rows = {}
    for t in (1, 2):
        agg = "mean" if t == 1 else "max"
        k = 0
        for policy, lr, speed in (("softmax", 1.0e-3, 3.0), ("epsilon_greedy", 1.0e-3, 1.0),
                                  ("softmax", 1.0e-4, 1.0), ("epsilon_greedy", 1.0e-4, 3.0)):
            k += 1
            raw = dict(algorithm="dqn", env="CartPole-v1", aggregation=agg, policy=policy,
                       learning_rate=lr, episodes=120, table=t, row=k,
                       seeds=list(range(6)))
            rows[f"t{t}r{k}"] = write_run(tmp_path / "dqn/cartpole" / f"t{t}r{k}", raw,
                                          speed=speed, noise=0.01, seed=10 * t + k)
    store = R.load_runs(tmp_path)
    c = next(c for c in R.check_claims(store) if c.id == "dqn-cartpole/softmax-general")
    assert c.raw == "depends", (c.raw, c.sentence)
    assert "depends on the learning rate: learning rate 1e-3: softmax lower" in c.sentence
    assert "learning rate 1e-4: softmax higher" in c.sentence
    assert R.reading(c.kind, "depends", None) == "depends on a factor"


def test_a_row_whose_seeds_all_never_learn_leaves_the_regression_and_is_named(tmp_path,
                                                                              runs_root):
    """A row with fewer than two seeds that learn has no mean among the learners: it leaves
    the contrast (named), instead of a weight on an empty cell making a bogus effect."""
    import math
    import shutil

    root, run, _ = _never_learning(tmp_path, runs_root, every_seed=True)
    after = _short_rows(root)
    assert "left out, fewer than 2 seeds that learn: " in after.sentence
    shutil.rmtree(run)  # the same contrast as over the rows without it
    without = _short_rows(root)
    assert math.isclose(after.result.estimate, without.result.estimate, rel_tol=1e-9)
