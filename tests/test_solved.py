"""rlstudy.report.solved: is each figure's run solved, as one fact per run (the last-100
training and greedy-evaluation means with their clipped t intervals, the plan's verdict per
bar) and the table that words it."""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from report_fixtures import rewrite, write_run
from rlstudy import report as R
from rlstudy.report import plan
from rlstudy.report import solved as S
from rlstudy.stats import t_interval

RUN = "dqn/cartpole/a"


def _hand_made(root: Path, last: list[float], greedy: list[float]) -> R.RunStore:
    """One Figure 2 run of CartPole-v1, 120 episodes, one seed per ``last``: seed s returns
    last[s] in every episode (0: it never learns) and greedy[s] in evaluation."""
    raw = dict(algorithm="dqn", env="CartPole-v1", episodes=120, figure=2, eval_episodes=2,
               seeds=list(range(len(last))))
    run = write_run(root / RUN, raw, seed=1)
    for name, values in (("returns", last), ("evaluation", greedy)):
        frame = pd.read_csv(run / f"{name}.csv")
        frame["return"] = frame["seed"].map(dict(enumerate(values)))
        rewrite(run, f"{name}.csv", frame)
    return R.load_runs(root)


LAST = [300.0, 310.0, 320.0, 330.0, 340.0]
GREEDY = [480.0, 481.0, 482.0, 483.0, 484.0]


def test_a_runs_solved_fact_holds_its_intervals_and_the_plans_verdicts(tmp_path):
    store = _hand_made(tmp_path, LAST, GREEDY)
    facts = S.solved_runs(store)
    assert facts is S.solved_runs(store)  # derived once per store
    (s,) = facts
    assert (s.figure, s.seeds, s.mixture) == (2, 5, False)
    assert s.train == t_interval(np.array(LAST))  # inside [0, 500]: not clipped
    assert s.greedy is not None and s.greedy.estimate == pytest.approx(482.0)
    assert [(b.who, b.value, b.train, b.greedy) for b in s.bars] == [
        ("original", 195.0, "confirmed", "confirmed"),
        ("gymnasium", 475.0, "refuted", "confirmed")]
    table = S.solved_table(store)
    assert table.iloc[0]["Original's bar"] == "195: yes / yes"
    assert table.iloc[0]["Gymnasium's bar"] == "475: no / yes"


def test_a_seed_that_never_learns_makes_the_verdicts_a_mixtures(tmp_path):
    """11 of 12 seeds clear gymnasium's 475, one never learns: most seeds clear the bar
    (the mixture's rule), though the mean over seeds (453.75) does not."""
    last = [0.0] + [489.0 + s for s in range(1, 12)]
    (s,) = S.solved_runs(_hand_made(tmp_path, last, [490.0] * 12))
    assert s.mixture and s.train.estimate == pytest.approx(np.mean(last))
    assert s.bars[1].train == "confirmed"
    assert plan.above(np.array(last), 475.0, False, (0.0, 500.0)).outcome != "confirmed"


def test_an_interval_past_the_possible_returns_is_cut_and_decides_nothing(tmp_path):
    greedy = [420.0, 500.0, 500.0, 500.0, 500.0]
    (s,) = S.solved_runs(_hand_made(tmp_path, LAST, greedy))
    assert s.greedy is not None and t_interval(np.array(greedy)).high > 500.0
    assert s.greedy.high == 500.0 and s.greedy.estimate == pytest.approx(484.0)
    assert s.bars[1].greedy == "inconclusive"  # a cut interval decides nothing


def test_without_an_evaluation_the_greedy_side_is_empty(tmp_path):
    store = _hand_made(tmp_path, LAST, GREEDY)
    store.evaluation.clear()
    (s,) = S.solved_runs(store)
    assert s.greedy is None and all(b.greedy is None for b in s.bars)
    assert S.solved_table(store).iloc[0]["Greedy evaluation"] == "–"
    assert S.solved_table(store).iloc[0]["Original's bar"] == "195: yes / –"


def test_solved_table_has_one_line_per_figure_run(store):
    solved = R.solved_table(store)
    want = sum(len(R.figure_runs(store, f)) for f in R.SEED_FIGURES)
    assert len(solved) == want and list(solved["Figure"]) == sorted(solved["Figure"])
    assert set(solved["Seeds"]) == {5, 10}  # Figure 4's runs have 10
    for col, bar in (("Original's bar", "195"), ("Gymnasium's bar", "475")):
        cartpole = solved[solved["Figure"].isin([2, 5])][col]
        assert cartpole.str.startswith(f"{bar}: ").all(), (col, cartpole.tolist())
    assert solved[solved["Figure"] == 3]["Original's bar"].str.startswith("−100: ").all()


