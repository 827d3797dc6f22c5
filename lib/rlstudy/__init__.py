"""rlstudy: Dueling DQN and REINFORCE on classic control, every seed of a run trained at once."""

from rlstudy.config import ConfigError, DQNConfig, ReinforceConfig, load_config
from rlstudy.metrics import regret, regret_per_episode
from rlstudy.results import RunResult
from rlstudy.train import train

__all__ = ["ConfigError", "DQNConfig", "ReinforceConfig", "RunResult", "load_config",
           "regret", "regret_per_episode", "train"]
__version__ = "0.1.0"
