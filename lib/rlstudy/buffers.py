"""Per-seed storage: a preallocated replay buffer and an episode buffer, each stacked over seeds."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

__all__ = ["ReplayBuffer", "EpisodeBuffer", "discounted_returns"]


class ReplayBuffer:
    """S ring buffers of ``capacity`` transitions each, written in lock-step.

    Arrays: obs/next_obs[S, capacity, obs_dim] float32, action[S, capacity] int64,
    reward/terminated[S, capacity] float32. Every seed adds one transition per call, so all
    seeds hold the same number of transitions. obs, next_obs, reward and terminated are
    views of one record array [S, capacity, 2 * obs_dim + 2], so a sampled transition is
    one memory read rather than four (sampling is random access into megabytes).
    """

    def __init__(self, n_seeds: int, capacity: int, obs_dim: int) -> None:
        self.capacity = capacity
        self.obs_dim = obs_dim
        self._set(np.zeros((n_seeds, capacity, 2 * obs_dim + 2), np.float32),
                  np.zeros((n_seeds, capacity), np.int64))
        self.pos = 0  # next slot to write
        self.size = 0  # filled slots

    def _set(self, records: np.ndarray, action: np.ndarray) -> None:
        d = self.obs_dim
        self.records, self.action = records, action
        self.obs, self.next_obs = records[..., :d], records[..., d:2 * d]
        self.reward, self.terminated = records[..., 2 * d], records[..., 2 * d + 1]

    def __len__(self) -> int:
        return self.size

    def add(self, obs: np.ndarray, action: np.ndarray, reward: np.ndarray,
            next_obs: np.ndarray, terminated: np.ndarray) -> None:
        """One transition per seed: obs/next_obs[S, obs_dim], action/reward/terminated[S]."""
        i = self.pos
        self.obs[:, i] = obs
        self.action[:, i] = action
        self.reward[:, i] = reward
        self.next_obs[:, i] = next_obs
        self.terminated[:, i] = terminated
        self.pos = (i + 1) % self.capacity
        self.size = min(self.size + 1, self.capacity)

    def sample_indices(self, rngs: Sequence[np.random.Generator], batch_size: int) -> np.ndarray:
        """Uniform slot indices among the filled ones, one row per seed: [S, batch_size]."""
        return np.stack([rng.integers(0, self.size, batch_size) for rng in rngs])

    def sample(self, rngs: Sequence[np.random.Generator], batch_size: int
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(obs[S,B,d], action[S,B], reward[S,B], next_obs[S,B,d], terminated[S,B])."""
        return self.gather(self.sample_indices(rngs, batch_size))

    def indices_from_uniforms(self, u: np.ndarray) -> np.ndarray:
        """Map uniforms u[S, B] in [0, 1) to filled-slot indices [S, B]."""
        return np.minimum((u * self.size).astype(np.int64), self.size - 1)

    def gather(self, idx: np.ndarray
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The transitions at slot indices idx[S, B], seed by seed (contiguous arrays)."""
        rows = np.arange(idx.shape[0])[:, None]
        rec = self.records[rows, idx]  # [S, B, 2 * obs_dim + 2]
        d = self.obs_dim
        return (np.ascontiguousarray(rec[..., :d]), self.action[rows, idx],
                np.ascontiguousarray(rec[..., 2 * d]), np.ascontiguousarray(rec[..., d:2 * d]),
                np.ascontiguousarray(rec[..., 2 * d + 1]))

    def select(self, index: np.ndarray) -> None:
        """Keep only the seeds at ``index`` (in that order)."""
        self._set(self.records[index], self.action[index])


class EpisodeBuffer:
    """One episode per seed, padded to ``max_steps``: what REINFORCE updates on.

    obs[S, max_steps + 1, obs_dim] (slot t+1 holds the observation after step t),
    action[S, max_steps], reward[S, max_steps], length[S], terminated[S] (the episode ended
    by termination, not by the step cap).
    """

    def __init__(self, n_seeds: int, max_steps: int, obs_dim: int) -> None:
        self.obs = np.zeros((n_seeds, max_steps + 1, obs_dim), np.float32)
        self.action = np.zeros((n_seeds, max_steps), np.int64)
        self.reward = np.zeros((n_seeds, max_steps), np.float32)
        self.length = np.zeros(n_seeds, np.int64)
        self.terminated = np.zeros(n_seeds, bool)

    def start(self, k: int, obs: np.ndarray) -> None:
        """Begin seed k's episode at ``obs[obs_dim]``."""
        self.obs[k] = 0.0
        self.action[k] = 0
        self.reward[k] = 0.0
        self.obs[k, 0] = obs
        self.length[k] = 0
        self.terminated[k] = False

    def add(self, k: int, action: int, reward: float, next_obs: np.ndarray,
            terminated: bool) -> None:
        """Append one step to seed k's episode: action, reward, next_obs[obs_dim], terminated."""
        t = self.length[k]
        self.action[k, t] = action
        self.reward[k, t] = reward
        self.obs[k, t + 1] = next_obs
        self.length[k] = t + 1
        self.terminated[k] = terminated

    def mask(self) -> np.ndarray:
        """mask[S, max_steps]: 1.0 where step t is part of seed k's episode."""
        steps = np.arange(self.action.shape[1])
        return (steps[None, :] < self.length[:, None]).astype(np.float32)


def discounted_returns(reward: np.ndarray, length: np.ndarray, gamma: float) -> np.ndarray:
    """G_t = sum_{j>=t} gamma^(j-t) r_j within each episode: reward[S, T], length[S] -> [S, T]."""
    out = np.zeros_like(reward, dtype=np.float64)
    running = np.zeros(reward.shape[0], np.float64)
    for t in range(reward.shape[1] - 1, -1, -1):
        running = np.where(t < length, reward[:, t] + gamma * running, 0.0)
        out[:, t] = running
    return out.astype(np.float32)

