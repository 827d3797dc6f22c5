"""The Dueling DQN training loop: every seed of a config at once, as one stack, in lock-step.

Seed k's computation depends on (config, seed k) only: its env, its random streams, its slice
of the stacked networks and of the replay buffer.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch

from rlstudy.agents.dqn import DQNAgent
from rlstudy.buffers import ReplayBuffer
from rlstudy.config import DQNConfig
from rlstudy.envs import make_envs
from rlstudy.exploration import UniformStream, actions_from_uniforms, epsilon_schedule
from rlstudy.loops import ACTION_STREAM, REPLAY_STREAM, EpisodeProgress, Trained

__all__ = ["train"]


def train(cfg: DQNConfig, device: torch.device, progress: Any = False) -> Trained:
    """Train every seed of ``cfg`` in lock-step: each global step, every unfinished seed takes
    one env step and (once its buffer holds more than batch_size transitions) one gradient
    step; a seed that has played all its episodes leaves the stack.

    Longer than 60 lines on purpose, for now: the loop's steps share a dozen per-seed arrays,
    and splitting it changes the code the DQN runs' cache key hashes, which retrains all 46
    of them (about 3 h here); it is split with the speed work, which retrains them anyway."""
    seeds = list(cfg.seeds)
    # load_config fills max_steps with the env's time limit
    envs = make_envs(cfg.env, seeds, cfg.max_steps, cfg.reset_seed_every_episode)  # type: ignore[arg-type]
    obs_dim, n_actions = envs[0].obs_dim, envs[0].n_actions
    agent = DQNAgent(cfg, obs_dim, n_actions, device)
    buffer = ReplayBuffer(len(seeds), cfg.buffer_size, obs_dim)
    act_u = UniformStream(seeds, ACTION_STREAM)
    replay_u = UniformStream(seeds, REPLAY_STREAM)
    eps = epsilon_schedule(cfg.epsilon, cfg.epsilon_min, cfg.epsilon_decay, cfg.episodes)
    active = list(range(len(seeds)))  # stack position -> index into seeds
    obs = np.stack([env.reset() for env in envs])
    episode = np.zeros(len(seeds), np.int64)
    ep_return = np.zeros(len(seeds), np.float64)
    ep_len = np.zeros(len(seeds), np.int64)
    records: list[Any] = []
    final: dict[int, Any] = {}
    steps = 0
    bar = EpisodeProgress(progress, cfg.episodes, len(seeds), cfg.algorithm, cfg.env)
    try:
        while active:
            a_idx = np.asarray(active)
            q = agent.q_values(obs)
            if cfg.policy == "softmax":
                param = np.full(len(active), cfg.temperature)
            else:
                param = eps[episode[a_idx]]
            actions = actions_from_uniforms(q, cfg.policy, param, act_u.take(a_idx, 2))
            next_obs = np.empty_like(obs)
            reward = np.empty(len(active), np.float32)
            term = np.empty(len(active), np.float32)
            done = np.zeros(len(active), bool)
            ended = np.empty(len(active), bool)  # terminated by the env (not the time limit)
            for j, i in enumerate(active):
                o, r, te, tr = envs[i].step(actions[j])
                next_obs[j], reward[j], ended[j], done[j] = o, r, te, te or tr
            term[:] = done if cfg.time_limit_as_termination else ended
            steps += len(active)
            buffer.add(obs, actions, reward, next_obs, term)
            if len(buffer) > cfg.batch_size:
                u = replay_u.take(a_idx, cfg.batch_size)
                batch = buffer.gather(buffer.indices_from_uniforms(u))
                agent.update(*batch, episode=episode[a_idx])
            ep_return[a_idx] += reward
            ep_len[a_idx] += 1
            obs = next_obs
            finished: list[int] = []
            # j: an int above, a numpy integer here
            for j in np.nonzero(done)[0]:  # type: ignore[assignment]
                i = active[j]
                records.append((seeds[i], int(episode[i]), float(ep_return[i]), int(ep_len[i]),
                                bool(ended[j])))
                episode[i] += 1
                ep_return[i] = 0.0
                ep_len[i] = 0
                if episode[i] == cfg.episodes:
                    finished.append(j)
                    final[seeds[i]] = agent.network(j)
                else:
                    obs[j] = envs[i].reset()
            if done.any():
                bar.done(episode)
            if finished:
                keep = np.array([j for j in range(len(active)) if j not in finished], np.int64)
                active = [active[j] for j in keep]
                if active:
                    obs = obs[keep]
                    buffer.select(keep)
                    agent.select(keep)
    finally:
        bar.close()
        for env in envs:
            env.close()
    return Trained(records, steps, final)
