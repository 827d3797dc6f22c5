"""rlstudy.report.diagnosis: first successes, the entropy collapse, fail rates with exact
intervals and Fisher's test, the uniform policy's yardstick — on hand-made runs."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pandas as pd
import pytest

from rlstudy.config import config_hash, config_to_dict, make_config
from rlstudy.report import diagnosis as D
from rlstudy.report.store import load_runs

E = 40  # episodes


def _run(root: Path, run_id: str, stuck: list[int], seeds: int = 20, algorithm: str = "reinforce",
         first: int = 3) -> None:
    """Acrobot runs: a learner succeeds from episode ``first`` on (return -100) with entropy
    falling slowly; a stuck seed scores -500 every episode, its entropy collapsing at
    episode 10."""
    raw = {"algorithm": algorithm, "env": "Acrobot-v1", "episodes": E,
           "seeds": list(range(seeds)), "eval_episodes": 0}
    cfg = make_config(raw)
    rows = []
    for s in range(seeds):
        for e in range(E):
            if s in stuck:
                ret, term, h = -500.0, False, (1.05 if e < 10 else 0.05)
            else:
                ok = e >= first + s % 3
                ret, term, h = (-100.0 if ok else -500.0), ok, 1.05 - 0.01 * e
            rows.append((s, e, ret, int(-ret), term, h))
    d = root / run_id
    d.mkdir(parents=True)
    cols = ["seed", "episode", "return", "length", "terminated", "entropy"]
    frame = pd.DataFrame(rows, columns=cols)
    if algorithm != "reinforce":
        frame = frame.drop(columns="entropy")
    frame.to_csv(d / "returns.csv", index=False)
    meta = {"config": config_to_dict(cfg), "config_hash": config_hash(cfg),
            "seeds": list(cfg.seeds), "wall_time_s": 1.0, "device": "cpu", "seed_steps": 1,
            "git_commit": "0" * 40, "versions": {}, "machine": {}, "params_file": "synthetic",
            "finished_at": "2024-01-01T00:00:00+00:00"}
    (d / "meta.json").write_text(json.dumps(meta))


@pytest.fixture
def store(tmp_path: Path):
    root = tmp_path / "runs"
    (no_b, with_b) = (run for _, run in D.FIGURE_RUNS)
    _run(root, no_b, stuck=[4, 10, 12, 14, 19])
    _run(root, with_b, stuck=[2, 5, 9])
    _run(root, "ablations/never-learn/acrobot-nobaseline-lr1e-3", stuck=[])
    _run(root, "ablations/never-learn/acrobot-nobaseline-entropy0.01", stuck=[1, 2, 3, 4, 5, 6])
    _run(root, "dqn/acrobot/x", stuck=[], seeds=3, algorithm="dqn")
    uniform = {"algorithm": "uniform", "env": "Acrobot-v1", "episodes": 50, "seeds": [0, 1],
               "eval_episodes": 0}
    d = root / D.YARDSTICK_RUN
    d.mkdir(parents=True)
    hits = [(s, e, -200.0 if (s * 50 + e) % 25 == 0 else -500.0, 200, (s * 50 + e) % 25 == 0)
            for s in (0, 1) for e in range(50)]
    pd.DataFrame(hits, columns=["seed", "episode", "return", "length", "terminated"]).to_csv(
        d / "returns.csv", index=False)
    cfg = make_config(uniform)
    (d / "meta.json").write_text(json.dumps({"config": config_to_dict(cfg),
                                             "params_file": "synthetic", "seeds": [0, 1]}))
    return load_runs(root)


def test_exact_interval_is_clopper_pearson():
    iv = D.exact_interval(5, 20)
    assert iv.estimate == 0.25
    assert iv.low == pytest.approx(0.0866, abs=1e-4) and iv.high == pytest.approx(0.4910, abs=1e-4)
    assert D.exact_interval(0, 20).low == 0.0


def test_seed_courses_find_first_success_and_collapse(store):
    run = D.FIGURE_RUNS[0][1]
    courses = D.seed_courses(store, run)
    assert [c.seed for c in courses] == list(range(20))
    stuck = {c.seed for c in courses if not c.learned}
    assert stuck == {4, 10, 12, 14, 19}
    for c in courses:
        if c.learned:
            assert c.first_success == 3 + c.seed % 3
            assert c.collapse is None  # 1.05 - 0.01 e stays above half of log 3 (0.549)
        else:
            assert c.first_success is None and c.collapse == 10
            assert c.final_entropy == pytest.approx(0.05)


def test_fail_rates_test_each_variant_against_its_unchanged_run(store):
    rates = {r.run: r for r in D.fail_rates(store)}
    ref = rates[D.FIGURE_RUNS[0][1]]
    assert (ref.stuck, ref.seeds, ref.p, ref.reference) == (5, 20, None, None)
    lr = rates["ablations/never-learn/acrobot-nobaseline-lr1e-3"]
    assert (lr.stuck, lr.reference) == (0, D.FIGURE_RUNS[0][1])
    assert lr.p == pytest.approx(0.0471, abs=1e-3)  # Fisher, 0/20 vs 5/20
    ent = rates["ablations/never-learn/acrobot-nobaseline-entropy0.01"]
    assert ent.p == pytest.approx(1.0)
    # Holm over the two variant tests: the smaller p doubled
    assert lr.p_holm == pytest.approx(min(1.0, 2 * lr.p))
    assert ent.learner_regret is not None and ent.learner_regret.low < ent.learner_regret.high
    assert "ablations/critic/acrobot-frozen" not in rates  # missing runs are left out


def test_yardstick_and_dqn_and_sentences(store):
    stick = D.yardstick(store)
    assert (stick.successes, stick.episodes, stick.seeds) == (4, 100, 2)
    assert D.dqn_stuck(store) == (1, 3, 0)
    diags = D.diagnoses(store)
    assert [d.label for d in diags] == [label for label, _ in D.DIAGNOSED]
    text = " ".join(D.diagnosis_sentences(diags, D.fail_rates(store), stick, D.dqn_stuck(store)))
    assert "in 4.0% of episodes (4 of 100" in text
    assert ("Figure 6, without baseline: 5 of 20 seeds never learn, and 5 of them never reach "
            "the goal once") in text
    assert "collapse" in text and "at episode 10 (median" in text
    assert "No Dueling DQN seed is stuck" in text
    assert "Of the 2 changes tried on 20 seeds, none change" in text  # Holm: 0.094 > 0.05
    rows = D.fail_rate_rows(D.fail_rates(store))
    assert rows["Seeds that never learn"].iloc[0].startswith("5 of 20 (")
    fig = D.entropy_plot(diags)
    assert fig is not None and len(fig.axes) == 3
    assert "the seeds that never learn keep a spread-out policy" not in text
    assert D.entropy_plot([]) is None
    assert math.isclose(diags[0].uniform_entropy, math.log(3))


def test_the_baseline_claims_are_read_in_the_fail_rates_light(store):
    """Figure 6's two runs: the stuck share on each side with Fisher's p, then regret and the
    first -100 among the learners only; nothing without both runs."""
    said = D.baseline_in_light(store, threshold=-200.0)
    assert len(said) == 2
    assert "3 of 20 with it, 5 of 20 without" in said[0] and "no difference shown" in said[0]
    # learners score -100 from episode 3-5 on: the 40-episode window (cut to the run) first
    # reaches -200 at its last episode, 39; with -100 as the bar none gets there
    assert ("first 40-episode mean of −200 or better: episode 39 (median of the 17 of 17 that "
            "get there) with the baseline, episode 39 (median of the 15 of 15") in said[1]
    assert "none of the 17 gets there" in D.baseline_in_light(store)[1]


def test_no_reading_without_figure_6s_runs(tmp_path):
    _run(tmp_path / "runs", D.FIGURE_RUNS[0][1], stuck=[1])
    assert D.baseline_in_light(load_runs(tmp_path / "runs")) == []


def test_diagnoses_and_the_dqn_count_are_derived_once(store):
    """The notebook and the summary's facts both read diagnoses() and dqn_stuck(): computed
    once per store (a new list each time, the same Diagnosis objects)."""
    fresh = load_runs(store.root)
    first, second = D.diagnoses(fresh), D.diagnoses(fresh)
    assert first is not second and all(a is b for a, b in zip(first, second)) and first
    assert D.dqn_stuck(fresh) is D.dqn_stuck(fresh)


def test_the_baseline_reading_is_a_fact_counted_from_the_runs(store):
    """baseline_light(): Figure 6's stuck seeds on each side, the learners' regret difference
    and first episodes, counted here from the runs; derived once per store and threshold."""
    from rlstudy.metrics import first_solved_episode
    from rlstudy.report.store import never_learned

    (_, without), (_, with_b) = D.FIGURE_RUNS
    b = D.baseline_light(store, -200.0)
    assert b is D.baseline_light(store, -200.0) and b is not D.baseline_light(store)
    sa, sb = never_learned(store, without), never_learned(store, with_b)
    assert (b.stuck_with, b.seeds_with, b.stuck_without, b.seeds_without) == (
        int(sb.sum()), sb.size, int(sa.sum()), sa.size)
    rb, ra = store.seed_regrets(with_b)[~sb], store.seed_regrets(without)[~sa]
    assert b.diff is not None and b.diff.estimate == pytest.approx(rb.mean() - ra.mean())
    first = first_solved_episode(store.matrix(with_b)[~sb], -200.0, b.window)
    assert b.first_with == tuple(int(t) for t in first) and len(b.first_without) == ra.size
    assert f"{b.stuck_with} of {b.seeds_with} with it" in D.baseline_in_light(store, -200.0)[0]
