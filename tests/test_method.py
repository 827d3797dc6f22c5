"""rlstudy.report.method: the method section's settings, equations and paragraph.

Every number read from the runs' configs, on a hand-made store: two DQN rows and a third at
another γ, beside an ablation run (left out), and no REINFORCE run.
"""

import math

import pytest

from report_fixtures import write_run
from rlstudy import report as R
from rlstudy.report.original import EQUATIONS
from rlstudy.report.plan import plan_text


@pytest.fixture
def dqn_store(tmp_path) -> R.RunStore:
    raw = dict(algorithm="dqn", env="CartPole-v1", episodes=5, batch_size=32)
    write_run(tmp_path / "dqn/cartpole/a", dict(raw, aggregation="mean"))
    write_run(tmp_path / "dqn/cartpole/b", dict(raw, aggregation="max"))
    write_run(tmp_path / "dqn/cartpole/c", dict(raw, aggregation="mean", gamma=0.9))
    write_run(tmp_path / "ablations/x/d", dict(raw, aggregation="mean", gamma=0.5,
                                               batch_size=16))
    return R.load_runs(tmp_path)


def test_method_settings_list_each_value_with_its_runs(dqn_store):
    settings = R.method_settings(dqn_store, "dqn").set_index("field")["value"]
    assert settings["gamma"] == "0.99 (2 runs), 0.9 (1 run)"  # the ablation's 0.5 is not
    assert settings["batch_size"] == "32"
    assert R.method_settings(dqn_store, "reinforce").empty


def test_equations_of_the_variants_present_in_the_originals_order(dqn_store, tmp_path):
    assert R.equations(dqn_store, "dqn") == [EQUATIONS[("dqn", "mean")],
                                             EQUATIONS[("dqn", "max")]]
    assert R.equations(dqn_store, "reinforce") == []
    write_run(tmp_path / "other/reinforce", dict(algorithm="reinforce", env="CartPole-v1",
                                                 episodes=5, baseline=True))
    assert R.equations(R.load_runs(tmp_path), "reinforce") == [EQUATIONS[("reinforce", True)]]


def test_method_text_reads_its_numbers_from_the_configs(dqn_store):
    text = R.method_text(dqn_store, "dqn")
    assert "a batch has 32" in text and "γ = 0.9 or 0.99" in text
    assert R.method_text(dqn_store, "reinforce") == (
        "No finished reinforce runs yet: the architecture is read from their configs.")


def test_verdict_rule_counts_the_checks_and_their_tests(store):
    assert R.verdict_rule([]) == plan_text(0, 0, False)
    claims = R.check_claims(store)
    tested = sum(not math.isnan(c.p_value) for c in claims)
    assert f"{len(claims)} checks, {tested} with a p-value" in R.verdict_rule(claims)
