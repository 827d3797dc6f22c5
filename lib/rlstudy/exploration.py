"""Behaviour policies over Q-values, vectorised over seeds, with one Generator per seed."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

__all__ = ["softmax_probs", "epsilon_schedule", "select_actions", "actions_from_uniforms",
           "seed_generators", "UniformStream"]


def seed_generators(seeds: Sequence[int], stream: int) -> list[np.random.Generator]:
    """One numpy Generator per seed for one purpose (``stream``), independent of the others."""
    return [np.random.default_rng([int(s), int(stream)]) for s in seeds]


def softmax_probs(q: np.ndarray, temperature: float | np.ndarray) -> np.ndarray:
    """Boltzmann probabilities: q[S, A], temperature scalar or [S] -> probs[S, A] (float64)."""
    t = np.asarray(temperature, np.float64).reshape(-1, 1) if np.ndim(temperature) else temperature
    z = np.asarray(q, np.float64) / t
    z = z - z.max(axis=-1, keepdims=True)
    e = np.exp(z)
    return e / e.sum(axis=-1, keepdims=True)


def epsilon_schedule(epsilon: float, epsilon_min: float, decay: float, episodes: int) -> np.ndarray:
    """Epsilon in force during each episode: eps_0 = epsilon,
    eps_{i+1} = max(min, decay * eps_i)."""
    out = np.empty(episodes, np.float64)
    eps = epsilon
    for i in range(episodes):
        out[i] = eps
        eps = max(epsilon_min, decay * eps)
    return out


def select_actions(q: np.ndarray, policy: str, param: np.ndarray,
                   rngs: Sequence[np.random.Generator]) -> np.ndarray:
    """One action per seed: q[S, A]; param[S] is the temperature (softmax) or epsilon.

    Each seed draws exactly two uniforms from its own Generator per call, so a seed's
    actions do not depend on which other seeds share the stack.
    """
    return actions_from_uniforms(q, policy, param, np.stack([rng.random(2) for rng in rngs]))


def actions_from_uniforms(q: np.ndarray, policy: str, param: np.ndarray | float,
                          u: np.ndarray) -> np.ndarray:
    """One action per row from two uniforms per row: q[S, A], u[S, 2] -> actions[S].

    softmax: inverse-CDF sample of softmax(q / param) with u[:, 0]; epsilon_greedy: explore
    when u[:, 0] < param, then take action floor(u[:, 1] * A), else argmax (first on ties).
    """
    n_actions = q.shape[-1]
    if policy == "softmax":
        cdf = np.cumsum(softmax_probs(q, param), axis=-1)
        actions = (u[:, :1] >= cdf[:, :-1]).sum(axis=-1)
    elif policy == "epsilon_greedy":
        greedy = np.argmax(q, axis=-1)
        random = np.minimum((u[:, 1] * n_actions).astype(np.int64), n_actions - 1)
        actions = np.where(u[:, 0] < param, random, greedy)
    else:
        raise ValueError(f"unknown policy {policy!r}")
    return actions.astype(np.int64)


class UniformStream:
    """Per-seed streams of uniforms in [0, 1), drawn in blocks, consumed in order.

    Row k reads seed k's Generator exactly as ``rng.random(n)`` calls would, whatever the
    block size and whichever other rows are read, so the numbers a seed sees depend on
    (seed, stream) only. ``take(rows, n) -> u[len(rows), n]``.
    """

    def __init__(self, seeds: Sequence[int], stream: int, block: int = 8192) -> None:
        self.rngs = seed_generators(seeds, stream)
        self.block = block
        self.buf = np.stack([rng.random(block) for rng in self.rngs])  # [S, block]
        self.pos = np.zeros(len(self.rngs), np.int64)

    def take(self, rows: np.ndarray, n: int) -> np.ndarray:
        rows = np.asarray(rows, np.int64)
        need = np.nonzero(self.pos[rows] + n > self.block)[0]
        for r in rows[need]:
            rest = self.buf[r, self.pos[r]:]
            fresh = self.rngs[r].random(self.block - rest.size)
            self.buf[r] = np.concatenate([rest, fresh])
            self.pos[r] = 0
        if n > self.block:
            raise ValueError(f"cannot take {n} uniforms at once from blocks of {self.block}")
        cols = self.pos[rows, None] + np.arange(n)
        out = self.buf[rows[:, None], cols]
        self.pos[rows] += n
        return out
