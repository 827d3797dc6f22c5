"""rlstudy.explore: every run as tidy frames, on a hand-made store and on the committed runs."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from rlstudy.explore import (
    differences,
    load_results,
    nearest_row,
    never_learned,
    series_of,
    table_row,
)

sys.path.insert(0, str(Path(__file__).parent))
from report_fixtures import SM, write_all_runs, write_replica_runs, write_run  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def res(tmp_path_factory):
    root = write_replica_runs(write_all_runs(tmp_path_factory.mktemp("x") / "runs"))
    write_run(root / "dqn/cartpole/my-lr", dict(SM, algorithm="dqn", env="CartPole-v1",
                                                aggregation="mean", episodes=60,
                                                learning_rate=5.0e-4, label="lr 5e-4"))
    write_run(root / "ablations/target-sync/cartpole-x",
              dict(SM, algorithm="dqn", env="CartPole-v1", episodes=60, learning_rate=1.0e-4,
                   target_sync="seed_episodes"))
    (root / "broken").mkdir()
    (root / "broken" / "meta.json").write_text("{not json")
    (root / "broken" / "returns.csv").write_text("seed\n")
    return load_results(root)


def test_one_row_per_run_seed_and_episode(res):
    n_runs = len(res.runs)
    assert res.episodes.groupby(["run", "seed", "episode"], observed=True).size().max() == 1
    assert res.episodes["run"].nunique() == n_runs == res.seeds["run"].nunique()
    assert {"run", "series", "algorithm", "env", "seed", "episode", "return", "length",
            "learning_rate", "target_sync"} <= set(res.episodes.columns)
    assert "seeds" not in res.fields and "label" not in res.fields  # bookkeeping
    assert list(res.skipped) == ["broken"]


def test_the_summary_is_the_regret_by_hand(res):
    run = "dqn/cartpole/type1_row1"
    e = res.episodes[res.episodes["run"] == run]
    by_hand = (500.0 - e["return"]).groupby(e["seed"]).sum().to_numpy()
    assert np.allclose(res.regrets(run), by_hand)
    s = res.seeds[res.seeds["run"] == run]
    assert np.allclose(s["regret_per_episode"], by_hand / 60)
    assert s["evaluation_return"].notna().all()
    assert res.runs.set_index("run").loc[run, "regret_mean"] == pytest.approx(by_hand.mean())
    assert np.allclose(res.regrets(run, 10),
                       (500.0 - e[e["episode"] < 10]["return"]).groupby(e["seed"]).sum())


def test_series_and_selection(res):
    series = res.runs.set_index("run")["series"]
    assert series["dqn/cartpole/type1_row1"] == "study"
    assert series["replica/dqn/cartpole/type1_row1"] == "replica"
    assert series["ablations/target-sync/cartpole-x"] == "ablation"
    assert series["dqn/cartpole/my-lr"] == "own"
    assert sorted(res.select("T1.1").runs["run"]) == ["dqn/cartpole/type1_row1",
                                                      "replica/dqn/cartpole/type1_row1"]
    assert len(res.select("T1.*").runs) == 8
    assert set(res.select("replica/*").runs["series"]) == {"replica"}
    assert list(res.select("ablations/target-sync/*").runs["run"]) == [
        "ablations/target-sync/cartpole-x"]
    picked = res.select(series="own")
    assert list(picked.runs["run"]) == ["dqn/cartpole/my-lr"]
    assert set(picked.episodes["run"]) == {"dqn/cartpole/my-lr"}
    assert len(res.select(env="Acrobot-v1", series=["study", "replica"]).runs) > 0
    with pytest.raises(KeyError, match="no column"):
        res.select(colour="red")


def test_ours_beside_the_replica_beside_the_published(res):
    beside = res.select("T1.*").beside()
    assert list(beside.index) == ["T1.1", "T1.2", "T1.3", "T1.4"]
    assert beside.loc["T1.1", "published regret"] == 160185.8
    assert {"study regret mean", "replica regret mean"} <= set(beside.columns)


def test_a_users_run_is_set_beside_the_row_it_resembles(res):
    mine = res.runs.set_index("run").loc["dqn/cartpole/my-lr"]
    assert mine["resembles"] == "dqn/cartpole/type1_row1"
    assert mine["differs"] == "learning_rate: 0.0005 vs 0.0001"


def test_curves_and_limits_for_the_plots(res):
    one = res.select("T1.1")
    curves = one.curves()
    assert list(curves) == list(one.runs["run"])
    assert set(next(iter(curves.values())).columns) == {"seed", "episode", "return", "length"}
    assert one.return_limits() == (0.0, 500.0) and res.return_limits() is None
    assert [env for env, _ in res.groups("env")] == ["Acrobot-v1", "CartPole-v1"]


def test_never_learned_is_the_reports_rule():
    m = np.array([[0.0] * 30, [0.0] * 10 + [30.0] * 20, [0.0] * 10 + [20.0] * 20])
    # CartPole: worst 0, best 500, a 20-episode mean must rise above 25
    assert list(never_learned(m, 0.0, 500.0)) == [True, False, True]
    assert list(never_learned(m[:, :5], 0.0, 500.0)) == [True, True, True]  # short: 5-window


def test_helpers():
    assert table_row({"table": 3, "row": 2}) == "T3.2" and table_row({"table": None}) is None
    assert series_of("fig", {"config": {}}) == "own"
    assert series_of("dqn/acrobot/fig4-x", {"config": {}}) == "study"
    assert differences({"a": 1, "seeds": [0], "b": [1]}, {"a": 2, "seeds": [1], "b": (1,)}) == \
        {"a": (1, 2)}
    rows = {"x": {"algorithm": "dqn", "env": "E", "lr": 1, "k": 1},
            "y": {"algorithm": "dqn", "env": "E", "lr": 2, "k": 2}}
    assert nearest_row({"algorithm": "dqn", "env": "E", "lr": 2, "k": 1}, rows)[0] == "x"
    assert nearest_row({"algorithm": "dqn", "env": "F"}, rows) is None


@pytest.mark.skipif(not (ROOT / "reports/runs").is_dir(), reason="no committed runs")
def test_the_committed_runs_load_fast_and_without_torch():
    """The public face on the committed full-profile runs, in a fresh interpreter: every run
    read, no torch imported, in a couple of seconds (allowing for a busy machine)."""
    code = ("import sys, time; t = time.perf_counter()\n"
            "from rlstudy.explore import load_results\n"
            "r = load_results('reports/runs')\n"
            "print(len(r.runs), len(r.skipped), 'torch' in sys.modules, "
            "round(time.perf_counter() - t, 2))\n")
    proc = subprocess.run([sys.executable, "-c", code], cwd=ROOT / "notebooks",
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    runs, skipped, torch, took = proc.stdout.split()
    n = sum(1 for _ in (ROOT / "reports/runs").rglob("meta.json"))
    assert (int(runs), int(skipped), torch) == (n, 0, "False")
    assert float(took) < 10.0  # about 2 s on a quiet 2-core machine


def test_the_studys_extra_runs_are_the_study_not_a_users():
    from rlstudy.explore import series_of

    assert series_of("uniform/acrobot/random", {"config": {}}) == "study"
    assert series_of("reinforce/acrobot/baseline-h24-lr1e-2-clr1e-2-fresh",
                     {"config": {}}) == "study"
    assert series_of("reinforce/acrobot/mine", {"config": {}}) == "own"
    import rlstudy
    assert rlstudy.load_results.__module__ == "rlstudy.explore"
