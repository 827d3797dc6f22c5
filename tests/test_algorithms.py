"""rlstudy.algorithms: one entry per algorithm, and a toy third algorithm that needs no edit
outside its own entry and module (config, train(), the cache key, the report's label)."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from rlstudy import algorithms
from rlstudy.config import ConfigError, DQNConfig, ReinforceConfig, make_config
from rlstudy.sweep.hashing import algorithm_modules, library_digest
from rlstudy.train import train

TOY = textwrap.dedent('''
    """A toy algorithm: a uniform random policy, every seed at once."""
    from __future__ import annotations

    from dataclasses import dataclass
    from typing import Any, Literal

    import numpy as np

    from rlstudy.config import CommonConfig
    from rlstudy.envs import make_envs
    from rlstudy.exploration import seed_generators
    from rlstudy.loops import ACTION_STREAM, Trained


    @dataclass(frozen=True)
    class ToyConfig(CommonConfig):
        """Acts uniformly at random."""

        algorithm: Literal["toy"] = "toy"
        """Which agent trains."""
        flavour: Literal["plain", "fancy"] = "plain"
        """The variant field."""


    def train(cfg: ToyConfig, device: Any, progress: Any = False) -> Trained:
        seeds = list(cfg.seeds)
        envs = make_envs(cfg.env, seeds, cfg.max_steps, cfg.reset_seed_every_episode)
        rngs = seed_generators(seeds, ACTION_STREAM)
        records, steps = [], 0
        for k, (env, rng) in enumerate(zip(envs, rngs)):
            for episode in range(cfg.episodes):
                env.reset()
                total, length, done, ended = 0.0, 0, False, False
                while not done:
                    _, r, ended, cut = env.step(int(rng.integers(env.n_actions)))
                    total, length, done = total + r, length + 1, ended or cut
                records.append((seeds[k], episode, total, length, bool(ended), 0.5))
                steps += length
            env.close()
        return Trained(records, steps, {}, extra_columns=("toy_column",))
''')


@pytest.fixture
def toy(tmp_path: Path, monkeypatch: pytest.MonkeyPatch):
    (tmp_path / "rlstudy_toy.py").write_text(TOY)
    monkeypatch.syspath_prepend(str(tmp_path))
    entry = algorithms.register(algorithms.Algorithm(
        name="toy", label="Toy", config="rlstudy_toy:ToyConfig", loop="rlstudy_toy:train",
        evaluation="mode", variant_field="flavour",
        variant_labels=(("plain", "plain toy"), ("fancy", "fancy toy"))))
    yield entry
    algorithms.unregister("toy")
    sys.modules.pop("rlstudy_toy", None)


def test_the_study_registers_its_two_algorithms():
    assert algorithms.names()[:2] == ("dqn", "reinforce")
    assert algorithms.resolve(algorithms.get("dqn").config) is DQNConfig
    assert algorithms.resolve(algorithms.get("reinforce").config) is ReinforceConfig
    assert algorithms.get("dqn").notebook == "dqn.ipynb"
    assert algorithms.label("reinforce") == "REINFORCE"
    assert algorithms.get("dqn").variant_label("max") == "type 2 (max)"
    assert algorithms.get("reinforce").variant_label(True) == "with baseline"
    for entry in algorithms.entries():  # every notebook an entry names exists
        assert (Path(__file__).resolve().parents[1] / "notebooks" / entry.notebook).is_file()


def test_an_unknown_algorithm_is_one_line_naming_the_known_ones():
    with pytest.raises(ConfigError, match="'foo' is not allowed; use one of 'dqn', 'reinforce'"):
        make_config({"algorithm": "foo", "env": "CartPole-v1"})
    with pytest.raises(KeyError, match="unknown algorithm 'foo'"):
        algorithms.get("foo")


def test_a_toy_third_algorithm_needs_only_its_entry_and_module(toy):
    cfg = make_config({"algorithm": "toy", "env": "CartPole-v1", "episodes": 3, "seeds": [1, 0],
                       "eval_episodes": 0, "flavour": "fancy"})
    assert type(cfg).__name__ == "ToyConfig" and cfg.max_steps == 500
    with pytest.raises(ConfigError, match="unknown field for algorithm 'toy'"):
        make_config({"algorithm": "toy", "env": "CartPole-v1", "baseline": True})
    result = train(cfg)
    df = result.returns
    assert list(df.columns) == ["seed", "episode", "return", "length", "terminated", "toy_column"]
    assert list(df["seed"]) == [0, 0, 0, 1, 1, 1]
    assert result.seed_steps == int(df["length"].sum())
    # the cache key: the toy module and the rlstudy modules it reaches, nothing of the agents
    modules = algorithm_modules("toy")
    assert "rlstudy_toy" in modules and "rlstudy.envs" in modules
    assert not any(m.startswith("rlstudy.agents") for m in modules)
    assert library_digest("toy") != library_digest("dqn")
    assert algorithms.label("toy") == "Toy" and toy.variant_label("fancy") == "fancy toy"


def test_reading_the_registry_and_the_report_loads_no_torch_or_gymnasium():
    code = ("import sys, rlstudy, rlstudy.algorithms, rlstudy.report, rlstudy.report.build; "
            "rlstudy.algorithms.get('dqn').label; "
            "print(sorted(m for m in ('torch', 'gymnasium') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True,
                         text=True).stdout
    assert out.strip() == "[]"


def test_the_package_names_load_lazily_and_train_stays_the_function():
    code = ("import sys, rlstudy; before = 'torch' in sys.modules; "
            "import rlstudy.runfiles, rlstudy.train; "
            "print(before, callable(rlstudy.train), rlstudy.load_config.__module__)")
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True,
                         text=True).stdout
    assert out.split() == ["False", "True", "rlstudy.config"]
