"""rlstudy: Dueling DQN and REINFORCE on classic control, every seed of a run trained at once.

The public names load lazily (PEP 562), so ``import rlstudy.report`` or ``rlstudy --help``
imports no torch and no gymnasium until a name that needs them is used.
"""

from __future__ import annotations

import importlib
import sys
import types
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # the public names for type checkers (``X as X``: re-exported)
    from rlstudy.config import ConfigError as ConfigError
    from rlstudy.config import DQNConfig as DQNConfig
    from rlstudy.config import ReinforceConfig as ReinforceConfig
    from rlstudy.config import load_config as load_config
    from rlstudy.explore import Results as Results
    from rlstudy.explore import load_results as load_results
    from rlstudy.metrics import regret as regret
    from rlstudy.metrics import regret_per_episode as regret_per_episode
    from rlstudy.results import RunResult as RunResult
    from rlstudy.train import train as train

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
        return importlib.import_module("rlstudy.train").train

    @train.setter
    def train(self, value: Any) -> None:
        pass  # the submodule, set by the import system: the function stays the public name


sys.modules[__name__].__class__ = _Package
