"""params/: one file per row of the seed's Tables 1–8, the Figure 4 runs, and the profiles."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from rlstudy.config import ConfigError, config_hash, config_to_dict, load_config
from rlstudy.layout import params_files, run_id
from rlstudy.sweep import BUDGET_FIELDS, load_profile, load_variants

ROOT = Path(__file__).resolve().parents[1]
PARAMS = ROOT / "params"
ALL = params_files(PARAMS)
ABLATIONS = [p for p in ALL if p.relative_to(PARAMS).parts[0] == "ablations"]
# table rows' configurations on fresh seeds, and the uniform policy's yardstick
FRESH = [p for p in ALL if p.stem.endswith("-fresh")]
UNIFORM = [p for p in ALL if p.relative_to(PARAMS).parts[0] == "uniform"]
FILES = [p for p in ALL if p not in ABLATIONS + FRESH + UNIFORM]  # the seed's rows
# what each ablation folder changes from the run it is compared with
ABLATION_FIELDS = {"aggregation-scope": {"aggregation_scope"}, "target-sync": {"target_sync"},
                   "critic": {"critic_trained", "baseline"},
                   "reset-seed": {"reset_seed_every_episode"},
                   "reinforce-choices": {"critic_target", "normalize"},
                   # one defect at a time: exactly one field, each a defect's option
                   "dqn-defects": {"aggregation_scope", "target_sync", "time_limit_as_termination",
                                   "reset_seed_every_episode"},
                   "reinforce-defects": {"time_limit_as_termination", "critic_trained",
                                         "baseline_scale", "reset_seed_every_episode"},
                   # Figure 6's runs, one remedy each for seeds that never learn
                   "never-learn": {"learning_rate", "entropy_coef", "normalize"}}
ROWS = {1: 4, 2: 4, 3: 3, 4: 3, 5: 2, 6: 5, 7: 2, 8: 4}  # rows per table in the seed
FIGURES = {2: {(1, 1), (2, 1)}, 3: {(3, 1), (4, 1)}, 5: {(5, 2), (6, 5)}, 6: {(7, 2), (8, 4)}}
# a few published regrets, transcribed independently of the params files
PUBLISHED = {(1, 1): 160185.8, (2, 4): 181109.8, (3, 3): 196055.0, (4, 2): 260968.2,
             (5, 2): 96623.0, (6, 5): 65617.4, (7, 1): 201706.8, (8, 4): 67496.4}


def _cfgs():
    return {p: load_config(p) for p in FILES}


def _rel(p: Path) -> str:
    return p.relative_to(PARAMS).as_posix()


@pytest.mark.parametrize("path", FILES, ids=_rel)
def test_each_file_loads_and_is_laid_out(path: Path):
    cfg = load_config(path)
    algo, env, _ = _rel(path).split("/")
    assert cfg.algorithm == algo
    assert {"cartpole": "CartPole-v1", "acrobot": "Acrobot-v1"}[env] == cfg.env
    assert cfg.label
    text = path.read_text()
    assert text.startswith("# "), "a comment naming the row it reproduces"
    values = [ln.split(":", 1)[1].strip() for ln in text.splitlines()
              if ln and not ln.startswith("#")]
    bad = [v for v in values if re.fullmatch(r"-?\d+e-?\d+", v)]
    assert not bad, f"write floats like 1.0e-4, not {bad}"


def test_one_file_per_table_row():
    cfgs = _cfgs()
    rows = sorted((c.table, c.row) for c in cfgs.values() if c.table is not None)
    assert rows == sorted((t, r) for t, n in ROWS.items() for r in range(1, n + 1))
    dqn = [c for c in cfgs.values() if c.table is not None and c.algorithm == "dqn"]
    assert len(dqn) == 14 and len(rows) - len(dqn) == 13
    for c in cfgs.values():
        if c.table is not None:
            assert c.published_regret is not None and c.published_regret > 0
            assert c.seeds == (0, 1, 2, 3, 4)
            assert (c.algorithm == "dqn") == (c.table <= 4)
    for (t, r), value in PUBLISHED.items():
        assert [c.published_regret for c in cfgs.values() if (c.table, c.row) == (t, r)] == [value]


def test_episodes_follow_the_seed():
    for c in _cfgs().values():
        if c.algorithm == "dqn":
            assert c.episodes == (500 if c.env == "CartPole-v1" else 1000)
        elif c.table is None:  # Figures 5-6 draw the tables' last rows
            assert c.episodes == 500
        else:
            assert c.episodes == (500 if c.row == ROWS[c.table] else 1000)


def test_figures():
    cfgs = _cfgs()
    for fig, rows in FIGURES.items():
        assert {(c.table, c.row) for c in cfgs.values() if c.figure == fig} == rows
    fig4 = [c for c in cfgs.values() if c.figure == 4]
    assert sorted(c.aggregation for c in fig4) == ["max", "mean"]
    for c in fig4:
        assert c.table is None and c.seeds == tuple(range(10)) and c.episodes == 1000
        assert (c.env, c.policy, c.temperature, c.learning_rate) == ("Acrobot-v1", "softmax",
                                                                     1.0, 1.0e-3)


def test_results_from_points_at_a_matching_run():
    cfgs = _cfgs()
    derived = {p: c for p, c in cfgs.items() if c.results_from}
    # Tables 3-4's softmax rows from Figure 4's 10 seeds; Figures 5-6's rows from 20 seeds
    assert {(c.table, c.row) for c in derived.values()} == {(3, 1), (4, 1), (5, 2), (6, 5),
                                                            (7, 2), (8, 4)}
    for c in derived.values():
        src = load_config(ROOT / c.results_from)
        assert src.results_from is None and src.table is None
        assert len(src.seeds) == (10 if c.algorithm == "dqn" else 20)
        assert config_hash(src) == config_hash(c) and set(c.seeds) <= set(src.seeds)


@pytest.mark.parametrize("path", ABLATIONS, ids=_rel)
def test_an_ablation_changes_only_its_fields_from_the_run_it_names(path: Path):
    text = path.read_text()
    m = re.match(r"# Ablation: .+; compare with (params/\S+\.yaml)\n", text)
    assert m, "the first line names the run it is compared with"
    cfg, base = load_config(path), load_config(ROOT / m[1])
    display = {"label", "table", "row", "figure", "published_regret"}
    changed = {k for k, v in config_to_dict(cfg).items()
               if config_to_dict(base).get(k) != v} - display
    folder = _rel(path).split("/")[1]
    assert changed and changed <= ABLATION_FIELDS[folder]
    assert len(changed) == 1 or not folder.endswith("-defects")
    assert cfg.table is None and cfg.figure is None and cfg.results_from is None
    assert cfg.label and cfg.label != base.label


_DQN = re.compile(r"type(?P<type>[12])-(?:softmax-t(?P<tau>[\d.]+)|egreedy-e(?P<eps>[\d.]+))"
                  r"-lr(?P<lr>[\de-]+)$")
_RF = re.compile(r"(?P<base>no)?baseline-h(?P<h>\d+)-lr(?P<lr>[\de-]+)(?:-clr(?P<clr>[\de-]+))?$")


@pytest.mark.parametrize("path", FILES, ids=_rel)
def test_name_says_the_row(path: Path):
    cfg = load_config(path)
    stem = re.sub(r"^fig[456]-", "", path.stem)
    if cfg.algorithm == "dqn":
        m = _DQN.match(stem)
        assert m, stem
        assert cfg.aggregation == {"1": "mean", "2": "max"}[m["type"]]
        assert cfg.learning_rate == float(m["lr"])
        if m["tau"]:
            assert cfg.policy == "softmax" and cfg.temperature == float(m["tau"])
        else:
            assert cfg.policy == "epsilon_greedy" and cfg.epsilon == float(m["eps"])
            assert (cfg.epsilon_min, cfg.epsilon_decay) == (1.0e-4, 0.99)
        assert cfg.table in ((1, 2) if cfg.env == "CartPole-v1" else (3, 4, None))
        if cfg.table:
            assert cfg.table % 2 == int(m["type"]) % 2
    else:
        m = _RF.match(stem)
        assert m, stem
        assert cfg.baseline is (m["base"] is None)
        assert cfg.policy_hidden == int(m["h"]) and cfg.learning_rate == float(m["lr"])
        assert cfg.critic_hidden == 16
        fig_run = path.stem.startswith("fig")  # the 20-seed runs behind Figures 5-6
        if cfg.baseline:
            assert cfg.critic_learning_rate == float(m["clr"])
            assert cfg.table == (None if fig_run else 6 if cfg.env == "CartPole-v1" else 8)
        else:
            assert m["clr"] is None
            assert cfg.table == (None if fig_run else 5 if cfg.env == "CartPole-v1" else 7)
        if fig_run:
            assert cfg.seeds == tuple(range(20))



def test_profiles():
    name, full = load_profile("full", PARAMS)
    assert (name, full) == ("full", {})
    name, smoke = load_profile("smoke", PARAMS)
    assert name == "smoke" and set(smoke) <= set(BUDGET_FIELDS)
    assert smoke["seeds"] == [0, 1] and smoke["episodes"] <= 10
    for path in (PARAMS / "profiles").glob("*.yaml"):
        load_profile(str(path), PARAMS)
    for p in ALL:  # every file still loads under the smoke budget
        load_config(p, **smoke)


def test_a_profile_only_overrides_budget_fields(tmp_path: Path):
    bad = tmp_path / "fast.yaml"
    bad.write_text("episodes: 3\nlearning_rate: 1.0e-2\n")
    with pytest.raises(ConfigError, match="'learning_rate': a profile may only override"):
        load_profile(str(bad), PARAMS)


def test_the_replica_switches_on_every_defect_for_the_study_s_runs():
    (replica,) = load_variants(PARAMS)
    assert replica.name == "replica" and replica.of == "study"
    assert replica.fields["dqn"] == {"aggregation_scope": "batch", "target_sync": "seed_episodes",
                                     "time_limit_as_termination": True,
                                     "reset_seed_every_episode": True}
    assert replica.fields["reinforce"] == {"time_limit_as_termination": True,
                                           "reset_seed_every_episode": True,
                                           "critic_trained": False, "baseline_scale": "raw"}
    every = {run_id(p, PARAMS): load_config(p) for p in ALL}
    covered = {n: c for n, c in every.items() if replica.covers(n, c)}
    assert sum(c.table is not None for c in covered.values()) == 27
    # the figures' runs (2 per figure 2-6) and the fresh-seed runs: the same seeds as ours
    assert sorted(n for n, c in covered.items() if c.figure is not None) == sorted(
        n for n, c in every.items() if c.figure is not None and not n.startswith("ablations/"))
    assert sum(n.endswith("-fresh") for n in covered) == len(FRESH) == 5
    assert not any(n.startswith(("ablations/", "uniform/")) for n in covered)


@pytest.mark.parametrize("path", FRESH, ids=_rel)
def test_fresh_seeds_run_a_table_rows_configuration_on_seeds_that_did_not_pick_it(path: Path):
    cfg = load_config(path)
    rows = [load_config(p) for p in FILES if load_config(p).table is not None]
    same = [r for r in rows if config_hash(r) == config_hash(cfg)]
    assert same, "the configuration of a table row"
    assert cfg.table is None and cfg.row is None and cfg.figure is None
    assert not set(cfg.seeds) & set(same[0].seeds)


def test_the_uniform_policys_yardstick():
    assert [_rel(p) for p in UNIFORM] == ["uniform/acrobot/random.yaml"]
    cfg = load_config(UNIFORM[0])
    assert cfg.algorithm == "uniform" and cfg.env == "Acrobot-v1" and cfg.eval_episodes == 0
    assert len(cfg.seeds) * cfg.episodes >= 2000
