"""rlstudy.report.tables: the report's tables as data.

Each original table's rows beside ours and the replica's, where the published value lies,
the defects, the other runs and what is missing (the seeds that never learn:
test_failures.py; the solved bars: test_solved.py).
"""

import shutil

import pytest

from report_fixtures import ROWS, write_run
from rlstudy import report as R
from rlstudy.report import ablations as A
from rlstudy.report.original import DEFECTS


def test_regret_numbers_come_from_the_returns(store):
    rid = "dqn/cartpole/type1_row1"
    by_hand = (500.0 - store.returns[rid]["return"]).groupby(store.returns[rid]["seed"]).sum()
    row = R.table_rows(store, 1).iloc[0]
    assert row["regret_mean"] == pytest.approx(by_hand.mean())
    assert row["regret_std"] == pytest.approx(by_hand.std(ddof=1))
    assert row["regret_per_episode_mean"] == pytest.approx(by_hand.mean() / 60)
    # the seed's regret over the seed's budget (500 episodes), whatever ours was
    assert row["published_per_episode"] == pytest.approx(160185.8 / 500)
    assert R.seed_episodes(6, 5) == 500 and R.seed_episodes(6, 4) == 1000


def test_missing_runs_are_listed(tmp_path, runs_root):
    root = tmp_path / "runs"
    shutil.copytree(runs_root, root)
    shutil.rmtree(root / "dqn/cartpole/type2_row1")
    params = tmp_path / "params"
    (params / "dqn/cartpole").mkdir(parents=True)
    (params / "dqn/cartpole/type2_row1.yaml").write_text("algorithm: dqn\n")
    (params / "dqn/cartpole/type1_row1.yaml").write_text("algorithm: dqn\n")
    store = R.load_runs(root)
    missing = R.missing_runs(store, params)
    assert set(missing["what"]) == {"Table 2, row 1", "Figure 2",
                                    "params/dqn/cartpole/type2_row1.yaml"}
    claims = R.check_claims(store)
    assert any(c.verdict == "inconclusive" and "Figure 2" in c.sentence for c in claims)
    assert "3 items missing" in R.missing_html(missing)


def test_reproduction_places_each_row_against_the_published_value(store):
    rep = R.reproduction(store).set_index("name")
    assert len(rep) == len(ROWS) - 2 and rep.loc["T1.1", "published"] == 160185.8
    for _name, r in rep.iterrows():
        ci = r["ours_ci"]
        want = ("below" if ci.high < r["published"] else "above" if ci.low > r["published"]
                else "within")
        assert r["ours_position"] == want and r["replica_ci"] is not None
    table = R.summary_table(store, R.check_claims(store)).set_index("Part")
    b, w, a = (int(x) for x in table.loc["All", "Ours: below / within / above published"]
               .split(" / "))
    assert (b, w, a) == tuple((rep["ours_position"] == k).sum() for k in
                              ("below", "within", "above"))
    text = " ".join(R.summary_sentences(store, R.check_claims(store)))
    for algo, name in (("dqn", "Dueling DQN"), ("reinforce", "REINFORCE")):
        part = rep[rep["algorithm"] == algo]
        below, within = int((part["ours_position"] == "below").sum()), \
            int((part["ours_position"] == "within").sum())
        assert (f"{name}'s regret is" in text and (
            f"below them on all {len(part)} rows" in text if below == len(part)
            else f"below them on {below} of {len(part)} rows" in text)) or \
            f"{name}'s corrected rows hold the published value on {within} of" in text


def test_a_replica_that_holds_the_published_value_is_marked(tmp_path):
    """Opposite data, opposite marks: the replica's interval holds the published value (✓)
    or misses it."""
    def one(published: float) -> str:
        root = tmp_path / str(published)
        raw = dict(algorithm="dqn", env="CartPole-v1", episodes=40, table=1, row=1,
                   published_regret=published)
        write_run(root / "dqn/cartpole/a", raw, speed=2.0, seed=1)
        write_run(root / "replica/dqn/cartpole/a", raw, speed=1.0, noise=0.05, seed=2,
                  variant="replica")
        store = R.load_runs(root)
        rep = R.reproduction(store).iloc[0]
        return rep["replica_position"], R.format_table(store, 1).iloc[0][
            "Ours / replica vs published"], R.explain_table(store).iloc[0]["Replica holds it?"]

    store_mean = None
    probe = tmp_path / "probe"
    write_run(probe / "replica/dqn/cartpole/a", dict(algorithm="dqn", env="CartPole-v1",
              episodes=40, table=1, row=1), speed=1.0, noise=0.05, seed=2, variant="replica")
    store_mean = R.load_runs(probe).runs["regret_mean"].iloc[0]
    inside, far = one(round(store_mean, 1)), one(round(store_mean * 10, 1))
    assert inside[0] == "within" and inside[1].endswith("✓ within") and inside[2] == "yes"
    assert far[0] == "below" and not far[1].endswith("✓ within") and far[2] == "no (lower)"


