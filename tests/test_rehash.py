"""tools/rehash.py: which verified runs move to a new key, and which stop it writing."""

from __future__ import annotations

import argparse
import contextlib
import importlib.util
from pathlib import Path
from types import SimpleNamespace

import pytest

_SPEC = importlib.util.spec_from_file_location(
    "rehash", Path(__file__).resolve().parents[1] / "tools" / "rehash.py")
assert _SPEC is not None and _SPEC.loader is not None
rehash = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(rehash)


def _run(name: str) -> SimpleNamespace:
    return SimpleNamespace(name=name, derived=False, variant=None,
                           cfg=SimpleNamespace(algorithm="dqn", env="Acrobot-v1"))


@pytest.fixture()
def world(monkeypatch):
    """Runs a (reproduces here), b (does not; made elsewhere; REV's code agrees with
    today's), c (does not; made here), d (does not; made elsewhere; REV's code differs)."""
    runs = {n: _run(n) for n in "abcd"}
    monkeypatch.setattr(rehash, "retrain", lambda run, episodes: [[run.name], [episodes]])
    monkeypatch.setattr(rehash, "verify", lambda run, episodes, ours:
                        None if run.name == "a" else f"{ours[0][0]} differs")
    monkeypatch.setattr(rehash, "_made_elsewhere", lambda meta, here: meta["made"] != here)
    monkeypatch.setattr(rehash, "same_as_rev",
                        lambda run, episodes, tree, ours: ours == [["b"], [15]])
    monkeypatch.setattr(rehash, "rev_tree", lambda rev: contextlib.nullcontext(Path(".")))
    return runs


HERE = {"platform": "this machine"}


def _todo(world: dict[str, SimpleNamespace], names: str) -> list[tuple[SimpleNamespace, dict]]:
    """(run, its meta.json) pairs; b and d were made on another machine."""
    return [(world[n], {"made": {"platform": "another"} if n in "bd" else HERE}) for n in names]


def _args(accept: bool) -> argparse.Namespace:
    return argparse.Namespace(every=True, episodes=15, accept_elsewhere=accept, rev="REV")


@pytest.mark.parametrize("names, accept, moved, problems", [
    ("a", False, [], []),
    ("ab", False, [], ["b differs"]),  # a mismatch explained by nothing: nothing written
    ("ab", True, ["b"], []),  # made elsewhere, both codes agree here: it moves
    ("abc", True, [], ["c differs"]),  # made on this machine: unexplained
    ("abd", True, ["b"], ["d differs"]),  # REV's code retrains it otherwise: the change did
])
def test_only_a_run_made_elsewhere_that_both_codes_retrain_alike_moves(world, names, accept,
                                                                         moved, problems):
    found: list[str] = []
    got = rehash._verified(_todo(world, names), _args(accept), found, HERE)
    assert (got, found) == (moved, problems)


def test_one_run_per_kind_unless_every(world):
    found: list[str] = []
    args = _args(True)
    args.every = False  # a, b, c, d are one kind: only a (the first) is retrained
    assert rehash._verified(_todo(world, "abcd"), args, found, HERE) == [] and found == []


def test_made_elsewhere_needs_another_machine_and_todays_versions():
    from rlstudy.results import machine, package_versions

    here = machine()
    other = {"platform": "Linux-another-kernel"}
    assert rehash._made_elsewhere({"machine": other, "versions": package_versions()}, here)
    assert not rehash._made_elsewhere({"machine": here, "versions": package_versions()}, here)
    assert not rehash._made_elsewhere({"machine": other, "versions": {"torch": "0.1"}}, here)


def test_made_elsewhere_compares_the_recorded_cpu_facts_where_there_are_some():
    from rlstudy.results import package_versions

    here = {"platform": "Linux-a", "cpu": "AMD EPYC", "vector": ["avx2", "avx512f"]}
    versions = package_versions()
    same_kind = {"platform": "Linux-b", "cpu": "AMD EPYC", "vector": ["avx512f", "avx2"]}
    other_kind = {"platform": "Linux-a", "cpu": "AMD EPYC", "vector": ["avx2"]}
    assert not rehash._made_elsewhere({"machine": same_kind, "versions": versions}, here)
    assert rehash._made_elsewhere({"machine": other_kind, "versions": versions}, here)
    # no CPU facts in the record: its platform decides
    assert rehash._made_elsewhere({"machine": {"platform": "Linux-b"}, "versions": versions},
                                  here)


