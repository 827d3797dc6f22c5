"""Training loops: every seed of a config trains at once, as one stack, in lock-step.

DQN: each global step, every unfinished seed takes one env step and (once its buffer
holds more than batch_size transitions) one gradient step; a seed that has played all its
episodes leaves the stack. REINFORCE: each round, every seed plays one episode; then one
stacked update. Either way seed k's computation depends on (config, seed k) only.
"""

from __future__ import annotations

import contextlib
import time
from collections.abc import Iterator
from typing import Any

import numpy as np
import pandas as pd
import torch

from rlstudy.agents.dqn import DQNAgent
from rlstudy.agents.reinforce import ReinforceAgent
from rlstudy.buffers import EpisodeBuffer, ReplayBuffer
from rlstudy.config import Config, ConfigError, DQNConfig, ReinforceConfig
from rlstudy.envs import SeededEnv, make_envs
from rlstudy.exploration import (UniformStream, actions_from_uniforms, epsilon_schedule,
                                 seed_generators, select_actions)
from rlstudy.results import RunResult

__all__ = ["train", "resolve_device", "torch_threads", "flush_denormals", "ACTION_STREAM", "REPLAY_STREAM", "EVAL_STREAM"]

ACTION_STREAM, REPLAY_STREAM, EVAL_STREAM = 1, 2, 3
EVAL_SEED_OFFSET = 1_000_003  # evaluation envs are seeded apart from training


def resolve_device(device: str) -> torch.device:
    """'auto' -> cuda when available, else cpu; 'cuda' without a GPU is a ConfigError."""
    if device == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    if device == "cuda" and not torch.cuda.is_available():
        raise ConfigError("field 'device': 'cuda' was asked for but torch sees no GPU; use "
                          "device: auto (cuda when there is one) or cpu")
    return torch.device(device)


@contextlib.contextmanager
def torch_threads(threads: int | None) -> Iterator[None]:
    """Run with ``threads`` intra-op torch threads (None: leave torch's setting), then restore."""
    before = torch.get_num_threads()
    if threads is not None:
        torch.set_num_threads(threads)
    try:
        yield
    finally:
        torch.set_num_threads(before)


@contextlib.contextmanager
def flush_denormals() -> Iterator[None]:
    """Treat subnormal floats as zero on the CPU while training, then restore the default.

    Adam's moments of weights whose gradients vanish (dead ReLU units, the zero blocks of
    the dueling heads) decay into the subnormal range, where each operation is ~30x slower:
    without this a long DQN run spends most of its time in Adam.
    """
    torch.set_flush_denormal(True)
    try:
        yield
    finally:
        torch.set_flush_denormal(False)


def _progress(progress: Any, total: int, desc: str) -> Any:
    """A tqdm bar if ``progress`` is True, a caller's bar factory if callable, else None."""
    if progress is True:
        from tqdm.auto import tqdm

        return tqdm(total=total, desc=desc, unit="ep")
    if callable(progress):
        return progress(total=total, desc=desc)
    return None


def _frame(records: list[tuple[int, int, float, int, bool]]) -> pd.DataFrame:
    df = pd.DataFrame(records, columns=["seed", "episode", "return", "length", "terminated"])
    return df.sort_values(["seed", "episode"], kind="stable").reset_index(drop=True)


def train(cfg: Config, progress: Any = False, threads: int | None = 1) -> RunResult:
    """Train every seed of ``cfg`` at once and return the per-(seed, episode) returns.

    ``progress``: False (silent), True (a tqdm.auto bar over episodes) or a tqdm-like factory.
    ``threads``: torch threads while training (default 1: the networks are tiny, and more
    threads than free cores made a run 20-25x slower on a busy 2-core machine; None: torch's
    own setting). Returns do not depend on it.
    """
    device = resolve_device(cfg.device)
    start = time.perf_counter()
    with flush_denormals(), torch_threads(threads):
        if isinstance(cfg, DQNConfig):
            records, steps, policies = _train_dqn(cfg, device, progress)
        elif isinstance(cfg, ReinforceConfig):
            records, steps, policies = _train_reinforce(cfg, device, progress)
        else:  # pragma: no cover - load_config only makes the two
            raise TypeError(f"unknown config type {type(cfg).__name__}")
        wall = time.perf_counter() - start
        evaluation = _evaluate(cfg, policies) if cfg.eval_episodes > 0 else None
    return RunResult(config=cfg, returns=_frame(records), wall_time_s=wall, device=str(device),
                     seed_steps=steps, evaluation=evaluation)


