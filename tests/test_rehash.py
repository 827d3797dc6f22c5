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
