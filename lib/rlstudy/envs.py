"""Gymnasium environments, one per seed, seeded once at the first reset."""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from rlstudy.envfacts import OPTIMAL_RETURN, SOLVED_THRESHOLD, optimal_return, solved_threshold

__all__ = ["OPTIMAL_RETURN", "SOLVED_THRESHOLD", "optimal_return", "solved_threshold",
           "check_env_id", "time_limit", "SeededEnv", "make_envs"]



def time_limit(env_id: str) -> int | None:
    """The registered ``max_episode_steps`` of a gymnasium env (None if it has none)."""
    steps = gym.spec(env_id).max_episode_steps
    return int(steps) if steps is not None else None


def _other_versions(env_id: str) -> list[str]:
    name = env_id.rsplit("-v", 1)[0]
    return sorted(k for k in gym.registry if k.rsplit("-v", 1)[0] == name)


def check_env_id(env_id: str) -> str | None:
    """None if ``env_id`` is a registered env with discrete actions and a box observation,
    else what is wrong (one line, with what to do)."""
    if env_id not in gym.registry:
        versions = _other_versions(env_id)
        if versions:
            return (f"{env_id!r} is not registered in gymnasium {gym.__version__}; it has "
                    f"{', '.join(versions)}")
        known = ", ".join(OPTIMAL_RETURN)
        return f"{env_id!r} is not a registered gymnasium env; the study uses {known}"
    try:
        env = gym.make(env_id, disable_env_checker=True)
    except gym.error.DependencyNotInstalled as err:
        first = (str(err).strip().splitlines() or [""])[0]
        return f"{env_id!r} needs an optional dependency that is not installed: {first}"
    try:
        if not isinstance(env.action_space, gym.spaces.Discrete):
            return (f"{env_id!r} has {type(env.action_space).__name__} actions; "
                    "only Discrete is allowed")
        space = env.observation_space
        if not isinstance(space, gym.spaces.Box) or len(space.shape) != 1:
            return f"{env_id!r} has a non-vector observation space; a 1-D Box is required"
    finally:
        env.close()
    return None  # an env without a known optimal return must name one (checked by the config)


class SeededEnv:
    """One env for one seed: seeded at its first reset only (unless ``reseed_every_episode``).

    ``reset() -> obs[obs_dim]``; ``step(a) -> (obs, reward, terminated, truncated)``, where
    truncated means the ``max_steps`` cap was hit and the episode did not terminate.
    """

    def __init__(self, env_id: str, seed: int, max_steps: int,
                 reseed_every_episode: bool = False) -> None:
        self._env = gym.make(env_id, disable_env_checker=True).unwrapped
        self.seed = seed
        self.max_steps = max_steps
        self.reseed_every_episode = reseed_every_episode
        self._first = True
        self._t = 0
        # gymnasium types shape as optional; make_env allows only Box observations
        self.obs_dim = int(self._env.observation_space.shape[0])  # type: ignore[index]
        # make_env allows only Discrete actions, which have n
        self.n_actions = int(self._env.action_space.n)  # type: ignore[attr-defined]

    def reset(self) -> np.ndarray:
        if self._first or self.reseed_every_episode:
            obs, _ = self._env.reset(seed=self.seed)
            if self._first:
                self._env.action_space.seed(self.seed)
            self._first = False
        else:
            obs, _ = self._env.reset()
        self._t = 0
        return np.asarray(obs, dtype=np.float32)

    def step(self, action: int) -> tuple[np.ndarray, float, bool, bool]:
        obs, reward, terminated, _, _ = self._env.step(int(action))
        self._t += 1
        truncated = (not terminated) and self._t >= self.max_steps
        return np.asarray(obs, dtype=np.float32), float(reward), bool(terminated), truncated

    def close(self) -> None:
        self._env.close()


def make_envs(env_id: str, seeds: tuple[int, ...] | list[int], max_steps: int,
              reseed_every_episode: bool = False) -> list[SeededEnv]:
    """One :class:`SeededEnv` per seed."""
    return [SeededEnv(env_id, s, max_steps, reseed_every_episode) for s in seeds]