def _train_dqn(cfg: DQNConfig, device: torch.device, progress: Any
               ) -> tuple[list[Any], int, dict[int, Any]]:
    seeds = list(cfg.seeds)
    envs = make_envs(cfg.env, seeds, cfg.max_steps, cfg.reset_seed_every_episode)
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
    bar = _progress(progress, cfg.episodes * len(seeds), f"dqn {cfg.env}")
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
            for j in np.nonzero(done)[0]:
                i = active[j]
                records.append((seeds[i], int(episode[i]), float(ep_return[i]), int(ep_len[i]),
                                bool(ended[j])))
                episode[i] += 1
                ep_return[i] = 0.0
                ep_len[i] = 0
                if bar is not None:
                    bar.update(1)
                if episode[i] == cfg.episodes:
                    finished.append(j)
                    final[seeds[i]] = agent.network(j)
                else:
                    obs[j] = envs[i].reset()
            if finished:
                keep = np.array([j for j in range(len(active)) if j not in finished], np.int64)
                active = [active[j] for j in keep]
                if active:
                    obs = obs[keep]
                    buffer.select(keep)
                    agent.select(keep)
    finally:
        if bar is not None:
            bar.close()
        for env in envs:
            env.close()
    return records, steps, final


def _train_reinforce(cfg: ReinforceConfig, device: torch.device, progress: Any
                     ) -> tuple[list[Any], int, dict[int, Any]]:
    seeds = list(cfg.seeds)
    n = len(seeds)
    envs = make_envs(cfg.env, seeds, cfg.max_steps, cfg.reset_seed_every_episode)
    obs_dim, n_actions = envs[0].obs_dim, envs[0].n_actions
    agent = ReinforceAgent(cfg, obs_dim, n_actions, device)
    buf = EpisodeBuffer(n, cfg.max_steps, obs_dim)
    act_u = UniformStream(seeds, ACTION_STREAM)
    records: list[Any] = []
    steps = 0
    bar = _progress(progress, cfg.episodes * n, f"reinforce {cfg.env}")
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
                for j, k in enumerate(alive):
                    o, r, te, tr = envs[k].step(actions[j])
                    buf.add(k, int(actions[j]), r, o, te or (tr and cfg.time_limit_as_termination))
                    ended[k] = te
                    if not (te or tr):
                        still.append(k)
                steps += alive.size
                alive = np.asarray(still, np.int64)
                t += 1
            agent.update(buf)
            for k in range(n):
                L = int(buf.length[k])
                records.append((seeds[k], episode, float(buf.reward[k, :L].sum()), L,
                                bool(ended[k])))
            if bar is not None:
                bar.update(n)
    finally:
        if bar is not None:
            bar.close()
        for env in envs:
            env.close()
    final = {seeds[k]: agent.policy_network(k) for k in range(n)}
    return records, steps, final


@torch.no_grad()
def _evaluate(cfg: Config, networks: dict[int, Any]) -> pd.DataFrame:
    """Each seed's final agent plays ``cfg.eval_episodes`` episodes on an env seeded apart.

    DQN acts greedily; REINFORCE takes the policy's mode, or samples if ``eval_sample``.
    Returns one row per (seed, eval_episode): seed, eval_episode, return, length.
    """
    rows = []
    for seed, net in networks.items():
        net = net.cpu().eval()
        env = SeededEnv(cfg.env, seed + EVAL_SEED_OFFSET, cfg.max_steps)
        rng = seed_generators([seed], EVAL_STREAM)[0]
        sample = isinstance(cfg, ReinforceConfig) and cfg.eval_sample
        for e in range(cfg.eval_episodes):
            obs, total, length, done = env.reset(), 0.0, 0, False
            while not done:
                out = net(torch.from_numpy(obs).unsqueeze(0)).numpy()
                if sample:
                    action = select_actions(out, "softmax", np.ones(1), [rng])[0]
                else:
                    action = int(np.argmax(out[0]))
                obs, r, te, tr = env.step(action)
                total += r
                length += 1
                done = te or tr
            rows.append((seed, e, total, length))
        env.close()
    return pd.DataFrame(rows, columns=["seed", "eval_episode", "return", "length"])
