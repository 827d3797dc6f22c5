"""The bench's update timer runs a real stacked gradient step and times it."""

import math
from pathlib import Path

import pytest

from rlstudy.bench import update_ms


def test_update_ms_times_a_stacked_gradient_step():
    ms = update_ms(2, repeats=1, steps=3)
    assert math.isfinite(ms) and 0.0 < ms < 10_000.0


@pytest.mark.slow
def test_compare_trees_times_this_tree_and_a_revision_and_leaves_no_worktree():
    import subprocess

    from rlstudy.bench import compare_trees

    [(algo, n, here, rev)] = compare_trees("HEAD", [("reinforce", 1)], repeats=1)
    assert (algo, n) == ("reinforce", 1) and here > 0 and rev > 0
    trees = subprocess.run(["git", "worktree", "list"], capture_output=True, text=True,
                           cwd=Path(__file__).resolve().parents[1]).stdout
    assert "rlstudy-bench-" not in trees
