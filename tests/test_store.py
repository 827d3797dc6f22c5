"""rlstudy.report.store: finding and loading runs, and which of them belong where.

Every table row and figure placed, stray and broken folders left out, the study's runs told
from the ablations', the replica's and a figure's wider runs.
"""

from pathlib import Path

import pytest

from report_fixtures import ROWS, extra_run_ids, write_run
from rlstudy import report as R
from rlstudy.report import ablations as A


def test_every_table_row_and_figure_found(store):
    n_rows = len(ROWS) - 2  # Figure 4's runs have no table
    assert store.runs.loc[store.runs["series"].isna(), "table"].notna().sum() == n_rows
    replica = store.runs["series"] == "replica"
    assert store.runs.loc[replica, "table"].notna().sum() == n_rows
    assert not store.skipped and len(store.runs) == len(ROWS) + len(extra_run_ids()) + n_rows
    for t, spec in R.SEED_TABLES.items():
        rows = R.table_rows(store, t)
        assert list(rows["row"]) == list(range(1, spec.n_rows + 1))
        assert list(R.table_rows(store, t, "replica")["run_id"]) == [
            f"replica/{r}" for r in rows["run_id"]]
        shown = R.format_table(store, t)
        assert {"Published", "Ours: regret\n[95% CI]", "Replica: regret\n[95% CI]"} <= set(
            shown.columns) and len(shown) == spec.n_rows
        assert shown.shape[1] <= 8
    for f in R.SEED_FIGURES:
        assert len(R.figure_curves(store, f)) == 2
    assert R.figure_runs(store, 4)["n_seeds"].tolist() == [10, 10]
    assert R.missing_runs(store).empty


def test_stray_and_broken_run_folders_are_left_out(tmp_path, runs_root):
    """A notebook's scratch run or a renamed params file's old folder must not take a table
    row; an unreadable folder must not stop the report."""
    import json
    import shutil

    root = tmp_path / "runs"
    shutil.copytree(runs_root, root)
    real = root / "dqn/cartpole/type1_row1"
    stray = root / "scratch/dqn"
    shutil.copytree(real, stray)
    meta = json.loads((stray / "meta.json").read_text())
    meta["params_file"] = "params/dqn/cartpole/type1_row1.yaml"
    (stray / "meta.json").write_text(json.dumps(meta))
    broken = root / "dqn/cartpole/broken"
    broken.mkdir()
    (broken / "meta.json").write_text("{}")
    (broken / "returns.csv").write_text("seed,episode,return,length\n0,0,1.0,1\n")
    store = R.load_runs(root)
    assert "scratch/dqn" in store.skipped and "dqn/cartpole/broken" in store.skipped
    assert "scratch/dqn" not in store.runs.index
    assert R.table_rows(store, 1).iloc[0]["run_id"] == "dqn/cartpole/type1_row1"
    listed = R.missing_runs(store)["what"].tolist()
    assert "run folder scratch/dqn" in listed and "run folder dqn/cartpole/broken" in listed


@pytest.mark.parametrize("damage", ["truncated", "one episode number", "evaluation gone",
                                    "meta.json cut"])
