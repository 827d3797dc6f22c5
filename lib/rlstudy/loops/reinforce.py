"""The Monte-Carlo REINFORCE training loop: every seed of a config at once, in rounds.

Seed k's computation depends on (config, seed k) only: its env, its action stream and its
slice of the stacked policy (and critic).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch

from rlstudy.agents.reinforce import ReinforceAgent
from rlstudy.buffers import EpisodeBuffer
from rlstudy.config import ReinforceConfig
from rlstudy.envs import make_envs
from rlstudy.exploration import UniformStream
from rlstudy.loops import ACTION_STREAM, EpisodeProgress, Trained

__all__ = ["train"]


def train(cfg: ReinforceConfig, device: torch.device, progress: Any = False) -> Trained:
    """Train every seed of ``cfg`` in rounds: each round every seed plays one episode with the
    policy fixed, then one stacked update. Records carry ``entropy``: the mean entropy (nats)
    of the policy that played the episode, over the episode's states."""
    seeds = list(cfg.seeds)
    n = len(seeds)
    # load_config fills max_steps with the env's time limit
    envs = make_envs(cfg.env, seeds, cfg.max_steps, cfg.reset_seed_every_episode)  # type: ignore[arg-type]
    obs_dim, n_actions = envs[0].obs_dim, envs[0].n_actions
    agent = ReinforceAgent(cfg, obs_dim, n_actions, device)
    # load_config fills max_steps with the env's time limit
    buf = EpisodeBuffer(n, cfg.max_steps, obs_dim)  # type: ignore[arg-type]
    act_u = UniformStream(seeds, ACTION_STREAM)
    records: list[Any] = []
    steps = 0
    bar = EpisodeProgress(progress, cfg.episodes, n, cfg.algorithm, cfg.env)
    try:
        for episode in range(cfg.episodes):
            ended = np.zeros(n, bool)  # terminated by the env (not the time limit)
            for k, env in enumerate(envs):
                buf.start(k, env.reset())
            actor = agent.actor()  # the policy is fixed within an episode
            alive = np.arange(n)
            t = 0
            while alive.size:
                actions = actor.sample(buf.obs[alive, t], alive, act_u.take(alive, 1)[:, 0])
                still = []
                # k: an int above, a numpy integer here
                for j, k in enumerate(alive):  # type: ignore[assignment]
                    o, r, te, tr = envs[k].step(actions[j])
                    buf.add(k, int(actions[j]), r, o, te or (tr and cfg.time_limit_as_termination))
                    ended[k] = te
                    if not (te or tr):
                        still.append(k)
                steps += alive.size
                alive = np.asarray(still, np.int64)
                t += 1
            entropy = agent.update(buf)["entropy"]
            for k in range(n):
                L = int(buf.length[k])
                records.append((seeds[k], episode, float(buf.reward[k, :L].sum()), L,
                                bool(ended[k]), float(entropy[k])))
            bar.done([episode + 1])
    finally:
        bar.close()
        for env in envs:
            env.close()
    final = {seeds[k]: agent.policy_network(k) for k in range(n)}
    return Trained(records, steps, final, extra_columns=("entropy",))
