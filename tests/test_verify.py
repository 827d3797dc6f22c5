"""rlstudy.verify: retrain every committed run's seeds and compare them bit for bit."""

from __future__ import annotations

import io
import json
from pathlib import Path

import pandas as pd
import pytest

import rlstudy
from rlstudy.config import config_hash, config_to_dict, make_config
from rlstudy.results import file_digests, save_run
from rlstudy.verify import first_differences, machine_kind, verify

RAW = {"algorithm": "dqn", "env": "CartPole-v1", "episodes": 4, "seeds": [0, 1],
       "eval_episodes": 0, "batch_size": 8, "buffer_size": 500}


def _frame(rows: list[tuple[int, int, float, int]]) -> pd.DataFrame:
    return pd.DataFrame(rows, columns=["seed", "episode", "return", "length"])


def test_first_differences_name_each_seed_s_first_differing_episode():
    old = _frame([(0, 0, 10.0, 10), (0, 1, 12.0, 12), (1, 0, 9.0, 9), (1, 1, 30.0, 30)])
    assert first_differences(old, old.copy(), 2) == {}
    new = old.copy()
    new.loc[3, "return"] = 31.0  # seed 1, episode 1
    assert first_differences(old, new, 2) == {1: 1}
    assert first_differences(old, new, 1) == {}  # only the first episode compared
    new.loc[0, "length"] = 11  # seed 0, episode 0: a length alone differs
    assert first_differences(old, new, 2) == {0: 0, 1: 1}
    assert first_differences(old, new[new["seed"] == 0], 2)[1] == 0  # a seed gone


@pytest.fixture(scope="module")
def made_here(tmp_path_factory) -> Path:
    """A tiny run trained and saved on this machine (its record: this machine's CPU)."""
    cfg = make_config(RAW)
    root = tmp_path_factory.mktemp("verify") / "runs"
    save_run(rlstudy.train(cfg), root / "dqn/cartpole/tiny", config_to_dict(cfg),
             config_hash(cfg))
    return root


def _copy(made_here: Path, tmp_path: Path) -> Path:
    import shutil

    shutil.copytree(made_here, tmp_path / "runs")
    return tmp_path / "runs"


def _alter(root: Path, rehash: bool, machine: dict | None = None) -> None:
    """Change seed 1's last return; ``rehash``: record the new file's hash (a changed run, not
    a damaged file); ``machine``: its record names another machine."""
    run = root / "dqn/cartpole/tiny"
    ret = pd.read_csv(run / "returns.csv")
    ret.loc[ret.index[-1], "return"] += 1.0
    ret.to_csv(run / "returns.csv", index=False)
    meta = json.loads((run / "meta.json").read_text())
    if rehash:
        meta["files"] = file_digests(run)
    if machine is not None:
        meta["machine"] = machine
    (run / "meta.json").write_text(json.dumps(meta))


def _verify(root: Path, episodes: int | None = None) -> tuple[int, str]:
    out = io.StringIO()
    return verify(root, episodes, None, out, root.parent), out.getvalue()


def test_a_run_made_here_retrains_identically(made_here: Path):
    rc, out = _verify(made_here)
    assert rc == 0, out
    assert "identical dqn/cartpole/tiny: 2 seeds through episode 4" in out
    assert f"{machine_kind(json.loads((made_here / 'dqn/cartpole/tiny/meta.json').read_text())['machine'])}: 1 of 1 identical" in out  # noqa: E501


def test_a_difference_on_this_machine_s_kind_of_cpu_is_an_error(made_here: Path,
                                                                 tmp_path: Path):
    root = _copy(made_here, tmp_path)
    _alter(root, rehash=True)
    rc, out = _verify(root)
    assert rc == 1
    assert ("differs   dqn/cartpole/tiny: seed 1 from episode 3 (1 identical); the same kind "
            "as the retrain's") in out
    assert "a bug, not rounding" in out.splitlines()[-1]
    rc, out = _verify(root, episodes=3)  # the altered episode is not compared
    assert rc == 0 and "through episode 3" in out


def test_a_difference_on_another_kind_of_cpu_is_reported_not_an_error(made_here: Path,
                                                                     tmp_path: Path):
    root = _copy(made_here, tmp_path)
    _alter(root, rehash=True, machine={"platform": "Linux-elsewhere", "cpu": "Other CPU",
                                       "vector": ["avx2"]})
    rc, out = _verify(root)
    assert rc == 0
    assert "seed 1 from episode 3 (1 identical); made on Other CPU (avx2)" in out
    assert "  Other CPU (avx2): 0 of 1 identical" in out


def test_a_damaged_run_is_an_error_and_is_not_retrained(made_here: Path, tmp_path: Path):
    root = _copy(made_here, tmp_path)
    _alter(root, rehash=False)
    calls = []
    out = io.StringIO()
    rc = verify(root, None, None, out, root.parent,
                retrain=lambda cfg, n: calls.append(n) or pd.DataFrame())
    assert rc == 1 and calls == []
    assert "PROBLEM   dqn/cartpole/tiny: runs/dqn/cartpole/tiny/returns.csv differs" in \
        out.getvalue()


def test_a_derived_run_is_checked_at_its_source(made_here: Path, tmp_path: Path):
    root = _copy(made_here, tmp_path)
    derived = root / "dqn/cartpole/row"
    derived.mkdir()
    (derived / "returns.csv").write_text("seed,episode,return,length\n")
    (derived / "meta.json").write_text(json.dumps({"results_from": {"run_dir": "x"}}))
    rc, out = _verify(root)
    assert rc == 0 and "1 run under" in out and "row" not in out


def test_against_another_tree_compares_without_retraining(made_here: Path, tmp_path: Path):
    """The same runs retrained elsewhere (another profile's runs folder): compared file to
    file, only the runs that tree has, named by the machine its records name."""
    import shutil

    other = tmp_path / "other"
    shutil.copytree(made_here, other)
    _alter(other, rehash=True, machine={"platform": "x", "cpu": "Other CPU", "vector": []})
    out = io.StringIO()
    calls: list[int] = []
    rc = verify(made_here, None, None, out, made_here.parent,
                retrain=lambda cfg, n: calls.append(n) or pd.DataFrame(), against=other)
    text = out.getvalue()
    assert calls == [] and "made on Other CPU (no AVX2)" in text.splitlines()[0]
    assert "seed 1 from episode 3" in text and rc == 0  # another kind than the one compared
    empty = tmp_path / "empty"
    empty.mkdir()
    rc = verify(made_here, None, None, io.StringIO(), made_here.parent, against=empty)
    assert rc == 1  # no run to compare


def test_a_damaged_retrain_in_the_other_tree_is_a_problem_not_a_traceback(made_here: Path,
                                                                         tmp_path: Path):
    import shutil

    other = tmp_path / "other"
    shutil.copytree(made_here, other)
    (other / "dqn/cartpole/tiny/returns.csv").write_text("seed,episode\n0,")
    out = io.StringIO()
    rc = verify(made_here, None, None, out, made_here.parent, against=other)
    assert rc == 1 and "PROBLEM   dqn/cartpole/tiny: its retrain: " in out.getvalue()
