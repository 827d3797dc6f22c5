"""Isolated timings (rlstudy.timing): the order of the measurements, the frame's columns,
the file and its checks, and a real prefix timed on a tiny config."""

from __future__ import annotations

import json

import pandas as pd
import pytest

from rlstudy.timing import (
    COLUMNS,
    TimedPair,
    load_timings,
    prefix_config,
    time_pairs,
    time_prefix,
    write_timings,
)

CFG_A = {"algorithm": "dqn", "env": "CartPole-v1", "episodes": 500, "seeds": [0, 1],
         "aggregation": "mean"}
CFG_B = {**CFG_A, "aggregation": "max"}


def _fake_measure(calls: list):
    def measure(cfg, episodes):
        calls.append((cfg["aggregation"], episodes))
        return {"episodes": episodes, "n_seeds": 2, "seed_steps": 100, "wall_s": 1.0,
                "cpu_s": 1.0, "load_before": 0.1}
    return measure


def test_time_pairs_warms_up_then_alternates_the_sides_and_keeps_no_warm_up():
    calls: list = []
    pair = TimedPair("dqn-cartpole/wall-time", "study", "a-run", CFG_A, "b-run", CFG_B,
                     "ha", "hb")
    frame = time_pairs([pair], repeats=3, measure=_fake_measure(calls))
    assert calls[:2] == [("mean", 2), ("max", 2)]  # the warm-up: two episodes each
    assert [c[0] for c in calls[2:]] == ["mean", "max", "max", "mean", "mean", "max"]
    assert all(n == 40 for _, n in calls[2:])  # DQN CartPole's prefix
    assert list(frame.columns) == COLUMNS and len(frame) == 6
    assert set(frame["inputs_hash"]) == {"ha", "hb"}
    assert frame.groupby("side")["run_id"].first().to_dict() == {"a": "a-run", "b": "b-run"}


def test_prefix_config_keeps_the_run_but_its_length_and_evaluation():
    cfg = prefix_config({**CFG_A, "eval_episodes": 10}, 3)
    assert (cfg.episodes, cfg.eval_episodes, list(cfg.seeds)) == (3, 0, [0, 1])
    assert cfg.aggregation == "mean"


def test_time_prefix_trains_the_first_episodes():
    m = time_prefix({**CFG_A, "seeds": [0]}, 2)
    assert m["episodes"] == 2 and m["n_seeds"] == 1 and m["seed_steps"] > 2
    assert m["wall_s"] > 0 and m["load_before"] >= 0


def test_write_then_load_round_trips_and_a_wrong_file_names_itself(tmp_path):
    frame = pd.DataFrame([dict.fromkeys(COLUMNS, 1)], columns=COLUMNS)
    path = tmp_path / "timings" / "isolated.csv"
    write_timings(frame, path, {"repeats": 1})
    assert load_timings(path).shape == (1, len(COLUMNS))
    assert json.loads(path.with_suffix(".json").read_text()) == {"repeats": 1}
    assert load_timings(tmp_path / "none.csv") is None
    path.write_text("claim_id,wall_s\nx,1\n")
    with pytest.raises(ValueError, match="isolated.csv: columns series"):
        load_timings(path)
