"""rlstudy.results: a run's files; meta.json is written last and marks the run done."""

from __future__ import annotations

import json
import subprocess

import pandas as pd
import pytest

from rlstudy.config import config_hash, config_to_dict, make_config
from rlstudy.results import (
    RunResult,
    atomic_write_text,
    damaged,
    file_digests,
    git_commit,
    is_done,
    load_run,
    package_versions,
    save_run,
)


def result(evaluation: bool = False) -> RunResult:
    cfg = make_config({"algorithm": "reinforce", "env": "CartPole-v1", "seeds": [0, 1],
                       "episodes": 2})
    returns = pd.DataFrame({"seed": [0, 0, 1, 1], "episode": [0, 1, 0, 1],
                            "return": [10.0, 12.0, 9.0, 30.0], "length": [10, 12, 9, 30],
                            "terminated": [True, True, True, False]})
    ev = pd.DataFrame({"seed": [0, 1], "eval_episode": [0, 0], "return": [5.0, 6.0],
                       "length": [5, 6]}) if evaluation else None
    return RunResult(config=cfg, returns=returns, wall_time_s=1.23456, device="cpu",
                     seed_steps=61, evaluation=ev)


def save(tmp_path, res=None, **extra):
    res = res or result()
    cfg = res.config
    return save_run(res, tmp_path / "run", config_to_dict(cfg), config_hash(cfg), extra or None)


def test_save_run_writes_returns_and_meta(tmp_path):
    out = save(tmp_path, params_file="params/x.yaml")
    assert sorted(p.name for p in out.iterdir()) == ["meta.json", "returns.csv"]
    pd.testing.assert_frame_equal(pd.read_csv(out / "returns.csv"), result().returns)
    meta = json.loads((out / "meta.json").read_text())
    for key in ("config", "config_hash", "seeds", "wall_time_s", "versions", "git_commit",
                "device", "seed_steps", "machine", "finished_at"):
        assert key in meta, key
    cfg = result().config
    assert meta["config"] == config_to_dict(cfg)
    assert meta["config_hash"] == config_hash(cfg)
    assert meta["seeds"] == [0, 1]
    assert meta["wall_time_s"] == 1.235
    assert meta["seed_steps"] == 61
    assert meta["params_file"] == "params/x.yaml"
    assert "python" in meta["versions"] and "numpy" in meta["versions"]


def test_save_run_writes_evaluation_when_there_is_one(tmp_path):
    out = save(tmp_path, result(evaluation=True))
    pd.testing.assert_frame_equal(pd.read_csv(out / "evaluation.csv"),
                                  result(evaluation=True).evaluation)


def test_meta_records_the_sha256_of_the_data_files_and_damage_is_named(tmp_path):
    out = save(tmp_path, result(evaluation=True))
    meta = json.loads((out / "meta.json").read_text())
    assert meta["files"] == file_digests(out) and sorted(meta["files"]) == ["evaluation.csv",
                                                                           "returns.csv"]
    assert damaged(out, meta) is None
    text = (out / "returns.csv").read_text()
    (out / "returns.csv").write_text(text.replace("30.0", "31.0"))  # one number changed
    why = damaged(out, meta, "reports/runs/x")
    assert why is not None and why.startswith("reports/runs/x/returns.csv differs")
    assert "git checkout -- reports/runs/x/returns.csv" in why
    (out / "returns.csv").write_text(text)
    (out / "evaluation.csv").unlink()
    assert "evaluation.csv is missing" in (damaged(out, meta) or "")
    assert damaged(out, {k: v for k, v in meta.items() if k != "files"}) is None  # unrecorded


def test_is_done_and_load_run(tmp_path):
    out = save(tmp_path)
    assert is_done(out)
    returns, meta = load_run(out)
    pd.testing.assert_frame_equal(returns, result().returns)
    assert meta["seeds"] == [0, 1]
    (out / "meta.json").unlink()
    assert not is_done(out)
    assert not is_done(tmp_path / "never")
    with pytest.raises(FileNotFoundError, match="meta.json"):
        load_run(out)


