"""What the study knows of its environments without loading gymnasium: best returns, the
returns at which gymnasium counts them solved, and their registered time limits.

The report side reads these (it imports no gymnasium); :mod:`rlstudy.envs` re-exports them
and ``tests/test_envs.py`` holds :data:`TIME_LIMIT` against gymnasium's registry.
"""

from __future__ import annotations

from typing import Any

__all__ = ["OPTIMAL_RETURN", "SOLVED_THRESHOLD", "TIME_LIMIT", "N_ACTIONS", "GOAL_TERMINATES",
           "optimal_return", "solved_threshold", "return_bounds", "successes"]

OPTIMAL_RETURN: dict[str, float] = {"CartPole-v1": 500.0, "Acrobot-v1": 0.0}
SOLVED_THRESHOLD: dict[str, float] = {"CartPole-v1": 475.0, "Acrobot-v1": -100.0}
#: gymnasium's registered max_episode_steps of the study's envs
TIME_LIMIT: dict[str, int] = {"CartPole-v1": 500, "Acrobot-v1": 500}
#: the size of each env's discrete action space
N_ACTIONS: dict[str, int] = {"CartPole-v1": 2, "Acrobot-v1": 3}
#: True where reaching the goal ends the episode (Acrobot-v1: the tip swings up); False where
#: success is lasting to the time limit (CartPole-v1: the pole stays up for 500 steps)
GOAL_TERMINATES: dict[str, bool] = {"CartPole-v1": False, "Acrobot-v1": True}


def optimal_return(env_id: str) -> float:
    """Best achievable episodic return of a known env (CartPole-v1 500, Acrobot-v1 0)."""
    if env_id not in OPTIMAL_RETURN:
        raise KeyError(f"no known optimal return for {env_id}; set optimal_return in the params")
    return OPTIMAL_RETURN[env_id]


def solved_threshold(env_id: str) -> float | None:
    """The last-100-episode mean at which gymnasium counts the env solved, if known."""
    return SOLVED_THRESHOLD.get(env_id)


def return_bounds(env_id: str) -> tuple[float, float] | None:
    """(worst, best) episodic return of a known env with one unit of reward per step
    (CartPole-v1: 0 to 500, Acrobot-v1: -500 to 0); None for an env the study does not know."""
    if env_id not in OPTIMAL_RETURN or env_id not in TIME_LIMIT:
        return None
    best = OPTIMAL_RETURN[env_id]
    return best - float(TIME_LIMIT[env_id]), best


def successes(env_id: str, returns: Any) -> Any:
    """Per episode, whether it reached the goal: ``terminated`` where the goal ends the
    episode (Acrobot-v1), else a return at the best possible (CartPole-v1): a tidy returns
    frame (seed, episode, return, terminated, ...) -> a bool Series beside it."""
    if GOAL_TERMINATES.get(env_id, False):
        return returns["terminated"].astype(bool)
    return returns["return"] >= OPTIMAL_RETURN[env_id]
