"""Run configurations: one dataclass per algorithm, loaded from flat YAML and validated.

Every problem with a params file raises :class:`ConfigError` with one line naming the
file, the field, what is wrong and what is allowed.
"""

from __future__ import annotations

import ast
import dataclasses
import difflib
import functools
import hashlib
import inspect
import json
import math
import textwrap
import types
import typing
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal, Union

import yaml

from rlstudy import algorithms
from rlstudy.envs import check_env_id, optimal_return, time_limit

__all__ = [
    "ConfigError",
    "CommonConfig",
    "DQNConfig",
    "ReinforceConfig",
    "UniformConfig",
    "Config",
    "load_config",
    "make_config",
    "config_hash",
    "config_to_dict",
    "field_help",
]


class ConfigError(ValueError):
    """A params file or override is invalid; the message is one line for the user."""


@dataclass(frozen=True)
class CommonConfig:
    """Fields every run has; each algorithm's config class extends it."""

    env: str
    """Gymnasium id of an env with discrete actions and a vector observation (CartPole-v1)."""
    episodes: int = 500
    """Episodes per seed."""
    seeds: tuple[int, ...] = (0, 1, 2, 3, 4)
    """One independent agent per seed, trained as one stack."""
    max_steps: int | None = None
    """Steps per episode at most (a truncation, not a termination). None: the env's registered
    time limit (CartPole-v1 and Acrobot-v1: 500); a cap above that limit is refused."""
    gamma: float = 0.99
    """Discount factor."""
    device: Literal["auto", "cpu", "cuda"] = "auto"
    """Where the networks live: auto takes cuda when torch sees a GPU, else cpu."""
    optimal_return: float | None = None
    """Best episodic return, the zero of regret; None: the env's known value."""
    reset_seed_every_episode: bool = False
    """True: the original's defect 5, reset(seed=seed) at every episode (the same start state)."""
    time_limit_as_termination: bool = False
    """True: the original's defect 3, an episode cut by the time limit is learnt from as if it
    had terminated (no bootstrap at the last step), as the old gym API's single done flag does."""
    eval_episodes: int = 10
    """Evaluation episodes per seed after training (0: none)."""
    published_regret: float | None = None
    """The original report's regret for this row, shown beside ours."""
    table: int | None = None
    """The original report's table this row reproduces."""
    row: int | None = None
    """The row of that table (1-based)."""
    figure: int | None = None
    """The original report's figure this run draws."""
    label: str | None = None
    """A short name for plots and tables."""
    results_from: str | None = None
    """Sweep only: take these seeds' results from that params file's run instead of training."""


@dataclass(frozen=True)
class DQNConfig(CommonConfig):
    """A Dueling DQN run (type 1: mean aggregation, type 2: max)."""

    algorithm: Literal["dqn"] = "dqn"
    """Which agent trains: dqn (notebooks/dqn.ipynb) or reinforce (notebooks/reinforce.ipynb)."""
    aggregation: Literal["mean", "max"] = "mean"
    """Type 1 (mean) or type 2 (max) dueling head."""
    aggregation_scope: Literal["state", "batch"] = "state"
    """Over which the dueling head's mean/max runs: state (per state, over actions) or batch
    (the original's defect 1: over every state and action of the batch)."""
    policy: Literal["softmax", "epsilon_greedy"] = "softmax"
    """Behaviour policy."""
    temperature: float = 1.0
    """Softmax temperature (the original's "tau")."""
    epsilon: float = 0.1
    """Initial epsilon for epsilon_greedy."""
    epsilon_min: float = 1.0e-4
    """Epsilon floor."""
    epsilon_decay: float = 0.99
    """Epsilon <- max(epsilon_min, epsilon * decay) after each episode."""
    learning_rate: float = 1.0e-4
    """Adam step size."""
    batch_size: int = 64
    """Transitions per gradient step."""
    buffer_size: int = 50000
    """Replay capacity per seed."""
    target_update: Literal["hard", "polyak"] = "hard"
    """Hard copy or Polyak averaging."""
    target_update_every: int = 20
    """Gradient steps between hard copies."""
    target_sync: Literal["steps", "seed_episodes"] = "steps"
    """When the hard copy happens: steps (every target_update_every gradient steps) or
    seed_episodes (the original's defect 2: at every update of every 20th episode)."""
    polyak_tau: float = 0.01
    """Polyak rate: target <- tau * online + (1 - tau) * target."""
    shared_hidden: int = 64
    """Shared layer width."""
    value_hidden: int = 256
    """Value stream width."""
    advantage_hidden: int = 256
    """Advantage stream width."""


