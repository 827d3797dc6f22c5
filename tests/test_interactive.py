"""Interactive use: paths against the project root from any folder (layout, runfiles), the
summary's published value, one params file per table row (sweep and report), and a
sweep's start and progress lines."""

from __future__ import annotations

import io
import os
from pathlib import Path

import pytest

from rlstudy import layout
from rlstudy.config import load_config, make_config
from rlstudy.runfiles import params_path, published_text, return_limits, row_budget
from rlstudy.sweep.execute import PROGRESS_EVERY_S
from rlstudy.sweep.plan import duplicate_rows

ROOT = Path(__file__).resolve().parents[1]
T11 = "params/dqn/cartpole/type1-softmax-t1-lr1e-4.yaml"


@pytest.mark.parametrize("where", ["", "notebooks", "params/dqn/cartpole"])
def test_the_project_root_from_inside_the_checkout(where, monkeypatch):
    monkeypatch.delenv(layout.ROOT_ENV, raising=False)
    assert layout.project_root(ROOT / where) == ROOT
    monkeypatch.chdir(ROOT / where)
    assert layout.resolve(T11) == ROOT / T11 and layout.resolve("/abs/x") == Path("/abs/x")


def test_the_project_root_from_elsewhere_is_the_packages_checkout(tmp_path, monkeypatch):
    monkeypatch.delenv(layout.ROOT_ENV, raising=False)
    assert layout.project_root(tmp_path) == ROOT  # editable install: lib/rlstudy -> root
    (tmp_path / "params" / "dqn").mkdir(parents=True)  # a project's root: a sweep's --root,
    assert layout.project_root(tmp_path / "params" / "dqn") == tmp_path  # a Ray worker's
    monkeypatch.setenv(layout.ROOT_ENV, str(tmp_path / "else"))
    assert layout.project_root() == tmp_path / "else"


def test_a_missing_params_file_names_where_it_looked(monkeypatch, tmp_path):
    monkeypatch.chdir(tmp_path)
    assert params_path(T11) == ROOT / T11
    with pytest.raises(Exception, match=r"params/nope.yaml: no such params file \(looked for "):
        params_path("params/nope.yaml")


def test_the_published_regret_only_beside_its_rows_budget():
    full = load_config(ROOT / T11)
    assert row_budget(1, 1) == (500, 5)
    assert published_text(full) == "published: 160,185.8"
    assert published_text(load_config(ROOT / T11, episodes=30, seeds=[0, 1])) == \
        "published: for 500 episodes × 5 seeds"
    mine = make_config({"algorithm": "dqn", "env": "CartPole-v1",
                        "published_regret": 1.0}, "x")  # a variant that dropped table/row
    assert published_text(mine) == ""
    assert published_text(make_config({"algorithm": "dqn", "env": "CartPole-v1"}, "x")) == ""


def test_bands_are_cut_at_the_returns_an_episode_can_have():
    assert return_limits(make_config({"algorithm": "dqn", "env": "CartPole-v1"}, "x")) == \
        (0.0, 500.0)
    assert return_limits(make_config({"algorithm": "reinforce", "env": "Acrobot-v1",
                                      "max_steps": 200}, "x")) == (-200.0, 0.0)


ROW = "algorithm: dqn\nenv: CartPole-v1\nlearning_rate: 1.0e-3\nseeds: [0]\ntable: 1\nrow: 1\n"


def test_two_files_for_one_table_row_are_named(tmp_path):
    a, b, c = (tmp_path / "params" / f"{n}.yaml" for n in "abc")
    a.parent.mkdir(parents=True)
    a.write_text(ROW)
    b.write_text(ROW.replace("1.0e-3", "5.0e-4"))
    c.write_text(ROW.replace("row: 1", "row: 2"))
    line = duplicate_rows([c, b, a], tmp_path)
    assert line == ("params/a.yaml and params/b.yaml both claim Table 1, row 1: one params "
                    "file per table row (a variant of a row drops 'table' and 'row')")
    b.write_text(ROW.replace("table: 1\nrow: 1\n", ""))  # the variant, as the README says
    assert duplicate_rows([a, b, c], tmp_path) is None


def test_the_sweep_stops_before_anything_trains(tmp_path, capsys):
    from rlstudy.cli import main

    params = tmp_path / "params" / "dqn" / "cartpole"
    params.mkdir(parents=True)
    (params / "a.yaml").write_text(ROW)
    (params / "b.yaml").write_text(ROW.replace("1.0e-3", "5.0e-4"))
    (tmp_path / "params" / "profiles").mkdir()
    (tmp_path / "params" / "profiles" / "tiny.yaml").write_text("episodes: 2\n")
    (tmp_path / "environment.txt").write_text("")
    rc = main(["sweep", "--root", str(tmp_path), "--notebooks", str(ROOT / "notebooks"),
               "--profile", "tiny", "--only", "*/a"])
    out = capsys.readouterr().out
    assert rc == 2 and out.strip().splitlines() == [
        "error: params/dqn/cartpole/a.yaml and params/dqn/cartpole/b.yaml both claim Table 1, "
        "row 1: one params file per table row (a variant of a row drops 'table' and 'row')"]
    assert not (tmp_path / "reports" / "runs" / "dqn").exists()


def test_the_committed_params_claim_each_row_once():
    assert duplicate_rows(layout.params_files(ROOT / "params"), ROOT) is None


class _SlowExecutor:
    """Runs nothing; its runs end when told (``finish``)."""

    slots = 2

    def __init__(self) -> None:
        self.running: list = []

    def describe(self) -> str:
        return "slow"

    def open(self) -> None: ...

    def start(self, run, job, lock) -> None:
        self.running.append(run)

    def wait(self, timeout: float) -> list:
        return []

    def stop(self) -> None: ...

    def close(self) -> None: ...


def test_a_run_says_when_it_starts_and_how_far_it_is(tmp_path):
    """A start line with the cost model's estimate, then a progress line every
    PROGRESS_EVERY_S while the run goes on."""
    import importlib

    from rlstudy.sweep.plan import Run

    E = importlib.import_module("rlstudy.sweep.execute")  # the package names the function so

    cfg = make_config({"algorithm": "dqn", "env": "CartPole-v1", "seeds": [0]}, "x")
    run = Run(name="dqn/cartpole/long", params=tmp_path / "long.yaml",
              notebook=ROOT / "notebooks" / "dqn.ipynb", out_dir=tmp_path / "out", cfg=cfg,
              cost=1260.0)
    out = io.StringIO()
    books = E._Books([run], _SlowExecutor(), "full", {}, tmp_path, out)  # noqa: SLF001
    books._begin(run)  # noqa: SLF001
    t0 = books.started[run]
    books._progress(t0 + PROGRESS_EVERY_S / 2)  # noqa: SLF001 - too early: nothing
    books._progress(t0 + PROGRESS_EVERY_S + 1)  # noqa: SLF001
    books._progress(t0 + PROGRESS_EVERY_S + 2)  # noqa: SLF001 - just printed: nothing
    lines = out.getvalue().splitlines()
    assert lines[0].startswith("start   dqn/cartpole/long") and "about 21 min" in lines[0]
    assert len(lines) == 2 and lines[1].startswith("running dqn/cartpole/long")
    assert "2.0 min  of about 21 min" in lines[1]
    for fd in books.locks.values():
        os.close(fd)
