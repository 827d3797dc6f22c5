"""Isolated wall-time measurements for the report's wall-time claims.

A committed run's ``wall_time_s`` was taken once, while another run shared the machine, so
it cannot decide "takes longer". Here the two runs a claim compares train their first
episodes (every seed, one torch thread) one at a time, alternately, repeated: repeat r times
side a then side b when r is even, b then a when it is odd, so a drift of the machine's
speed falls on both sides alike. Each measurement keeps the 1-minute load average seen
before it, so a reader can tell a quiet machine from a shared one.

The frame has one row per (claim, side, repeat): claim_id, series, side ('a' or 'b'),
run_id, repeat, episodes, n_seeds, seed_steps, wall_s, cpu_s, load_before, and the run's
inputs_hash when it was timed (a retrained run's timings no longer count).
"""

from __future__ import annotations

import json
import os
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

__all__ = ["TimedPair", "PREFIX_EPISODES", "COLUMNS", "prefix_config", "time_prefix",
           "time_pairs", "load_timings", "write_timings"]

#: Episodes timed per run, by (algorithm, env): enough for training to be in full swing
#: (DQN's replay past its first batch), few enough for 12 repeats of every pair in minutes.
PREFIX_EPISODES: dict[tuple[str, str], int] = {
    ("dqn", "CartPole-v1"): 40, ("dqn", "Acrobot-v1"): 3,
    ("reinforce", "CartPole-v1"): 50, ("reinforce", "Acrobot-v1"): 8,
}
COLUMNS = ["claim_id", "series", "side", "run_id", "repeat", "episodes", "n_seeds",
           "seed_steps", "wall_s", "cpu_s", "load_before", "inputs_hash"]


@dataclass(frozen=True)
class TimedPair:
    """The two runs one wall-time claim compares: ``config_a``/``config_b`` are the runs'
    resolved configs (meta.json's ``config``)."""

    claim_id: str
    series: str  # "study" or a variant's name ("replica")
    run_a: str
    config_a: Mapping[str, Any]
    run_b: str
    config_b: Mapping[str, Any]
    hash_a: str = ""
    hash_b: str = ""


def prefix_config(config: Mapping[str, Any], episodes: int | None = None) -> Any:
    """The config of a run's first ``episodes`` (default :data:`PREFIX_EPISODES`), every
    seed, without the final evaluation."""
    from rlstudy.config import make_config

    raw = dict(config)
    n = episodes or PREFIX_EPISODES[(str(raw["algorithm"]), str(raw["env"]))]
    raw.update(episodes=min(int(raw["episodes"]), n), eval_episodes=0, device="cpu",
               results_from=None)
    return make_config(raw, "<timing>")


def time_prefix(config: Mapping[str, Any], episodes: int | None = None
                ) -> dict[str, float]:
    """Train a run's first episodes once: {'episodes', 'n_seeds', 'seed_steps', 'wall_s',
    'cpu_s', 'load_before'} (wall_s: training only, as a run's meta.json records it)."""
    from rlstudy.train import train

    cfg = prefix_config(config, episodes)
    load = os.getloadavg()[0]
    cpu = time.process_time()
    result = train(cfg, threads=1)
    return {"episodes": cfg.episodes, "n_seeds": len(cfg.seeds),
            "seed_steps": result.seed_steps, "wall_s": result.wall_time_s,
            "cpu_s": time.process_time() - cpu, "load_before": load}


def time_pairs(pairs: Sequence[TimedPair], repeats: int = 12,
               episodes: Mapping[tuple[str, str], int] | None = None,
               measure: Callable[..., dict[str, float]] = time_prefix,
               log: Callable[[str], None] | None = None) -> pd.DataFrame:
    """Time every pair ``repeats`` times, alternating the sides' order; one warm-up run of
    each config first (imports, allocator) is not kept. Returns the frame of :data:`COLUMNS`."""
    n_of = {**PREFIX_EPISODES, **(episodes or {})}

    def n_for(cfg: Mapping[str, Any]) -> int:
        return n_of[(str(cfg["algorithm"]), str(cfg["env"]))]

    for p in pairs:
        for cfg in (p.config_a, p.config_b):
            measure(cfg, min(2, n_for(cfg)))
    rows: list[dict[str, Any]] = []
    for r in range(repeats):
        for p in pairs:
            sides = [("a", p.run_a, p.config_a, p.hash_a), ("b", p.run_b, p.config_b, p.hash_b)]
            for side, run, cfg, digest in (sides if r % 2 == 0 else sides[::-1]):
                m = measure(cfg, n_for(cfg))
                rows.append({"claim_id": p.claim_id, "series": p.series, "side": side,
                             "run_id": run, "repeat": r, **m, "inputs_hash": digest})
                if log is not None:
                    log(f"repeat {r}: {p.series} {p.claim_id} {side} {run}: "
                        f"{m['wall_s']:.2f} s, load {m['load_before']:.2f}")
    frame = pd.DataFrame(rows, columns=COLUMNS)
    return frame.sort_values(["series", "claim_id", "repeat", "side"], kind="stable",
                             ignore_index=True)


def load_timings(path: str | Path) -> pd.DataFrame | None:
    """The committed isolated timings (:data:`COLUMNS`), or None when there are none; a file
    whose columns are not these is an error naming the file."""
    p = Path(path)
    if not p.is_file():
        return None
    frame = pd.read_csv(p)
    missing = [c for c in COLUMNS if c not in frame.columns]
    if missing:
        raise ValueError(f"{p}: columns {', '.join(missing)} missing; a timings file has "
                         f"{', '.join(COLUMNS)}")
    return frame


def write_timings(frame: pd.DataFrame, path: str | Path, provenance: Mapping[str, Any]
                  ) -> None:
    """Write the frame as CSV and its provenance beside it (``<name>.json``), each atomically,
    so a killed measurement leaves the last complete pair of files."""
    from rlstudy.results import atomic_write_text

    p = Path(path)
    atomic_write_text(p, frame.to_csv(index=False, float_format="%.6g"))
    atomic_write_text(p.with_suffix(".json"),
                      json.dumps(dict(provenance), indent=1, sort_keys=True) + "\n")
