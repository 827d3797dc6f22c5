"""rlstudy: Dueling DQN and REINFORCE on classic control, every seed of a run trained at once.

The public names load lazily (PEP 562), so ``import rlstudy.report`` or ``rlstudy --help``
imports no torch and no gymnasium until a name that needs them is used.
"""

from __future__ import annotations

import importlib
import sys
import types
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from rlstudy.config import ConfigError, DQNConfig, ReinforceConfig, load_config
    from rlstudy.explore import Results, load_results
    from rlstudy.metrics import regret, regret_per_episode
    from rlstudy.results import RunResult
    from rlstudy.train import train

#: public name -> the module that defines it
_PUBLIC = {"ConfigError": "rlstudy.config", "DQNConfig": "rlstudy.config",
           "ReinforceConfig": "rlstudy.config", "load_config": "rlstudy.config",
           "regret": "rlstudy.metrics", "regret_per_episode": "rlstudy.metrics",
           "RunResult": "rlstudy.results", "train": "rlstudy.train",
           "load_results": "rlstudy.explore", "Results": "rlstudy.explore"}

__all__ = sorted(_PUBLIC)
__version__ = "0.1.0"


def __getattr__(name: str) -> Any:
    """Import a public name's module on first use."""
    if name in _PUBLIC:
        value = getattr(importlib.import_module(_PUBLIC[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'rlstudy' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted([*globals(), *_PUBLIC])


class _Package(types.ModuleType):
    """The package's module type: ``rlstudy.train`` stays the function although a submodule
    has that name (the import system sets ``rlstudy.train`` to the submodule once it has
    loaded it; ``importlib.import_module("rlstudy.train")`` gives the module)."""

    @property
    def train(self) -> Any:
        """:func:`rlstudy.train.train`."""
        return getattr(importlib.import_module("rlstudy.train"), "train")

    @train.setter
    def train(self, value: Any) -> None:
        pass  # the submodule, set by the import system: the function stays the public name


sys.modules[__name__].__class__ = _Package