@dataclass(frozen=True)
class ReinforceConfig(CommonConfig):
    """A Monte-Carlo REINFORCE run, without or with a learned baseline (critic)."""

    algorithm: Literal["reinforce"] = "reinforce"
    """Which agent trains: dqn (notebooks/dqn.ipynb) or reinforce (notebooks/reinforce.ipynb)."""
    baseline: bool = False
    """Subtract a learned V(s) from the return."""
    policy_hidden: int = 32
    """Policy hidden width."""
    critic_hidden: int = 16
    """Critic hidden width."""
    learning_rate: float = 1.0e-3
    """Policy Adam step size."""
    critic_learning_rate: float = 1.0e-2
    """Critic Adam step size."""
    critic_target: Literal["td0", "mc"] = "td0"
    """The critic's regression target: td0 (r + gamma V(s'), as the original's text says) or mc
    (the Monte-Carlo return)."""
    critic_trained: bool = True
    """False: the original's defect 4a, the critic never learns (its loss reaches a copy)."""
    baseline_scale: Literal["matched", "raw"] = "matched"
    """matched: the baseline is subtracted from the return on one scale (G - V, then
    standardised if normalize); raw: the original's defect 4b, V subtracted unscaled from the
    per-episode standardised returns."""
    normalize: bool = True
    """Standardise the per-episode weights (G or G - V) before the update."""
    entropy_coef: float = 0.0
    """Entropy bonus: the actor's loss subtracts this times the policy's entropy summed over
    the episode's steps (0: plain REINFORCE, as the original)."""
    eval_sample: bool = False
    """Evaluation: sample the policy (True) or take its mode (False)."""


@dataclass(frozen=True)
class UniformConfig(CommonConfig):
    """A uniform random policy: the yardstick for how often acting at random reaches the goal."""

    algorithm: Literal["uniform"] = "uniform"
    """Which agent plays: uniform (notebooks/uniform.ipynb) learns nothing."""


Config = Union[DQNConfig, ReinforceConfig, UniformConfig]

_POSITIVE = {
    "learning_rate", "critic_learning_rate", "temperature", "polyak_tau",
}
_AT_LEAST_ONE = {
    "episodes", "max_steps", "batch_size", "buffer_size", "target_update_every",
    "shared_hidden", "value_hidden", "advantage_hidden", "policy_hidden", "critic_hidden",
}
_UNIT_CLOSED = {"epsilon", "epsilon_min"}  # [0, 1]
_UNIT_HALF_OPEN = {"gamma", "epsilon_decay", "polyak_tau"}  # (0, 1]


def _fail(source: str, name: str, message: str, explain: bool = False) -> ConfigError:
    """The one-line error; ``explain`` adds what the field means (for a wrong value)."""
    meaning = _meaning(name) if explain else ""
    return ConfigError(f"{source}: field '{name}': {message}"
                       + (f" ({meaning})" if meaning else ""))


def _meaning(name: str) -> str:
    """The first sentence of a field's docstring, or '' for a name no config has."""
    text = {**field_help(ReinforceConfig), **field_help(DQNConfig)}.get(name, "")
    return text.split(". ")[0].rstrip(".")


def _coerce(source: str, name: str, value: Any, tp: Any) -> Any:
    """Check ``value`` against the annotation ``tp`` and return it in canonical form."""
    origin = typing.get_origin(tp)
    args = typing.get_args(tp)
    if origin in (Union, types.UnionType):
        if value is None and type(None) in args:
            return None
        inner = [a for a in args if a is not type(None)]
        return _coerce(source, name, value, inner[0])
    if origin is Literal:
        if value not in args:
            allowed = ", ".join(repr(a) for a in args)
            return _raise(source, name, f"{value!r} is not allowed; use one of {allowed}")
        return value
    if origin is tuple:
        if not isinstance(value, (list, tuple)):
            return _raise(source, name, f"expected a list of integers, got {value!r}")
        return tuple(_coerce(source, name, v, int) for v in value)
    if tp is bool:
        if not isinstance(value, bool):
            return _raise(source, name, f"expected true or false, got {value!r}")
        return value
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            return _raise(source, name, f"expected an integer, got {value!r}")
        return value
    if tp is float:
        if isinstance(value, str):
            hint = " (write floats like 1.0e-4: YAML reads 1e-4 as a string)"
            return _raise(source, name, f"expected a number, got the string {value!r}{hint}")
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            return _raise(source, name, f"expected a number, got {value!r}")
        if not math.isfinite(value):
            return _raise(source, name, f"expected a finite number, got {value!r}")
        return float(value)
    if tp is str:
        if not isinstance(value, str):
            return _raise(source, name, f"expected a string, got {value!r}")
        return value
    raise TypeError(f"unsupported annotation {tp!r}")  # pragma: no cover - a programming error


