"""The algorithm registry: one :class:`Algorithm` entry per algorithm; nothing else asks
"is it DQN?".

An entry names, by import path, its config class and its training loop, plus the words
and rules the rest of the project needs (label, notebook, evaluation rule, the field that
tells the original's two variants apart). Entries hold strings, never classes, so that
reading the registry imports no torch and no gymnasium: the report side asks it for
labels, the sweep for notebooks, ``train()`` for the loop, the cache key for the modules
that the loop's imports reach (:func:`rlstudy.sweep.hashing.algorithm_modules`).

Adding an algorithm ``foo``:

1. its config class (a frozen dataclass extending :class:`rlstudy.config.CommonConfig`,
   with ``algorithm: Literal["foo"] = "foo"`` and one docstring per field),
2. its agent under ``rlstudy/agents/foo.py`` and its loop ``train(cfg, device, progress)
   -> rlstudy.loops.Trained`` in ``rlstudy/loops/foo.py`` (seed k's numbers from
   (config, seed k) only),
3. ``notebooks/foo.ipynb`` (a copy of ``reinforce.ipynb`` with ``algorithm="foo"``) and
   params files under ``params/foo/<env>/``,
4. one :func:`register` call (below, or in the code that adds it, as the tests do).

The cache key, the config loader, ``train()``, the sweep and the report's labels pick it
up from the entry; the contract tests in ``tests/test_train.py`` run over every entry.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass, field
from typing import Any, Literal

__all__ = ["Algorithm", "register", "unregister", "get", "names", "entries", "resolve",
           "notebook_fields", "label"]


@dataclass(frozen=True)
class Algorithm:
    """One algorithm of the study: what runs it and how the report names it."""

    name: str
    """The params files' ``algorithm:`` value; also ``params/<name>/`` and the notebook's stem."""
    label: str
    """How the report names it ("Dueling DQN")."""
    config: str
    """The config class, as ``module:ClassName``."""
    loop: str
    """The training loop ``(cfg, device, progress) -> Trained``, as ``module:function``; the
    run's cache key covers the code of every rlstudy module this module's imports reach."""
    evaluation: Literal["greedy", "mode", "none"]
    """How a trained agent acts when evaluated: greedy in Q, or the policy's most likely
    action (a config field ``eval_sample: true`` samples instead, where the config has it);
    none: nothing is trained, nothing is evaluated."""
    variant_field: str | None
    """The config field that tells the original's two variants apart (aggregation, baseline);
    None for an algorithm the original did not study."""
    variant_labels: tuple[tuple[Any, str], ...] = field(default=())
    """(value of variant_field, the original's name for it), in the original's order."""
    notebook_fields: tuple[str, ...] = ()
    """Config fields its notebook's parameters cell declares (default None: the params
    file's value), so that papermill knows them when a variant or a profile injects them;
    they are not the notebook's own parameters and do not enter its digest."""

    @property
    def notebook(self) -> str:
        """The notebook that runs it, relative to ``notebooks/``."""
        return f"{self.name}.ipynb"

    @property
    def loop_module(self) -> str:
        """The module that holds the training loop (the root of its cache key)."""
        return self.loop.split(":", 1)[0]

    def variant_label(self, value: Any) -> str:
        """The original's name for a value of :attr:`variant_field` (``str(value)`` if none)."""
        return dict(self.variant_labels).get(value, str(value))


_REGISTRY: dict[str, Algorithm] = {}


def register(entry: Algorithm) -> Algorithm:
    """Add ``entry`` (replacing one of the same name) and return it."""
    _REGISTRY[entry.name] = entry
    return entry


def unregister(name: str) -> None:
    """Remove an entry (tests that register a toy algorithm clean up with this)."""
    _REGISTRY.pop(name, None)


def get(name: str) -> Algorithm:
    """The entry called ``name``; KeyError naming the known ones if there is none."""
    try:
        return _REGISTRY[name]
    except KeyError:
        known = ", ".join(repr(n) for n in _REGISTRY)
        raise KeyError(f"unknown algorithm {name!r}; known: {known}") from None


def names() -> tuple[str, ...]:
    """Every registered algorithm's name, in registration order."""
    return tuple(_REGISTRY)


def entries() -> tuple[Algorithm, ...]:
    """Every registered entry, in registration order."""
    return tuple(_REGISTRY.values())


def resolve(path: str) -> Any:
    """The object at ``module:attribute`` (imports the module)."""
    module, _, attr = path.partition(":")
    return getattr(importlib.import_module(module), attr)


def notebook_fields() -> frozenset[str]:
    """Every config field some algorithm's notebook declares (:attr:`Algorithm.notebook_fields`)."""
    return frozenset(f for entry in _REGISTRY.values() for f in entry.notebook_fields)


def label(name: str) -> str:
    """The report's name of algorithm ``name`` (the name itself if it is not registered)."""
    return _REGISTRY[name].label if name in _REGISTRY else name


register(Algorithm(
    name="dqn", label="Dueling DQN", config="rlstudy.config:DQNConfig",
    loop="rlstudy.loops.dqn:train", evaluation="greedy", variant_field="aggregation",
    variant_labels=(("mean", "type 1 (mean)"), ("max", "type 2 (max)")),
    notebook_fields=("aggregation_scope", "target_sync", "time_limit_as_termination",
                     "reset_seed_every_episode", "eval_episodes")))
register(Algorithm(
    name="reinforce", label="REINFORCE", config="rlstudy.config:ReinforceConfig",
    loop="rlstudy.loops.reinforce:train", evaluation="mode", variant_field="baseline",
    variant_labels=((False, "without baseline"), (True, "with baseline")),
    notebook_fields=("time_limit_as_termination", "reset_seed_every_episode", "critic_trained",
                     "baseline_scale", "eval_episodes")))
register(Algorithm(
    name="uniform", label="uniform random policy", config="rlstudy.config:UniformConfig",
    loop="rlstudy.loops.uniform:train", evaluation="none", variant_field=None))