def test_a_damaged_run_is_left_out_and_named_with_how_to_restore_it(tmp_path, runs_root,
                                                                     damage):
    """A run whose data files are not those its meta.json records (a truncated returns.csv,
    one number changed, a file gone) or whose meta.json does not parse goes to the missing
    box, named, instead of failing the report or passing for intact."""
    import shutil

    root = tmp_path / "runs"
    shutil.copytree(runs_root, root)
    run = root / "dqn/cartpole/type1_row1"
    returns = run / "returns.csv"
    if damage == "truncated":
        returns.write_bytes(returns.read_bytes()[: len(returns.read_bytes()) // 3])
    elif damage == "one episode number":
        lines = returns.read_text().splitlines(keepends=True)
        lines[5] = lines[5].replace(",4,", ",44,", 1)
        returns.write_text("".join(lines))
        assert returns.read_text().count(",44,") >= 1
    elif damage == "evaluation gone":
        (run / "evaluation.csv").unlink()
    else:
        (run / "meta.json").write_text((run / "meta.json").read_text()[:200])
    store = R.load_runs(root)
    why = store.skipped["dqn/cartpole/type1_row1"]
    assert "dqn/cartpole/type1_row1" not in store.runs.index
    assert R.left_out(root) .keys() == {"dqn/cartpole/type1_row1"}
    if damage != "meta.json cut":
        name = "evaluation.csv" if damage == "evaluation gone" else "returns.csv"
        assert f"type1_row1/{name}" in why and "git checkout -- " in why and "\n" not in why
    listed = R.missing_runs(store)["what"].tolist()
    assert "run folder dqn/cartpole/type1_row1" in listed


def test_an_intact_run_is_not_left_out(runs_root):
    assert R.left_out(runs_root) == {}
    assert not any("damaged" in why for why in R.load_runs(runs_root).skipped.values())


def test_discover_runs_finds_the_folders_with_meta_and_returns(tmp_path):
    raw = dict(algorithm="dqn", env="CartPole-v1", episodes=5)
    a = write_run(tmp_path / "dqn/cartpole/a", raw)
    deep = write_run(tmp_path / "replica/dqn/cartpole/b", raw, variant="replica")
    half = tmp_path / "dqn/cartpole/half"  # meta.json but no returns.csv: not finished
    half.mkdir(parents=True)
    (half / "meta.json").write_text("{}")
    assert R.discover_runs(tmp_path) == [a, deep]
    assert R.discover_runs(tmp_path / "nowhere") == []


def test_variant_label_names_the_originals_variants():
    assert R.variant_label({"algorithm": "dqn", "aggregation": "mean"}) == "type 1 (mean)"
    assert R.variant_label({"algorithm": "dqn", "aggregation": "max"}) == "type 2 (max)"
    assert R.variant_label({"algorithm": "reinforce", "baseline": False}) == "without baseline"
    assert R.variant_label({"algorithm": "reinforce", "baseline": True}) == "with baseline"
    assert R.variant_label({"algorithm": "uniform"}) == "uniform random policy"


def test_study_other_and_many_seed_runs_keep_apart(store):
    study = R.study_runs(store)
    assert study and not any(i.startswith(("ablations/", "replica/")) for i in study)
    extras = [i for i in extra_run_ids() if not i.startswith(("ablations/", "replica/"))]
    assert sorted(study) == sorted([f"{a}/{e}/{n}" for a, e, n, _ in ROWS] + extras)
    # the runs an ablation quotes from params/ have no table or figure: other runs unless read
    assert set(R.other_runs(store)) == {i for i in extras if "/fig" not in i}
    assert R.other_runs(store, A.ablation_runs()) == []
    for fig, env in ((5, "cartpole"), (6, "acrobot")):
        wide = {i for i in extra_run_ids() if i.startswith(f"reinforce/{env}/fig{fig}-")}
        assert wide and set(R.many_seed_runs(store, fig).index) == wide
    assert R.many_seed_runs(store, 2).empty


def test_a_users_own_run_is_an_other_run_unless_read_elsewhere(tmp_path):
    raw = dict(algorithm="dqn", env="CartPole-v1", episodes=5)
    write_run(tmp_path / "dqn/cartpole/row", dict(raw, table=1, row=1))
    write_run(tmp_path / "dqn/cartpole/mine", raw)
    write_run(tmp_path / "ablations/x/mine", raw)
    store = R.load_runs(tmp_path)
    assert R.other_runs(store) == ["dqn/cartpole/mine"]
    assert R.other_runs(store, read=["dqn/cartpole/mine"]) == []
    assert R.timings_path(tmp_path) == Path(tmp_path).parent / "timings" / "isolated.csv"


def test_a_run_s_matrix_and_its_stuck_seeds_are_made_once_and_read_only(store):
    """The store pivots a run's returns once and the never-learn rule runs once per run; both
    arrays are read-only, so no reader can change what the next one gets."""
    import numpy as np
    import pytest

    from rlstudy.report.store import never_learned

    run = "dqn/cartpole/type1_row1"
    m = store.matrix(run)
    assert m is store.matrix(run) and not m.flags.writeable
    by_hand = store.returns[run].pivot(index="seed", columns="episode", values="return")
    assert np.array_equal(m, by_hand.to_numpy())
    with pytest.raises(ValueError):
        m[0, 0] = 0.0
    dead = never_learned(store, run)
    assert dead is never_learned(store, run) and not dead.flags.writeable
    assert never_learned(store, run, window=10) is not dead  # another window, another fact


def test_trained_runs_are_derived_once_and_handed_out_as_copies(runs_root, monkeypatch):
    """part_of runs once per run and build; a caller that adds a column changes only its
    copy."""
    from rlstudy.report import store as S

    fresh = R.load_runs(runs_root)
    calls: list[str] = []
    real = S.part_of
    monkeypatch.setattr(S, "part_of", lambda store, i: calls.append(i) or real(store, i))
    first = S.trained_runs(fresh)
    first["part"] = "changed by a caller"
    again = S.trained_runs(fresh)
    assert len(calls) == len(first) > 0
    assert (again["part"] != "changed by a caller").all()
    assert list(again.index) == list(fresh.runs.index[fresh.runs["results_from"].isna()])