def _raise(source: str, name: str, message: str) -> Any:
    raise _fail(source, name, message, explain=True)


def _check_ranges(source: str, values: dict[str, Any]) -> None:
    for name, v in values.items():
        if v is None or isinstance(v, (bool, str, tuple)):
            continue
        if name in _POSITIVE and not v > 0:
            raise _fail(source, name, f"{v} is not allowed; must be > 0", True)
        if name in _AT_LEAST_ONE and v < 1:
            raise _fail(source, name, f"{v} is not allowed; must be >= 1", True)
        if name in _UNIT_CLOSED and not 0.0 <= v <= 1.0:
            raise _fail(source, name, f"{v} is not allowed; must be in [0, 1]", True)
        if name in _UNIT_HALF_OPEN and not 0.0 < v <= 1.0:
            raise _fail(source, name, f"{v} is not allowed; must be in (0, 1]", True)
        if name in ("eval_episodes", "entropy_coef") and v < 0:
            raise _fail(source, name, f"{v} is not allowed; must be >= 0", True)
    seeds = values.get("seeds", ())
    if len(seeds) == 0:
        raise _fail(source, "seeds", "empty; give at least one seed, e.g. [0, 1, 2]")
    if len(set(seeds)) != len(seeds):
        raise _fail(source, "seeds", f"{list(seeds)} has duplicates; each seed once")
    if any(s < 0 for s in seeds):
        raise _fail(source, "seeds", f"{list(seeds)} has a negative seed; seeds are >= 0")
    if "batch_size" in values and values["batch_size"] > values["buffer_size"]:
        raise _fail(
            source, "batch_size",
            f"{values['batch_size']} exceeds buffer_size {values['buffer_size']}; must be <= it",
        )
    if "epsilon_min" in values and values["epsilon_min"] > values["epsilon"]:
        raise _fail(
            source, "epsilon_min",
            f"{values['epsilon_min']} exceeds epsilon {values['epsilon']}; must be <= it",
        )


def make_config(raw: dict[str, Any], source: str = "<config>") -> Config:
    """Build and validate a config from a flat mapping (a parsed params file)."""
    if not isinstance(raw, dict):
        raise ConfigError(f"{source}: expected a mapping of field: value, got {type(raw).__name__}")
    algorithm = raw.get("algorithm")
    if "algorithm" not in raw:
        allowed = ", ".join(algorithms.names())
        raise _fail(source, "algorithm", f"missing; name the algorithm: {allowed}")
    if algorithm not in algorithms.names():
        allowed = ", ".join(repr(k) for k in algorithms.names())
        raise _fail(source, "algorithm", f"{algorithm!r} is not allowed; use one of {allowed}")
    cls = algorithms.resolve(algorithms.get(algorithm).config)
    hints = typing.get_type_hints(cls)
    names = [f.name for f in dataclasses.fields(cls)]
    for key in raw:
        if key not in hints:
            close = difflib.get_close_matches(str(key), names, n=1, cutoff=0.5)
            hint = f"; did you mean '{close[0]}'?" if close else ""
            raise _fail(source, str(key), f"unknown field for algorithm '{algorithm}'{hint}")
    if "env" not in raw:
        raise _fail(source, "env", "missing; name a gymnasium env such as CartPole-v1")
    values: dict[str, Any] = {}
    for f in dataclasses.fields(cls):
        if f.name in raw:
            values[f.name] = _coerce(source, f.name, raw[f.name], hints[f.name])
        elif f.default is not dataclasses.MISSING:
            values[f.name] = f.default
    problem = check_env_id(values["env"])
    if problem:
        raise _fail(source, "env", problem)
    limit = time_limit(values["env"])
    if values["max_steps"] is None:
        if limit is None:
            raise _fail(source, "max_steps", f"missing: {values['env']} has no registered time "
                                             "limit; set max_steps (steps per episode)")
        values["max_steps"] = limit
    elif limit is not None and values["max_steps"] > limit:
        raise _fail(source, "max_steps", f"{values['max_steps']} exceeds {values['env']}'s "
                                         f"registered time limit {limit}; use at most {limit}")
    _check_ranges(source, values)
    if values["optimal_return"] is None:
        try:
            values["optimal_return"] = optimal_return(values["env"])
        except KeyError:
            raise _fail(
                source, "optimal_return",
                f"missing: no known optimal return for {values['env']!r}; set optimal_return "
                "(the best episodic return) in the params file",
            ) from None
    return cls(**values)


