"""``train(cfg)``: every seed of a config trains at once, as one stack, by its algorithm's loop.

The loop comes from the algorithm's registry entry (:mod:`rlstudy.algorithms`); this module
keeps what every algorithm shares: the device, torch's threads, subnormal flushing, the tidy
returns frame and the evaluation of the final agents. Seed k's computation depends on
(config, seed k) only.
"""

from __future__ import annotations

import contextlib
import time
from collections.abc import Iterator
from typing import Any

import numpy as np
import pandas as pd
import torch

from rlstudy import algorithms
from rlstudy.config import Config, ConfigError
from rlstudy.envs import SeededEnv
from rlstudy.exploration import seed_generators, select_actions
from rlstudy.loops import ACTION_STREAM, BASE_COLUMNS, EVAL_STREAM, REPLAY_STREAM, Trained
from rlstudy.results import RunResult

__all__ = ["train", "resolve_device", "torch_threads", "flush_denormals", "ACTION_STREAM",
           "REPLAY_STREAM", "EVAL_STREAM"]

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


def _frame(trained: Trained) -> pd.DataFrame:
    """The loop's records as one row per (seed, episode), sorted by seed then episode."""
    df = pd.DataFrame(trained.records, columns=[*BASE_COLUMNS, *trained.extra_columns])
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
        loop = algorithms.resolve(algorithms.get(cfg.algorithm).loop)
        trained: Trained = loop(cfg, device, progress)
        wall = time.perf_counter() - start
        evaluation = _evaluate(cfg, trained.final) if cfg.eval_episodes > 0 else None
    return RunResult(config=cfg, returns=_frame(trained), wall_time_s=wall, device=str(device),
                     seed_steps=trained.seed_steps, evaluation=evaluation)


@torch.no_grad()
def _evaluate(cfg: Config, networks: dict[int, Any]) -> pd.DataFrame:
    """Each seed's final agent plays ``cfg.eval_episodes`` episodes on an env seeded apart.

    The network's argmax (greedy in Q, or the policy's mode: the entry's ``evaluation``), or a
    sample of the policy where the config says ``eval_sample: true``.
    Returns one row per (seed, eval_episode): seed, eval_episode, return, length.
    """
    rows = []
    for seed, net in networks.items():
        net = net.cpu().eval()
        # load_config fills max_steps with the env's time limit
        env = SeededEnv(cfg.env, seed + EVAL_SEED_OFFSET, cfg.max_steps)  # type: ignore[arg-type]
        rng = seed_generators([seed], EVAL_STREAM)[0]
        sample = bool(getattr(cfg, "eval_sample", False))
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
