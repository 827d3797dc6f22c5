"""``python -m rlstudy bench``: seed-steps/s of the stacked trainers, one torch thread each.

``--rev REV`` times this tree against git revision REV side by side: REV is checked out in a
temporary git worktree, and each case trains in a fresh interpreter for each tree (its
``lib/`` first on ``sys.path``), the trees alternating, repeated; the medians and their
ratio are printed.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

__all__ = ["measure", "update_ms", "compare_trees", "add_parser"]

#: One timed run in a fresh interpreter: argv algorithm, seeds; prints seed-steps and wall
#: seconds as JSON. Only make_config and train, which every revision of the project has.
_ONE_RUN = """
import json, sys, time, torch
from rlstudy.config import make_config
from rlstudy.train import train
torch.set_num_threads(1)
algo, n = sys.argv[1], int(sys.argv[2])
raw = dict(algorithm="dqn", env="CartPole-v1", episodes=40, learning_rate=1.0e-4) \
    if algo == "dqn" else dict(algorithm="reinforce", env="CartPole-v1", episodes=200,
                               baseline=True, learning_rate=1.0e-2, critic_learning_rate=5.0e-3)
train(make_config({**raw, "episodes": 2, "seeds": [0]}, "<warm-up>"))
cfg = make_config({**raw, "seeds": list(range(n))}, "<bench>")
t = time.perf_counter()
r = train(cfg)
print(json.dumps({"seed_steps": r.seed_steps, "wall_s": time.perf_counter() - t}))
"""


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


def _timed(lib: Path, algorithm: str, n_seeds: int) -> float:
    """Seed-steps/s of one run of the bench case in a fresh interpreter on ``lib``."""
    env = {**os.environ, "PYTHONPATH": str(lib), "OMP_NUM_THREADS": "1"}
    out = subprocess.run([sys.executable, "-c", _ONE_RUN, algorithm, str(n_seeds)], env=env,
                         capture_output=True, text=True, cwd=lib.parent)
    if out.returncode:
        raise RuntimeError(f"{lib}: the bench run failed: {out.stderr.strip()[-2000:]}")
    r = json.loads(out.stdout.strip().splitlines()[-1])
    return float(r["seed_steps"]) / float(r["wall_s"])


def compare_trees(rev: str, cases: list[tuple[str, int]], repeats: int = 3,
                  root: Path | None = None) -> list[tuple[str, int, float, float]]:
    """(algorithm, seeds, median seed-steps/s of this tree, of ``rev``) per case: each case
    run ``repeats`` times per tree, the trees alternating (this tree first on even
    repeats), in a temporary git worktree of ``rev``."""
    here = (root or Path(__file__).resolve().parents[2]).resolve()
    out = []
    with tempfile.TemporaryDirectory(prefix="rlstudy-bench-") as tmp:
        tree = Path(tmp) / "rev"
        subprocess.run(["git", "worktree", "add", "--detach", str(tree), rev], cwd=here,
                       check=True, capture_output=True)
        try:
            for algo, n in cases:
                got: dict[str, list[float]] = {"here": [], "rev": []}
                for k in range(repeats):
                    order = [("here", here / "lib"), ("rev", tree / "lib")]
                    for name, lib in (order if k % 2 == 0 else order[::-1]):
                        got[name].append(_timed(lib, algo, n))
                out.append((algo, n, statistics.median(got["here"]),
                            statistics.median(got["rev"])))
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", str(tree)], cwd=here,
                           capture_output=True)
            subprocess.run(["git", "worktree", "prune"], cwd=here, capture_output=True)
    return out


def _cmd_rev(args: argparse.Namespace) -> int:
    cases = [("dqn", 5), ("dqn", 10), ("reinforce", 5)]
    print(f"this tree against {args.rev}: median seed-steps/s of {args.repeats} runs each, "
          "alternating, one torch thread", flush=True)
    print(f"{'case':<18}{'this tree':>12}{args.rev[:12]:>14}{'ratio':>8}"
          "   (ratio: this tree / the revision; above 1: this tree is faster)")
    for algo, n, here, rev in compare_trees(args.rev, cases, args.repeats):
        print(f"{algo + ' x' + str(n) + ' seeds':<18}{here:>12,.0f}{rev:>14,.0f}"
              f"{here / rev:>8.2f}", flush=True)
    return 0


def _cmd(args: argparse.Namespace) -> int:
    if args.rev:
        return _cmd_rev(args)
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
    p.add_argument("--rev", default=None, metavar="REV",
                   help="time this tree against git revision REV side by side (DQN at 5 and "
                        "10 seeds, REINFORCE at 5; CPU) and print the ratio")
    p.add_argument("--repeats", type=int, default=3,
                   help="runs per tree and case with --rev (default 3)")
    p.set_defaults(func=_cmd)
