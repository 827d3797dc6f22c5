"""rlstudy.config: params files are validated; every problem is one ConfigError line."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

import rlstudy
from rlstudy.cli import main
from rlstudy.config import (
    ConfigError,
    DQNConfig,
    ReinforceConfig,
    config_hash,
    config_to_dict,
    load_config,
    make_config,
    with_overrides,
)

DQN = "algorithm: dqn\nenv: CartPole-v1\n"
REINFORCE = "algorithm: reinforce\nenv: CartPole-v1\n"


def write(tmp_path: Path, text: str, name: str = "run.yaml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


# (id, file text, field named in the message or None, what the message must say is allowed)
BAD = [
    ("unknown-key", DQN + "learning_rat: 1.0e-3\n", "learning_rat", "did you mean 'learning_rate'"),
    ("other-algorithms-key", DQN + "baseline: true\n", "baseline", "unknown field"),
    ("wrong-type-int", DQN + "episodes: ten\n", "episodes", "expected an integer"),
    ("float-for-int", DQN + "episodes: 10.5\n", "episodes", "expected an integer"),
    ("wrong-type-bool", REINFORCE + "baseline: 'yes'\n", "baseline", "true or false"),
    ("wrong-type-seeds", DQN + "seeds: 3\n", "seeds", "list of integers"),
    ("bool-seed", DQN + "seeds: [true, 1]\n", "seeds", "expected an integer"),
    ("wrong-type-env", "algorithm: dqn\nenv: 5\n", "env", "expected a string"),
    ("yaml-string-number", DQN + "learning_rate: 1e-4\n", "learning_rate", "1.0e-4"),
    ("lr-zero", DQN + "learning_rate: 0.0\n", "learning_rate", "> 0"),
    ("lr-negative", DQN + "learning_rate: -1.0e-3\n", "learning_rate", "> 0"),
    ("critic-lr-zero", REINFORCE + "critic_learning_rate: 0\n", "critic_learning_rate", "> 0"),
    ("gamma-zero", DQN + "gamma: 0.0\n", "gamma", "(0, 1]"),
    ("gamma-above-one", DQN + "gamma: 1.01\n", "gamma", "(0, 1]"),
    ("epsilon-negative", DQN + "epsilon: -0.1\n", "epsilon", "[0, 1]"),
    ("epsilon-above-one", DQN + "epsilon: 1.5\n", "epsilon", "[0, 1]"),
    ("epsilon-min-above-one", DQN + "epsilon: 1.0\nepsilon_min: 1.5\n", "epsilon_min", "[0, 1]"),
    ("epsilon-min-negative", DQN + "epsilon_min: -0.01\n", "epsilon_min", "[0, 1]"),
    ("epsilon-min-above-epsilon", DQN + "epsilon: 0.1\nepsilon_min: 0.2\n", "epsilon_min",
     "must be <="),
    ("epsilon-decay-zero", DQN + "epsilon_decay: 0.0\n", "epsilon_decay", "(0, 1]"),
    ("epsilon-decay-above-one", DQN + "epsilon_decay: 1.1\n", "epsilon_decay", "(0, 1]"),
    ("temperature-zero", DQN + "temperature: 0.0\n", "temperature", "> 0"),
    ("temperature-negative", DQN + "temperature: -1.0\n", "temperature", "> 0"),
    ("episodes-zero", DQN + "episodes: 0\n", "episodes", ">= 1"),
    ("seeds-empty", DQN + "seeds: []\n", "seeds", "at least one seed"),
    ("seeds-duplicate", DQN + "seeds: [0, 1, 0]\n", "seeds", "each seed once"),
    ("batch-over-buffer", DQN + "batch_size: 128\nbuffer_size: 64\n", "batch_size",
     "buffer_size"),
    ("unknown-algorithm", "algorithm: ppo\nenv: CartPole-v1\n", "algorithm", "'dqn', 'reinforce'"),
    ("missing-algorithm", "env: CartPole-v1\n", "algorithm", "missing; name the algorithm: dqn"),
    ("empty-file", "", "algorithm", "missing; name the algorithm"),
    ("max-steps-over-the-limit", "algorithm: dqn\nenv: MountainCar-v0\noptimal_return: -100.0\n"
     "max_steps: 500\n", "max_steps", "exceeds MountainCar-v0's registered time limit 200"),
    ("bad-value-says-what-the-field-means", DQN + "temperature: -1.0\n", "temperature",
     "must be > 0 (Softmax temperature"),
    ("unknown-env", "algorithm: dqn\nenv: CartPole-v9\n", "env", "CartPole-v1"),
    ("missing-env", "algorithm: dqn\n", "env", "CartPole-v1"),
    ("continuous-env-pendulum", "algorithm: dqn\nenv: Pendulum-v1\n", "env", "only Discrete"),
    ("continuous-env-mcc", "algorithm: reinforce\nenv: MountainCarContinuous-v0\n", "env",
     "only Discrete"),
    ("no-known-optimum", "algorithm: dqn\nenv: MountainCar-v0\n", "optimal_return",
     "set optimal_return"),
    ("unknown-aggregation", DQN + "aggregation: sum\n", "aggregation", "'mean', 'max'"),
    ("unknown-policy", DQN + "policy: greedy\n", "policy", "'softmax', 'epsilon_greedy'"),
    ("unknown-device", DQN + "device: tpu\n", "device", "'cpu'"),
    ("malformed-yaml", DQN + "episodes: [1, 2\n", None, "malformed YAML"),
    ("not-a-mapping", "- algorithm\n- dqn\n", None, "expected a mapping"),
    ("a-field-twice", DQN + "episodes: 5\nepisodes: 7\n", "episodes", "given twice"),
]


@pytest.mark.parametrize(("text", "field", "allowed"), [b[1:] for b in BAD],
                         ids=[b[0] for b in BAD])
def test_bad_params_raise_one_line_config_error(tmp_path, text, field, allowed):
    path = write(tmp_path, text)
    with pytest.raises(ConfigError) as info:
        load_config(path)
    msg = str(info.value)
    assert "\n" not in msg
    assert msg.startswith(f"{path}: ")
    if field is not None:
        assert f"field '{field}'" in msg
    assert allowed in msg


def test_missing_file_is_a_config_error(tmp_path):
    path = tmp_path / "nope.yaml"
    with pytest.raises(ConfigError, match="no such params file") as info:
        load_config(path)
    assert str(path) in str(info.value) and "\n" not in str(info.value)


def test_config_error_is_a_value_error_exported_at_top_level():
    assert rlstudy.ConfigError is ConfigError
    assert issubclass(ConfigError, ValueError)


@pytest.mark.parametrize(("text", "field", "allowed"), [b[1:] for b in BAD[::4]],
                         ids=[b[0] for b in BAD[::4]])
def test_cli_run_bad_params_exits_2_with_the_one_line(tmp_path, capsys, text, field, allowed):
    """``python -m rlstudy run FILE`` is ``sys.exit(main())``; test_cli runs the subprocess."""
    path = write(tmp_path, text)
    with pytest.raises(ConfigError) as info:
        load_config(path)
    code = main(["run", str(path), "--out", str(tmp_path / "out"), "--quiet"])
    captured = capsys.readouterr()
    assert code == 2
    assert captured.out == ""
    assert captured.err == f"error: {info.value}\n"
    assert not (tmp_path / "out").exists()


def test_cli_missing_file_exits_2(tmp_path, capsys):
    code = main(["run", str(tmp_path / "nope.yaml"), "--out", str(tmp_path / "out")])
    captured = capsys.readouterr()
    assert code == 2
    assert captured.out == ""
    assert captured.err.count("\n") == 1 and "no such params file" in captured.err


# -- valid files ---------------------------------------------------------------------------

def test_defaults_and_known_optimal_returns(tmp_path):
    cfg = load_config(write(tmp_path, DQN))
    assert isinstance(cfg, DQNConfig)
    assert cfg.optimal_return == 500.0
    assert (cfg.gamma, cfg.max_steps, cfg.batch_size, cfg.buffer_size) == (0.99, 500, 64, 50000)
    assert (cfg.target_update, cfg.target_update_every, cfg.polyak_tau) == ("hard", 20, 0.01)
    assert (cfg.shared_hidden, cfg.value_hidden, cfg.advantage_hidden) == (64, 256, 256)
    assert cfg.aggregation_scope == "state" and cfg.target_sync == "steps"
    assert cfg.eval_episodes == 10  # every run evaluates its final agents by default
    acro = load_config(write(tmp_path, "algorithm: reinforce\nenv: Acrobot-v1\n", "a.yaml"))
    assert isinstance(acro, ReinforceConfig)
    assert acro.optimal_return == 0.0
    assert acro.critic_hidden == 16 and acro.critic_trained and not acro.baseline


def test_explicit_optimal_return_for_an_env_without_a_known_one(tmp_path):
    cfg = load_config(write(tmp_path, "algorithm: dqn\nenv: MountainCar-v0\n"
                                      "optimal_return: -100.0\n"))
    assert cfg.optimal_return == -100.0


@pytest.mark.parametrize("line", [
    "gamma: 1.0", "epsilon: 0.0\nepsilon_min: 0.0", "epsilon: 1.0", "epsilon_decay: 1.0",
    "learning_rate: 1.0e-4", "temperature: 0.01", "episodes: 1", "seeds: [7]",
    "batch_size: 64\nbuffer_size: 64", "learning_rate: 1",  # an int where a float is expected
])
def test_boundary_values_are_accepted(tmp_path, line):
    load_config(write(tmp_path, DQN + line + "\n"))


def test_int_for_float_field_becomes_float(tmp_path):
    cfg = load_config(write(tmp_path, DQN + "learning_rate: 1\n"))
    assert cfg.learning_rate == 1.0 and isinstance(cfg.learning_rate, float)


def test_seeds_list_becomes_a_tuple(tmp_path):
    cfg = load_config(write(tmp_path, DQN + "seeds: [2, 0]\n"))
    assert cfg.seeds == (2, 0)


def test_load_config_overrides(tmp_path):
    path = write(tmp_path, DQN + "episodes: 500\nseeds: [0, 1, 2, 3, 4]\n")
    cfg = load_config(path, episodes=3, seeds=[0, 1])
    assert cfg.episodes == 3
    assert cfg.seeds == (0, 1)


def test_load_config_override_none_is_ignored(tmp_path):
    path = write(tmp_path, DQN + "episodes: 7\nseeds: [4]\n")
    cfg = load_config(path, episodes=None, seeds=None, device=None)
    assert cfg.episodes == 7
    assert cfg.seeds == (4,)
    assert cfg.device == "auto"


def test_overrides_are_validated_too(tmp_path):
    path = write(tmp_path, DQN)
    with pytest.raises(ConfigError, match="field 'episodes'"):
        load_config(path, episodes=0)
    with pytest.raises(ConfigError, match="did you mean 'episodes'"):
        load_config(path, episode=3)


def test_config_is_frozen(tmp_path):
    cfg = load_config(write(tmp_path, DQN))
    with pytest.raises(dataclasses.FrozenInstanceError):
        cfg.episodes = 3  # type: ignore[misc]


def test_config_hash_ignores_seeds_and_labels_but_not_training_fields():
    base = make_config({"algorithm": "dqn", "env": "CartPole-v1"})
    h = config_hash(base)
    assert len(h) == 16
    assert config_hash(with_overrides(base, seeds=[9])) == h
    assert config_hash(with_overrides(base, label="x", table=1, published_regret=1.0)) == h
    assert config_hash(with_overrides(base, learning_rate=1.0e-3)) != h
    assert config_hash(with_overrides(base, aggregation="max")) != h


def test_config_to_dict_round_trips():
    cfg = make_config({"algorithm": "reinforce", "env": "Acrobot-v1", "seeds": [1, 2],
                       "baseline": True})
    raw = config_to_dict(cfg)
    assert raw["seeds"] == [1, 2]
    assert make_config(raw) == cfg


def test_with_overrides_validates():
    base = make_config({"algorithm": "dqn", "env": "CartPole-v1"})
    assert with_overrides(base, episodes=2).episodes == 2
    with pytest.raises(ConfigError, match="field 'gamma'"):
        with_overrides(base, gamma=2.0)


def test_max_steps_defaults_to_the_registered_time_limit(tmp_path):
    assert load_config(write(tmp_path, DQN)).max_steps == 500
    car = "algorithm: dqn\nenv: MountainCar-v0\noptimal_return: -100.0\n"
    assert load_config(write(tmp_path, car)).max_steps == 200
    assert load_config(write(tmp_path, car + "max_steps: 150\n")).max_steps == 150


def test_every_field_has_a_docstring():
    from rlstudy.config import ReinforceConfig, field_help

    for cls in (DQNConfig, ReinforceConfig):
        helps = field_help(cls)
        names = [f.name for f in dataclasses.fields(cls)]
        assert sorted(helps) == sorted(names), set(names) ^ set(helps)
        assert all(len(h) > 5 and "\n" not in h for h in helps.values())
    assert "per state" in field_help(DQNConfig)["aggregation_scope"]


def test_entropy_coef_defaults_to_zero_and_refuses_a_negative_bonus():
    base = {"algorithm": "reinforce", "env": "CartPole-v1"}
    assert make_config(base).entropy_coef == 0.0
    with pytest.raises(ConfigError,
                       match="field 'entropy_coef': -0.1 is not allowed; must be >= 0"):
        make_config({**base, "entropy_coef": -0.1})