class _DuplicateKey(yaml.YAMLError):
    """A mapping names one key twice (YAML would silently keep the last)."""

    def __init__(self, key: str, lines: tuple[int, int]) -> None:
        super().__init__(f"duplicate key {key!r}")
        self.key, self.lines = key, lines


class _UniqueKeyLoader(yaml.SafeLoader):
    """yaml's SafeLoader that refuses a key given twice in one mapping."""

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict[Any, Any]:
        seen: dict[Any, int] = {}
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=deep)
            line = key_node.start_mark.line + 1
            if key in seen:
                raise _DuplicateKey(str(key), (seen[key], line))
            seen[key] = line
        return super().construct_mapping(node, deep=deep)


def load_config(path: str | Path, **overrides: Any) -> Config:
    """Read a params YAML file, apply ``overrides`` (same field names) and validate.

    ``overrides`` whose value is None are ignored, so CLI flags can be passed straight in.
    """
    path = Path(path)
    source = str(path)
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise ConfigError(f"{source}: no such params file") from None
    except OSError as err:
        raise ConfigError(f"{source}: cannot read: {err.strerror}") from None
    try:
        raw = yaml.load(text, Loader=_UniqueKeyLoader)  # noqa: S506 - a SafeLoader
    except _DuplicateKey as err:
        raise ConfigError(f"{source}: field {err.key!r} is given twice (lines {err.lines[0]} "
                          f"and {err.lines[1]}); keep one") from None
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(err, "problem", None) or "invalid YAML"
        raise ConfigError(f"{source}: malformed YAML{where}: {problem}") from None
    if raw is None:
        raw = {}
    if not isinstance(raw, dict):
        raise ConfigError(f"{source}: expected a mapping of field: value, got {type(raw).__name__}")
    merged = dict(raw)
    merged.update({k: v for k, v in overrides.items() if v is not None})
    return make_config(merged, source)


@functools.cache
def field_help(cls: type) -> dict[str, str]:
    """{field: its docstring, on one line} of a config class (and the classes it extends)."""
    out: dict[str, str] = {}
    for klass in reversed(cls.__mro__):
        if not dataclasses.is_dataclass(klass):
            continue
        body = ast.parse(textwrap.dedent(inspect.getsource(klass))).body[0].body  # type: ignore[attr-defined]
        for stmt, nxt in zip(body, body[1:]):
            if (isinstance(stmt, ast.AnnAssign) and isinstance(stmt.target, ast.Name) and
                    isinstance(nxt, ast.Expr) and isinstance(nxt.value, ast.Constant)):
                out[stmt.target.id] = " ".join(str(nxt.value.value).split())
    return out


def config_to_dict(cfg: Config) -> dict[str, Any]:
    """The config as plain JSON-able data (tuples become lists)."""
    out = dataclasses.asdict(cfg)
    out["seeds"] = list(cfg.seeds)
    return out


_NON_TRAINING = {"seeds", "published_regret", "table", "row", "figure", "label", "device",
                 "results_from"}


def config_hash(cfg: Config) -> str:
    """A short hash of every field that changes what one seed computes (not the seed list)."""
    data = {k: v for k, v in config_to_dict(cfg).items() if k not in _NON_TRAINING}
    return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()[:16]


def with_overrides(cfg: Config, **changes: Any) -> Config:
    """A validated copy of ``cfg`` with some fields changed."""
    raw = config_to_dict(cfg)
    raw.update({k: v for k, v in changes.items() if v is not None})
    return make_config(raw, f"<{cfg.algorithm} config>")