def test_save_run_removes_a_stale_meta_first(tmp_path, monkeypatch):
    """A re-run that dies mid-way must not leave the old meta.json claiming it is done."""
    out = save(tmp_path)
    import rlstudy.results as results

    def boom(path, text):
        if path.name == "returns.csv":
            raise OSError("disk full")
        return atomic_write_text(path, text)

    monkeypatch.setattr(results, "atomic_write_text", boom)
    with pytest.raises(OSError):
        save(tmp_path)
    assert not is_done(out)


def test_atomic_write_text_leaves_no_temp_file(tmp_path):
    path = tmp_path / "sub" / "a.txt"
    atomic_write_text(path, "one\n")
    atomic_write_text(path, "two\n")
    assert path.read_text() == "two\n"
    assert [p.name for p in path.parent.iterdir()] == ["a.txt"]


def test_atomic_write_text_cleans_up_on_failure(tmp_path):
    path = tmp_path / "a.txt"
    path.write_text("old\n")
    with pytest.raises(TypeError):
        atomic_write_text(path, 123)  # type: ignore[arg-type]
    assert path.read_text() == "old\n"  # the old file is untouched
    assert [p.name for p in tmp_path.iterdir()] == ["a.txt"]


def test_atomic_write_text_gives_the_usual_file_mode(tmp_path):
    path = tmp_path / "a.txt"
    atomic_write_text(path, "x")
    (tmp_path / "b.txt").write_text("x")
    assert path.stat().st_mode == (tmp_path / "b.txt").stat().st_mode


def test_git_commit(tmp_path):
    assert git_commit(tmp_path) is None  # not a repository
    subprocess.run(["git", "init", "-q", str(tmp_path)], check=True)
    subprocess.run(["git", "-C", str(tmp_path), "-c", "user.name=t", "-c", "user.email=t@t",
                    "commit", "-q", "--allow-empty", "-m", "x"], check=True)
    sha = git_commit(tmp_path)
    assert sha is not None and len(sha) == 40


def test_package_versions():
    v = package_versions()
    assert v["python"].count(".") == 2
    assert "pandas" in v and "rlstudy" in v


def test_git_commit_ignores_the_run_folders_a_sweep_rewrites(tmp_path):
    import subprocess

    from rlstudy.results import git_commit

    def git(*a):
        subprocess.run(["git", *a], cwd=tmp_path, check=True, capture_output=True)

    git("init", "-q")
    (tmp_path / "reports").mkdir()
    (tmp_path / "reports" / "meta.json").write_text("{}")
    (tmp_path / "code.py").write_text("x = 1\n")
    (tmp_path / "lib").mkdir()
    (tmp_path / "lib" / "m.py").write_text("")
    git("add", ".")
    git("-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "init")
    assert not git_commit(tmp_path).endswith("-dirty")
    (tmp_path / "reports" / "meta.json").write_text('{"new": 1}')
    assert not git_commit(tmp_path).endswith("-dirty")
    (tmp_path / "code.py").write_text("x = 2\n")
    assert git_commit(tmp_path).endswith("-dirty")
    assert git_commit(tmp_path / "lib").endswith("-dirty")  # asked from a subfolder (the package's)


def test_cpu_facts_name_the_cpu_and_its_vector_extensions(tmp_path):
    """Returns are bit-identical on one kind of CPU, not always across kinds: the record says
    which kind made a run."""
    from rlstudy.results import cpu_facts, provenance

    info = tmp_path / "cpuinfo"
    info.write_text("processor\t: 0\nmodel name\t: Some CPU\nflags\t\t: fpu sse2 avx2 fma\n\n"
                    "processor\t: 1\nmodel name\t: Some CPU\nflags\t\t: fpu sse2 avx2 fma\n")
    assert cpu_facts(info) == {"cpu": "Some CPU", "vector": ["avx2"]}
    info.write_text("model name\t: Other\nflags\t: avx2 avx512f amx_tile amx_bf16\n")
    assert cpu_facts(info)["vector"] == ["avx2", "avx512f", "amx_bf16", "amx_tile"]
    assert cpu_facts(tmp_path / "none") == {}
    machine = provenance()["machine"]
    assert {"platform", "processor", "cpus"} <= set(machine)
    assert ("cpu" in machine) == (cpu_facts() != {})
