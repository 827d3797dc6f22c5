"""rlstudy.metrics: pure functions, checked on inputs small enough to do by hand."""

from __future__ import annotations

import ast
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import rlstudy
from rlstudy.metrics import (
    first_solved_episode,
    mean_std,
    regret,
    regret_per_episode,
    returns_matrix,
    rolling_mean,
)


def frame(per_seed: dict[int, list[float]]) -> pd.DataFrame:
    rows = [(s, e, r, 1) for s, rs in per_seed.items() for e, r in enumerate(rs)]
    return pd.DataFrame(rows, columns=["seed", "episode", "return", "length"])


def test_regret_by_hand():
    r = regret(frame({0: [10.0, 8.0, 10.0], 1: [0.0, 5.0, 10.0]}), optimal=10.0)
    assert list(r.index) == [0, 1]
    assert list(r) == [2.0, 15.0]
    assert r.name == "regret"
    assert rlstudy.regret is regret


def test_regret_can_be_negative_for_a_loose_optimum_and_is_zero_at_it():
    assert regret(frame({0: [5.0, 5.0]}), optimal=5.0).iloc[0] == 0.0
    assert regret(frame({0: [6.0]}), optimal=5.0).iloc[0] == -1.0


def test_regret_acrobot_style_negative_returns():
    r = regret(frame({3: [-500.0, -100.0]}), optimal=0.0)
    assert r.loc[3] == 600.0


def test_regret_per_episode_divides_by_each_seeds_episodes():
    df = pd.concat([frame({0: [8.0, 8.0, 8.0, 8.0]}), frame({1: [5.0, 5.0]})])
    r = regret_per_episode(df, optimal=10.0)
    assert list(r) == [2.0, 5.0]
    assert r.name == "regret_per_episode"


def test_mean_std_uses_sample_std():
    m, s = mean_std(np.array([1.0, 2.0, 3.0]))
    assert m == 2.0 and s == pytest.approx(1.0)
    assert mean_std(pd.Series([4.0])) == (4.0, 0.0)
    m, s = mean_std(pd.Series([2.0, 4.0]))
    assert (m, s) == (3.0, pytest.approx(2 ** 0.5))


def test_rolling_mean_by_hand():
    m = np.array([[1.0, 3.0, 5.0, 7.0], [0.0, 0.0, 6.0, 0.0]])
    np.testing.assert_allclose(rolling_mean(m, window=2), [[1, 2, 4, 6], [0, 0, 3, 3]])
    np.testing.assert_allclose(rolling_mean(m, window=3), [[1, 2, 3, 5], [0, 0, 2, 2]])
    np.testing.assert_allclose(rolling_mean(m, window=1), m)
    np.testing.assert_allclose(rolling_mean(m[0], window=100), [1, 2, 3, 4])  # 1-D too


def test_first_solved_episode_by_hand():
    m = np.array([
        [0.0, 10.0, 10.0, 0.0, 0.0],  # mean of (1, 2) = 10 at episode 2
        [0.0, 0.0, 0.0, 0.0, 20.0],  # (3, 4) mean 10 at episode 4
        [9.0, 9.0, 9.0, 9.0, 9.0],  # never
    ])
    np.testing.assert_array_equal(first_solved_episode(m, threshold=10.0, window=2), [2, 4, -1])
    np.testing.assert_array_equal(first_solved_episode(m, threshold=9.0, window=1), [1, 4, 0])


def test_first_solved_episode_needs_a_full_window():
    m = np.full((2, 3), 500.0)
    np.testing.assert_array_equal(first_solved_episode(m, 475.0, window=100), [-1, -1])
    np.testing.assert_array_equal(first_solved_episode(m, 475.0, window=3), [2, 2])


def test_returns_matrix_orders_seeds_and_episodes():
    df = frame({2: [1.0, 2.0], 0: [3.0, 4.0]}).sample(frac=1.0, random_state=0)
    seeds, m = returns_matrix(df)
    np.testing.assert_array_equal(seeds, [0, 2])
    np.testing.assert_array_equal(m, [[3.0, 4.0], [1.0, 2.0]])


def test_returns_matrix_rejects_ragged_returns():
    df = pd.concat([frame({0: [1.0, 2.0]}), frame({1: [1.0]})])
    with pytest.raises(ValueError, match="ragged"):
        returns_matrix(df)


@pytest.mark.parametrize("module", ["metrics.py", "results.py"])
def test_ground_floor_modules_do_not_import_torch(module):
    tree = ast.parse((Path(rlstudy.__file__).parent / module).read_text())
    names = [a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names]
    names += [n.module or "" for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)]
    assert not [n for n in names if n.split(".")[0] == "torch"]


def test_evaluation_means_by_hand():
    from rlstudy.metrics import evaluation_means

    ev = pd.DataFrame({"seed": [1, 1, 0, 0, 0], "eval_episode": [0, 1, 0, 1, 2],
                       "return": [10.0, 20.0, 3.0, 6.0, 9.0], "length": [10, 20, 3, 6, 9]})
    out = evaluation_means(ev)
    assert out.index.tolist() == [0, 1] and out.tolist() == [6.0, 15.0]


def test_never_learned_by_hand():
    """Acrobot-like returns (worst -500, best 0): a seed whose best 2-episode mean stays within
    5% of the range (25) above -500 never learns; one rise above it is enough to learn."""
    from rlstudy.metrics import never_learned

    m = np.array([[-500.0, -500, -500, -500],   # flat at the worst
                  [-500.0, -480, -480, -500],   # best 2-mean -480: within 25 of -500
                  [-500.0, -500, -450, -460],   # best 2-mean -455: learned
                  [-500.0, -300, -500, -500]])  # one good episode: 2-mean -400, learned
    assert never_learned(m, -500.0, 0.0, window=2).tolist() == [True, True, False, False]
    assert never_learned(m[:, :1], -500.0, 0.0, window=20).tolist() == [True] * 4
