"""``python -m rlstudy bench``: seed-steps/s of the stacked trainers, one torch thread each."""

from __future__ import annotations

import argparse
import time
from typing import Any

__all__ = ["measure", "update_ms", "add_parser"]


def measure(algorithm: str, n_seeds: int, env: str = "CartPole-v1", seconds: float = 20.0,
            device: str = "cpu") -> dict[str, float]:
    """Train a short run and return its seed-steps/s (warm-up excluded for DQN)."""
    import torch

    from rlstudy.config import make_config
    from rlstudy.train import train

    torch.set_num_threads(1)
    seeds = list(range(n_seeds))
    if algorithm == "dqn":
        # enough episodes to pass the warm-up; a fixed seed budget keeps timing comparable
        raw: dict[str, Any] = dict(algorithm="dqn", env=env, episodes=40, seeds=seeds,
                                   learning_rate=1.0e-4, device=device)
    else:
        raw = dict(algorithm="reinforce", env=env, episodes=200, seeds=seeds, baseline=True,
                   learning_rate=1.0e-2, critic_learning_rate=5.0e-3, device=device)
    cfg = make_config(raw, "<bench>")
    train(make_config({**raw, "episodes": 2, "seeds": [0]}, "<warm-up>"))  # lazy imports
    t, c = time.perf_counter(), time.process_time()
    result = train(cfg)
    wall, cpu = time.perf_counter() - t, time.process_time() - c
    return {"seed_steps": result.seed_steps, "wall_s": wall, "cpu_s": cpu,
            "seed_steps_per_s": result.seed_steps / wall,
            "seed_steps_per_cpu_s": result.seed_steps / cpu}


def update_ms(n_seeds: int, repeats: int = 5, steps: int = 100, device: str = "cpu") -> float:
    """Milliseconds of one stacked DQN gradient step (all ``n_seeds`` seeds) on a fixed
    CartPole-shaped batch: the best of ``repeats`` means over ``steps`` steps."""
    import numpy as np
    import torch

    from rlstudy.agents.dqn import DQNAgent
    from rlstudy.config import DQNConfig, make_config
    from rlstudy.train import flush_denormals, resolve_device

    torch.set_num_threads(1)
    cfg = make_config(dict(algorithm="dqn", env="CartPole-v1", seeds=list(range(n_seeds)),
                           device=device), "<bench>")
    assert isinstance(cfg, DQNConfig)
    agent = DQNAgent(cfg, 4, 2, resolve_device(device))
    rng = np.random.default_rng(0)
    shape = (n_seeds, cfg.batch_size)
    batch = (rng.standard_normal((*shape, 4)).astype(np.float32), rng.integers(0, 2, shape),
             np.ones(shape, np.float32), rng.standard_normal((*shape, 4)).astype(np.float32),
             np.zeros(shape, np.float32))
    best = float("inf")
    with flush_denormals():
        for _ in range(10):
            agent.update(*batch)
        for _ in range(repeats):
            t = time.perf_counter()
            for _ in range(steps):
                agent.update(*batch)
            best = min(best, (time.perf_counter() - t) / steps * 1e3)
    return best


def _cmd(args: argparse.Namespace) -> int:
    cases = [("dqn", 1), ("dqn", 5), ("dqn", 10), ("reinforce", 5)]
    targets = {("dqn", 10): 1800.0, ("reinforce", 5): 30000.0}
    print(f"{'case':<18}{'seed-steps':>12}{'wall s':>9}{'seed-steps/s':>15}{'per CPU s':>12}"
          "  target")
    for algo, n in cases:
        r = measure(algo, n, device=args.device)
        target = targets.get((algo, n))
        verdict = "" if target is None else (
            f">= {target:,.0f} " + ("met" if r["seed_steps_per_s"] >= target else "MISSED"))
        print(f"{algo + ' x' + str(n) + ' seeds':<18}{r['seed_steps']:>12,}{r['wall_s']:>9.1f}"
              f"{r['seed_steps_per_s']:>15,.0f}{r['seed_steps_per_cpu_s']:>12,.0f}  {verdict}",
              flush=True)
    print("\nDQN gradient step (one per seed, batch 64), by stack size:")
    for n in (1, 5, 10, 20, 40):
        ms = update_ms(n, device=args.device)
        print(f"  {n:>2} seeds  {ms:6.2f} ms  {ms / n:5.3f} ms per seed", flush=True)
    return 0


def add_parser(sub: Any) -> None:
    p = sub.add_parser("bench", help="print seed-steps/s for stacked DQN and REINFORCE",
                       description="Time short stacked runs (DQN at 1, 5 and 10 seeds, REINFORCE "
                                   "at 5) and one DQN gradient step by stack size; prints "
                                   "seed-steps/s (env steps summed over the seeds, per second).")
    p.add_argument("--device", default="cpu", choices=["cpu", "cuda", "auto"],
                   help="where the networks live (default cpu; auto: cuda when torch sees a "
                        "GPU)")
    p.set_defaults(func=_cmd)