def test_other_runs_are_listed(tmp_path, runs_root):
    root = tmp_path / "runs"
    shutil.copytree(runs_root, root)
    write_run(root / "dqn/cartpole/my-own", dict(algorithm="dqn", env="CartPole-v1",
                                                 episodes=30, label="my own run"))
    store = R.load_runs(root)
    others = R.other_runs_table(store, A.ablation_runs())
    assert list(others["run_id"]) == ["dqn/cartpole/my-own"]
    assert others.iloc[0]["Run"] == "my own run" and others.iloc[0]["Env"] == "CartPole-v1"


def test_a_users_variant_of_a_row_is_set_beside_it(tmp_path, runs_root):
    """A copy of Table 1 row 1 (its table and row dropped) at another learning rate: beside
    that row, the one field that differs, both regrets and the difference's interval."""
    from report_fixtures import SM

    root = tmp_path / "runs"
    shutil.copytree(runs_root, root)
    write_run(root / "dqn/cartpole/my-lr", dict(SM, algorithm="dqn", env="CartPole-v1",
                                                aggregation="mean", episodes=60,
                                                learning_rate=5.0e-4, label="lr 5e-4"))
    write_run(root / "dqn/mountaincar/elsewhere", dict(SM, algorithm="dqn",
                                                       env="Acrobot-v1", aggregation="mean",
                                                       episodes=20, gamma=0.5,
                                                       label="other env"), seed=3)
    store = R.load_runs(root)
    others = R.other_runs_table(store, A.ablation_runs()).set_index("run_id")
    mine = others.loc["dqn/cartpole/my-lr"]
    assert mine["Beside"] == "Table 1, row 1 (Dueling DQN)"
    assert mine["Differs from it"] == "lr 5e-4 (the row: 1e-4)"
    assert mine["Regret [95% CI]"].count("[") == 3 and "difference" in mine["Regret [95% CI]"]
    assert mine["Episodes × seeds"] == "60 × 5 (the row: 60 × 5)"
    other = others.loc["dqn/mountaincar/elsewhere"]
    assert other["Beside"].startswith("Table 3, row")  # Acrobot, type 1: fewest differences
    assert "γ 0.5 (the row: 0.99)" in other["Differs from it"]
    assert "first 20 episodes" in other["Regret [95% CI]"]


def test_run_label_words_each_configuration():
    dqn = {"variant": "type 1 (mean)", "algorithm": "dqn", "policy": "softmax",
           "temperature": 1.0, "learning_rate": 1e-4}
    assert R.run_label(dqn) == "type 1 (mean), softmax τ = 1, lr 1e-4"
    greedy = dict(dqn, variant="type 2 (max)", policy="epsilon_greedy", epsilon=0.1,
                  epsilon_min=1e-4, epsilon_decay=0.99, learning_rate=1e-3)
    assert R.run_label(greedy) == "type 2 (max), ε-greedy ε = 0.1 → 1e-4 (×0.99), lr 1e-3"
    rf = {"variant": "with baseline", "algorithm": "reinforce", "policy_hidden": 32,
          "learning_rate": 1e-2, "baseline": True, "critic_hidden": 16,
          "critic_learning_rate": 5e-3}
    assert R.run_label(rf) == "with baseline, policy 32 units, lr 1e-2; critic 16 units, lr 5e-3"
    assert R.run_label(dict(rf, variant="without baseline", baseline=False)) == \
        "without baseline, policy 32 units, lr 1e-2"
    assert R.run_label({"variant": "uniform random policy", "algorithm": "uniform",
                        "policy_hidden": None}) == "uniform random policy, no policy network"


def test_defects_table_numbers_the_defects_with_their_lines_or_options():
    table = R.defects_table()
    assert list(table.columns) == ["#", "Defect", "The original's code", "Its line", "Ours"]
    assert list(table["#"]) == list(range(1, len(DEFECTS) + 1))
    assert table.iloc[0]["Its line"] == ("Listing 2: self.q = self.value + self.advantage - "
                                         "self.advantage.mean()")
    assert table.iloc[-1]["Its line"] == "–"  # defect 7 is the report's: no line quoted
    options = R.defects_table(options=True)
    assert list(options.columns) == ["#", "Defect", "Option"]
    assert options.iloc[0]["Option"] == "aggregation_scope: batch"


def test_a_row_with_a_seed_that_never_learns_gives_the_learners_interval_too(tmp_path, runs_root):
    """The mixture rule in Tables 1-8: the interval over all seeds mixes two populations, so
    a row with a stuck seed also shows the learners' own interval (and the count)."""
    import shutil

    import pandas as pd

    from report_fixtures import rewrite

    root = tmp_path / "runs"
    shutil.copytree(runs_root, root)
    run = root / "dqn/cartpole/type1_row1"
    returns = pd.read_csv(run / "returns.csv")
    returns.loc[returns["seed"] == returns["seed"].min(), "return"] = 9.0  # never learns
    rewrite(run, "returns.csv", returns)
    store = R.load_runs(root)
    cell = R.format_table(store, 1).iloc[0]["Ours: regret\n[95% CI]"]
    n = int(store.runs.loc["dqn/cartpole/type1_row1", "n_seeds"])
    assert f"\nlearners ({n - 1} of {n}): [" in cell
    assert "learners" not in R.format_table(R.load_runs(runs_root), 1).iloc[0][
        "Ours: regret\n[95% CI]"]
