"""The reader's yardstick: a uniform random policy, every seed at once, learning nothing.

How often does acting at random reach Acrobot-v1's goal within its 500 steps? Each seed
plays its episodes on its own env with its own action stream (uniforms of the named
ACTION_STREAM), so seed k's episodes depend on (config, seed k) only.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from rlstudy.config import UniformConfig
from rlstudy.envs import make_envs
from rlstudy.exploration import UniformStream
from rlstudy.loops import ACTION_STREAM, EpisodeProgress, Trained

__all__ = ["train"]


def train(cfg: UniformConfig, device: Any = None, progress: Any = False) -> Trained:
    """Play every seed's episodes with actions drawn uniformly; no network, nothing learnt."""
    seeds = list(cfg.seeds)
    # load_config fills max_steps with the env's time limit
    envs = make_envs(cfg.env, seeds, cfg.max_steps, cfg.reset_seed_every_episode)  # type: ignore[arg-type]
    n_actions = envs[0].n_actions
    act_u = UniformStream(seeds, ACTION_STREAM)
    records: list[Any] = []
    steps = 0
    bar = EpisodeProgress(progress, cfg.episodes, len(seeds), cfg.algorithm, cfg.env)
    try:
        for episode in range(cfg.episodes):
            for k, env in enumerate(envs):
                env.reset()
                total, length, done, ended = 0.0, 0, False, False
                while not done:
                    u = act_u.take(np.array([k]), 1)[0, 0]
                    _, r, ended, cut = env.step(min(int(u * n_actions), n_actions - 1))
                    total, length, done = total + r, length + 1, ended or cut
                records.append((seeds[k], episode, total, length, bool(ended)))
                steps += length
            bar.done([episode + 1])
    finally:
        bar.close()
        for env in envs:
            env.close()
    return Trained(records, steps, {})
