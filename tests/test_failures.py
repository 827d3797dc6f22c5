"""rlstudy.report.failures: the seeds that never learn, the rule and its words, each run's
Failures, the per-row and per-wide-run facts derived once, and the table and note that word
them."""

import pytest
import scipy.stats

from report_fixtures import rewrite, write_run
from rlstudy import report as R
from rlstudy.report import failures as F


def test_failure_table_finds_a_seed_that_never_learns(tmp_path):
    raw = dict(algorithm="reinforce", env="Acrobot-v1", episodes=60, table=7, row=1,
               published_regret=150000.0, seeds=[0, 1, 2])
    run = write_run(tmp_path / "reinforce/acrobot/a", raw, speed=2.0, seed=3)
    import pandas as pd

    returns = pd.read_csv(run / "returns.csv")
    returns.loc[returns["seed"] == 1, "return"] = -500.0  # seed 1 never reaches the goal
    rewrite(run, "returns.csv", returns)
    store = R.load_runs(tmp_path)
    failures = R.failure_table(store)
    assert list(failures["Seeds that never learn: ours / replica"]) == [f"1 of 3 {_cp(1, 3)} / –"]
    regrets = (-store.matrix("reinforce/acrobot/a")).sum(axis=1)
    assert failures.iloc[0]["Ours: all seeds / without them"] == (
        f"{regrets.mean() / 1000:,.1f}k / {regrets[[0, 2]].mean() / 1000:,.1f}k")


def test_failure_table_lists_a_row_whose_replica_alone_never_learns(tmp_path):
    raw = dict(algorithm="reinforce", env="Acrobot-v1", episodes=60, table=7, row=1,
               published_regret=150000.0, seeds=[0, 1, 2])
    write_run(tmp_path / "reinforce/acrobot/a", raw, speed=2.0, seed=3)
    run = write_run(tmp_path / "replica/reinforce/acrobot/a", dict(raw, critic_trained=False),
                    speed=2.0, seed=4, variant="replica")
    import pandas as pd

    store = R.load_runs(tmp_path)
    assert R.failure_table(store).empty  # every seed of both runs learns
    returns = pd.read_csv(run / "returns.csv")
    returns.loc[returns["seed"] == 2, "return"] = -500.0
    rewrite(run, "returns.csv", returns)
    failures = R.failure_table(R.load_runs(tmp_path))
    assert list(failures["Row"]) == ["T7.1"]
    assert list(failures["Seeds that never learn: ours / replica"]) == [
        f"0 of 3 {_cp(0, 3)} / 1 of 3 {_cp(1, 3)}"]
    rows = R.findings.rows_frame(R.load_runs(tmp_path)).iloc[0]
    assert (rows["n_seeds"], rows["n_learned"], rows["replica_n_seeds"],
            rows["replica_n_learned"]) == (3, 3, 3, 2)
    stuck = scipy.stats.binomtest(1, 3).proportion_ci(method="exact")  # the replica's 1 of 3
    assert rows["replica_learned_low"] == pytest.approx(1 - stuck.high)
    assert rows["replica_learned_high"] == pytest.approx(1 - stuck.low)
    assert rows["learned_high"] == 1.0 and rows["learned_low"] < 0.5  # 3 of 3 learn


def _cp(k: int, n: int) -> str:
    """'(1–91%)': the exact (Clopper-Pearson) 95% interval of k / n as the table prints it."""
    ci = scipy.stats.binomtest(k, n).proportion_ci(method="exact")
    return f"({100 * ci.low:.0f}–{100 * ci.high:.0f}%)"


def test_never_learned_rule_names_each_envs_worst_return():
    assert R.never_learned_rule(("CartPole-v1",)) == (
        "the mean return over any 20 episodes in a row never rises more than 5% of the way "
        "from the worst return (0 on CartPole-v1) to the best")
    assert "(0 on CartPole-v1, −500 on Acrobot-v1)" in R.never_learned_rule()
    assert R.never_learned_rule(("SomethingElse-v0",)).endswith("from the worst return to "
                                                                "the best")


def test_all_learn_note_gives_the_fail_rate_five_clean_seeds_still_allow(tmp_path):
    raw = dict(algorithm="dqn", env="CartPole-v1", episodes=60, table=1, row=1,
               published_regret=150000.0)
    write_run(tmp_path / "dqn/cartpole/a", raw, speed=2.0, noise=0.01, seed=1)
    store = R.load_runs(tmp_path)
    # Clopper-Pearson: 0 of 5 has the upper bound 1 - 0.025 ** (1 / 5) = 52%
    assert R.all_learn_note(store) == (
        "Every table row (1 of 1) learns on all its seeds, ours and the replica's; with no "
        "failure in 5 seeds the fail rate may still be up to 52% (exact 95% interval).")


def test_row_failures_are_one_fact_per_row_read_by_the_table_the_note_and_rows_csv(tmp_path):
    raw = dict(algorithm="reinforce", env="Acrobot-v1", episodes=60, table=7, row=1,
               published_regret=150000.0, seeds=[0, 1, 2])
    run = write_run(tmp_path / "reinforce/acrobot/a", raw, speed=2.0, seed=3)
    import pandas as pd


    returns = pd.read_csv(run / "returns.csv")
    returns.loc[returns["seed"] == 1, "return"] = -500.0
    rewrite(run, "returns.csv", returns)
    store = R.load_runs(tmp_path)
    rows = F.row_failures(store)
    assert rows is F.row_failures(store)  # derived once per store
    (r,) = rows
    assert (r.name, r.seeds, r.published, r.replica) == ("T7.1", 3, 150000.0, None)
    regrets = store.seed_regrets("reinforce/acrobot/a")
    assert r.any_dead and r.ours is not None and (r.ours.dead, r.ours.seeds) == (1, 3)
    assert r.ours.regret_all == pytest.approx(regrets.mean())
    assert r.ours.regret_alive == pytest.approx(regrets[[0, 2]].mean())
    assert R.all_learn_note(store) == ""  # no row learns on every seed
    assert R.findings.rows_frame(store).iloc[0]["n_learned"] == 2


def test_wide_failures_follow_the_wider_figure_runs(store):

    wide = F.wide_failures(store)
    assert wide is F.wide_failures(store)
    expected = [(fig, R.run_label(r), int(r["n_seeds"])) for fig in R.SEED_FIGURES
                for _, r in R.many_seed_runs(store, fig).iterrows()]
    assert expected and [(w.figure, w.label, w.failures.seeds) for w in wide] == expected
    for w in wide:
        assert 0 <= w.failures.dead <= w.failures.seeds