def _keyed(inputs: dict, **meta: object) -> dict:
    from rlstudy.sweep.hashing import canonical, sha

    return {"inputs": inputs, "inputs_hash": sha(canonical(inputs)), "device": "cpu", **meta}


def _why(stored: dict, today: dict, rev: dict | None, envs: dict | None = None,
         meta: dict | None = None, derived: bool = False) -> str | None:
    run = SimpleNamespace(name="dqn/x", inputs=today, derived=derived, source=None,
                          cfg=SimpleNamespace(algorithm="dqn"))
    return rehash.why_not(run, _keyed(stored, **(meta or {})), rev, envs or {}, {}, {}, "REV")


BASE = {"params": "p", "profile": "f", "config": "c", "notebook": "n", "library": "old-lib",
        "environment": "old-env"}
TODAY = {**BASE, "library": "new-lib", "environment": "new-env", "device": "cpu"}


def test_why_not_moves_only_the_same_run_made_with_rev_s_code_and_today_s_packages():
    from rlstudy.results import package_versions

    root_env = (rehash.ROOT / "environment.txt").read_text()
    envs = {"old-env": root_env}
    versions = package_versions()
    ok = dict(stored=BASE, today=TODAY, rev=BASE, envs=envs, meta={"versions": versions})
    assert _why(**ok) is None
    assert "do not give its inputs_hash" in rehash.why_not(
        SimpleNamespace(name="x", inputs=TODAY, derived=False),
        {**_keyed(BASE), "inputs_hash": "0"}, BASE, envs, {}, {}, "REV")
    assert _why(**{**ok, "today": {**TODAY, "config": "c2"}}) == \
        "its config changed; it must retrain"
    assert "resolves to cuda" in _why(**{**ok, "today": {**TODAY, "device": "cuda"}})
    assert _why(**{**ok, "rev": None}) == "not a run at REV"
    assert _why(**{**ok, "rev": {**BASE, "library": "x"}}) == "its library is not REV's"
    assert _why(**{**ok, "envs": {}}) == "made with an environment this repository never had"
    moved_pin = root_env.replace("torch==2.13.0", "torch==2.12.0")
    assert "pins of the packages its code imports changed" in _why(
        **{**ok, "envs": {"old-env": moved_pin}})
    # a pin of a package its code does not import moves nothing
    assert _why(**{**ok, "envs": {"old-env": root_env + "ruff==0.0.1\n"}}) is None
    older = {**versions, "numpy": "1.0.0"}
    assert _why(**{**ok, "meta": {"versions": older}}) == \
        f"it recorded numpy 1.0.0, {versions['numpy']} is installed today"
    assert _why(**{**ok, "meta": {"versions": versions, "device": "cuda"}}) == \
        "trained on cuda; --verify retrains on the CPU"
    assert _why(**{**ok, "stored": {**BASE, "environment": "new-env"}, "rev":
                   {**BASE, "environment": "new-env"}}) is None  # today's digest already


def test_verify_compares_every_seed_over_the_stated_episodes(tmp_path: Path):
    import pandas as pd

    rows = [[s, e, float(10 + s + e), 10 + s + e] for s in (3, 4) for e in range(4)]
    pd.DataFrame(rows, columns=["seed", "episode", "return", "length"]).to_csv(
        tmp_path / "returns.csv", index=False)
    run = SimpleNamespace(name="dqn/x", out_dir=tmp_path,
                          cfg=SimpleNamespace(seeds=[3, 4], episodes=4))
    assert rehash.verify(run, 3, [r for r in rows if r[1] < 3]) is None
    ours = [r if (r[0], r[1]) != (4, 2) else [4, 2, 99.0, 16] for r in rows if r[1] < 3]
    assert rehash.verify(run, 3, ours) == \
        "dqn/x: seed 4 from episode 2 differ from returns.csv (of 2 seeds, 3 episodes)"
    assert rehash.verify(run, 2, [r for r in ours if r[1] < 2]) is None
