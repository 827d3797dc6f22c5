"""Synthetic run directories for every row of the seed's Tables 1–8 and Figures 2–6.

Each run gets a real config (built with rlstudy.config.make_config, so meta.json holds
every field), smooth fake learning curves with noise, and a meta.json like save_run's.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from rlstudy.config import config_hash, config_to_dict, load_config, make_config
from rlstudy.results import file_digests

PARAMS = Path(__file__).resolve().parents[1] / "params"

SM = dict(policy="softmax", temperature=1.0)


def _eg(eps: float) -> dict[str, Any]:
    return dict(policy="epsilon_greedy", epsilon=eps, epsilon_min=1.0e-4, epsilon_decay=0.99)


# (algorithm, env dir, name, fields) — the seed's rows, with its published regret
ROWS: list[tuple[str, str, str, dict[str, Any]]] = []
for agg, t_cp, t_ac, pub_cp, pub_ac in [
    ("mean", 1, 3, [160185.8, 166871.2, 245299.2, 229362.8], [239227.8, 221793.4, 196055.0]),
    ("max", 2, 4, [167370.2, 202587.2, 223633.8, 181109.8], [252094.8, 260968.2, 259550.6]),
]:
    cp = [dict(SM, learning_rate=1.0e-4), dict(SM, learning_rate=1.0e-3),
          dict(_eg(0.01), learning_rate=1.0e-3), dict(_eg(0.1), learning_rate=1.0e-3)]
    for i, (f, pub) in enumerate(zip(cp, pub_cp), 1):
        fig = {"figure": 2} if i == 1 else {}
        ROWS.append(("dqn", "cartpole", f"type{1 if agg == 'mean' else 2}_row{i}",
                     dict(f, env="CartPole-v1", aggregation=agg, episodes=60, table=t_cp, row=i,
                          published_regret=pub, **fig)))
    ac = [dict(SM, learning_rate=1.0e-3), dict(_eg(0.01), learning_rate=1.0e-3),
          dict(_eg(0.1), learning_rate=1.0e-3)]
    for i, (f, pub) in enumerate(zip(ac, pub_ac), 1):
        fig = {"figure": 3} if i == 1 else {}
        ROWS.append(("dqn", "acrobot", f"type{1 if agg == 'mean' else 2}_row{i}",
                     dict(f, env="Acrobot-v1", aggregation=agg, episodes=80, table=t_ac, row=i,
                          published_regret=pub, **fig)))
    ROWS.append(("dqn", "acrobot", f"type{1 if agg == 'mean' else 2}_10seeds",
                 dict(SM, env="Acrobot-v1", aggregation=agg, learning_rate=1.0e-3, episodes=80,
                      seeds=list(range(10)), figure=4)))
for env, envdir, t_no, t_b, no_rows, b_rows, fig in [
    ("CartPole-v1", "cartpole", 5, 6, [(64, 1.0e-3, 224202.6), (32, 5.0e-3, 96623.0)],
     [(24, 1.0e-3, 1.0e-2, 299171.4), (32, 1.0e-3, 1.0e-2, 340071.6),
      (24, 1.0e-2, 1.0e-2, 122451.2), (32, 1.0e-2, 1.0e-2, 114714.8),
      (32, 1.0e-2, 5.0e-3, 65617.4)], 5),
    ("Acrobot-v1", "acrobot", 7, 8, [(24, 1.0e-3, 201706.8), (32, 5.0e-3, 92454.6)],
     [(24, 1.0e-3, 1.0e-2, 250664.6), (32, 1.0e-3, 1.0e-2, 297337.6),
      (24, 1.0e-2, 1.0e-2, 124653.2), (32, 1.0e-2, 1.0e-2, 67496.4)], 6),
]:
    for i, (h, lr, pub) in enumerate(no_rows, 1):
        last = i == len(no_rows)
        ROWS.append(("reinforce", envdir, f"nobaseline_row{i}",
                     dict(env=env, baseline=False, policy_hidden=h, learning_rate=lr,
                          episodes=50 if last else 100, table=t_no, row=i, published_regret=pub,
                          **({"figure": fig} if last else {}))))
    for i, (h, lr, clr, pub) in enumerate(b_rows, 1):
        last = i == len(b_rows)
        ROWS.append(("reinforce", envdir, f"baseline_row{i}",
                     dict(env=env, baseline=True, policy_hidden=h, learning_rate=lr,
                          critic_learning_rate=clr, episodes=50 if last else 100, table=t_b,
                          row=i, published_regret=pub, **({"figure": fig} if last else {}))))


def fake_returns(env: str, seeds: list[int], episodes: int, speed: float, noise: float,
                 rng: np.random.Generator) -> pd.DataFrame:
    """Sigmoid learning curves per seed: returns frame (seed, episode, return, length,
    terminated)."""
    lo, hi = (20.0, 500.0) if env == "CartPole-v1" else (-500.0, -80.0)
    rows = []
    for s in seeds:
        mid = episodes * (0.5 / speed) * (1 + 0.2 * rng.standard_normal())
        e = np.arange(episodes)
        curve = lo + (hi - lo) / (1 + np.exp(-(e - mid) / (episodes / 12)))
        ret = np.clip(np.round(curve + noise * (hi - lo) * rng.standard_normal(episodes)),
                      min(lo, -500.0) if env != "CartPole-v1" else 8, hi)
        length = ret if env == "CartPole-v1" else -ret + 1
        for ep, r, n in zip(e, ret, length):
            rows.append((s, int(ep), float(r), int(n), bool(n < 500)))
    return pd.DataFrame(rows, columns=["seed", "episode", "return", "length", "terminated"])


def write_run(run_dir: Path, raw: dict[str, Any], speed: float = 1.0, noise: float = 0.05,
              seed: int = 0, wall_time_s: float = 10.0, variant: str | None = None) -> Path:
    """Write returns.csv, evaluation.csv (when the config evaluates) and meta.json of one
    synthetic run into ``run_dir``; ``variant``: the run belongs to it (e.g. 'replica')."""
    cfg = make_config(raw, str(run_dir))
    rng = np.random.default_rng(seed)
    ret = fake_returns(cfg.env, list(cfg.seeds), cfg.episodes, speed, noise, rng)
    run_dir.mkdir(parents=True, exist_ok=True)
    ret.to_csv(run_dir / "returns.csv", index=False)
    if cfg.eval_episodes > 0:  # evaluation: the last training return per seed, plus noise
        last = ret.groupby("seed")["return"].last()
        ev = [(s, e, float(last[s] + rng.normal(0, 5)), 100) for s in cfg.seeds
              for e in range(cfg.eval_episodes)]
        pd.DataFrame(ev, columns=["seed", "eval_episode", "return", "length"]).to_csv(
            run_dir / "evaluation.csv", index=False)
    meta = {"config": config_to_dict(cfg), "config_hash": config_hash(cfg),
            "seeds": list(cfg.seeds), "wall_time_s": wall_time_s, "device": "cpu",
            "seed_steps": int(ret["length"].sum()), "git_commit": "0" * 40,
            "versions": {"python": "3.11", "rlstudy": "0.1.0"},
            "machine": {"platform": "test", "processor": "x86_64", "cpus": 2},
            "finished_at": "2024-01-01T00:00:00+00:00", "params_file": "synthetic",
            "files": file_digests(run_dir)}
    if variant is not None:
        meta["inputs"] = {"variant": variant}
    (run_dir / "meta.json").write_text(json.dumps(meta, indent=2))
    return run_dir


def rewrite(run_dir: Path, name: str, frame: pd.DataFrame) -> None:
    """Replace one data file of a synthetic run (a test's hand-made change) and record its
    new hash in meta.json, so that the run reads as written that way, not damaged."""
    frame.to_csv(run_dir / name, index=False)
    meta = json.loads((run_dir / "meta.json").read_text())
    meta["files"] = file_digests(run_dir)
    (run_dir / "meta.json").write_text(json.dumps(meta, indent=2))


def write_params_run(root: Path, run_id: str, episodes: int, seeds: list[int],
                     speed: float = 1.0, noise: float = 0.05, seed: int = 0) -> Path:
    """A synthetic run of a real params file (params/<run_id>.yaml) on a small budget; a
    ``replica/<id>`` run reads params/<id>.yaml and belongs to the replica."""
    params = run_id.removeprefix("replica/")
    cfg = load_config(PARAMS / f"{params}.yaml", episodes=episodes, seeds=seeds,
                      eval_episodes=3)
    raw = dict(config_to_dict(cfg), table=None, row=None, figure=None, results_from=None,
               published_regret=None)  # not a table row: the synthetic ROWS are
    return write_run(root / run_id, raw, speed, noise, seed,
                     variant="replica" if params != run_id else None)


def extra_run_ids() -> list[str]:
    """Run ids of the report's sections beyond the seed: every run an ablation reads and
    Figures 5-6's 20-seed runs."""
    from rlstudy.report.ablations import ablation_runs

    return sorted(ablation_runs() | {p.relative_to(PARAMS).with_suffix("").as_posix()
                                     for p in PARAMS.glob("reinforce/*/fig[56]-*.yaml")})


def write_extra_runs(root: Path) -> Path:
    """Synthetic runs of :func:`extra_run_ids` (8 seeds for REINFORCE and the critic
    ablation, 5 otherwise), from their real params files."""
    for k, run_id in enumerate(extra_run_ids()):
        n = 8 if "reinforce" in run_id or "ablations/critic" in run_id else 5
        write_params_run(root, run_id, 60, list(range(n)), speed=1.0 + 0.1 * (k % 3),
                         seed=100 + k)
    return root


def write_all_runs(root: Path, skip: set[str] = frozenset()) -> Path:
    """Synthetic runs for every table row and figure under ``root`` (runs root layout
    <algorithm>/<env>/<name>). ``skip``: names 'algo/env/name' to leave out."""
    for k, (algo, envdir, name, fields) in enumerate(ROWS):
        rid = f"{algo}/{envdir}/{name}"
        if rid in skip:
            continue
        speed = 1.3 if (fields.get("aggregation") == "mean" or fields.get("baseline")) else 1.0
        noise = 0.03 if fields.get("baseline") else 0.08
        wall = 30.0 + 5 * k + (20.0 if fields.get("baseline") else 0.0)
        write_run(root / rid, dict(fields, algorithm=algo), speed, noise, seed=k,
                  wall_time_s=wall)
    return root


def write_replica_runs(root: Path, speed: float = 0.8) -> Path:
    """Synthetic replica runs (root/replica/<run id>) of every table row of :data:`ROWS`,
    learning ``speed`` times as fast as the study's rows (slower: higher regret)."""
    for k, (algo, envdir, name, fields) in enumerate(ROWS):
        if "table" not in fields:
            continue
        raw = dict(fields, algorithm=algo, aggregation_scope="batch") if algo == "dqn" else \
            dict(fields, algorithm=algo, critic_trained=False)
        raw.pop("figure", None)
        write_run(root / "replica" / algo / envdir / name, raw, speed, 0.08, seed=500 + k,
                  wall_time_s=20.0, variant="replica")
    return root
