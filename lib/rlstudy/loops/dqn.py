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
from rlstudy.envs import SeededEnv, make_envs
from rlstudy.exploration import UniformStream, actions_from_uniforms, epsilon_schedule
from rlstudy.loops import ACTION_STREAM, REPLAY_STREAM, EpisodeProgress, Trained

__all__ = ["train"]


class _Transitions:
    """One lock-step env step of the active seeds: next_obs[S, obs_dim], reward[S],
    terminated[S] (what the TD target sees: the env's termination, or the step cap too
    with time_limit_as_termination), ended[S] (terminated by the env) and done[S]."""

    def __init__(self, envs: list[SeededEnv], active: list[int], actions: np.ndarray,
                 obs_dim: int, time_limit_as_termination: bool) -> None:
        n = len(active)
        self.next_obs = np.empty((n, obs_dim), np.float32)
        self.reward = np.empty(n, np.float32)
        self.ended = np.empty(n, bool)
        self.done = np.zeros(n, bool)
        for j, i in enumerate(active):
            o, r, te, tr = envs[i].step(actions[j])
            self.next_obs[j], self.reward[j], self.ended[j], self.done[j] = o, r, te, te or tr
        self.terminated = (self.done if time_limit_as_termination else self.ended
                           ).astype(np.float32)


class _LockStep:
    """The per-seed state of a lock-step run: envs, the agent's stack, the replay buffer, the
    random streams and each seed's episode counters. ``active`` maps a stack position to an
    index into ``seeds``; the other arrays are indexed by seed index."""

    def __init__(self, cfg: DQNConfig, device: torch.device) -> None:
        self.cfg = cfg
        self.seeds = list(cfg.seeds)
        # load_config fills max_steps with the env's time limit
        self.envs = make_envs(cfg.env, self.seeds, cfg.max_steps,  # type: ignore[arg-type]
                              cfg.reset_seed_every_episode)
        self.obs_dim, n_actions = self.envs[0].obs_dim, self.envs[0].n_actions
        self.agent = DQNAgent(cfg, self.obs_dim, n_actions, device)
        self.buffer = ReplayBuffer(len(self.seeds), cfg.buffer_size, self.obs_dim)
        self.act_u = UniformStream(self.seeds, ACTION_STREAM)
        self.replay_u = UniformStream(self.seeds, REPLAY_STREAM)
        self.eps = epsilon_schedule(cfg.epsilon, cfg.epsilon_min, cfg.epsilon_decay,
                                    cfg.episodes)
        self.active = list(range(len(self.seeds)))
        self.obs = np.stack([env.reset() for env in self.envs])  # [S, obs_dim], stack order
        self.episode = np.zeros(len(self.seeds), np.int64)
        self.ep_return = np.zeros(len(self.seeds), np.float64)
        self.ep_len = np.zeros(len(self.seeds), np.int64)
        self.records: list[Any] = []
        self.final: dict[int, Any] = {}

    def step(self) -> _Transitions:
        """Every active seed acts once, stores the transition and (once its buffer holds
        more than batch_size transitions) takes one gradient step."""
        cfg, a_idx = self.cfg, np.asarray(self.active)
        q = self.agent.q_values(self.obs)
        param = np.full(len(a_idx), cfg.temperature) if cfg.policy == "softmax" else \
            self.eps[self.episode[a_idx]]
        actions = actions_from_uniforms(q, cfg.policy, param, self.act_u.take(a_idx, 2))
        t = _Transitions(self.envs, self.active, actions, self.obs_dim,
                         cfg.time_limit_as_termination)
        self.buffer.add(self.obs, actions, t.reward, t.next_obs, t.terminated)
        if len(self.buffer) > cfg.batch_size:
            u = self.replay_u.take(a_idx, cfg.batch_size)
            batch = self.buffer.gather(self.buffer.indices_from_uniforms(u))
            self.agent.update(*batch, episode=self.episode[a_idx])
        self.ep_return[a_idx] += t.reward
        self.ep_len[a_idx] += 1
        self.obs = t.next_obs
        return t

    def end_episodes(self, t: _Transitions) -> list[int]:
        """Record the episodes that step ``t`` ended and reset those envs; return the stack
        positions of the seeds that have played all their episodes (their networks kept)."""
        finished: list[int] = []
        for j in np.nonzero(t.done)[0].tolist():
            i = self.active[j]
            self.records.append((self.seeds[i], int(self.episode[i]), float(self.ep_return[i]),
                                 int(self.ep_len[i]), bool(t.ended[j])))
            self.episode[i] += 1
            self.ep_return[i] = 0.0
            self.ep_len[i] = 0
            if self.episode[i] == self.cfg.episodes:
                finished.append(j)
                self.final[self.seeds[i]] = self.agent.network(j)
            else:
                self.obs[j] = self.envs[i].reset()
        return finished

    def drop(self, finished: list[int]) -> None:
        """Take the seeds at stack positions ``finished`` out of the stack."""
        keep = np.array([j for j in range(len(self.active)) if j not in finished], np.int64)
        self.active = [self.active[j] for j in keep]
        if self.active:
            self.obs = self.obs[keep]
            self.buffer.select(keep)
            self.agent.select(keep)


def train(cfg: DQNConfig, device: torch.device, progress: Any = False) -> Trained:
    """Train every seed of ``cfg`` in lock-step: each global step, every unfinished seed takes
    one env step and (once its buffer holds more than batch_size transitions) one gradient
    step; a seed that has played all its episodes leaves the stack."""
    run = _LockStep(cfg, device)
    steps = 0
    bar = EpisodeProgress(progress, cfg.episodes, len(run.seeds), cfg.algorithm, cfg.env)
    try:
        while run.active:
            steps += len(run.active)
            t = run.step()
            finished = run.end_episodes(t)
            if t.done.any():
                bar.done(run.episode)
            if finished:
                run.drop(finished)
    finally:
        bar.close()
        for env in run.envs:
            env.close()
    return Trained(run.records, steps, run.final)
