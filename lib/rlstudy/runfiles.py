"""What the run notebooks write and show: a run's files (curve.png, then the data and
meta.json last) and its one-screen summary (regret and evaluation per seed)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pandas as pd

from rlstudy.config import Config, config_hash, config_to_dict
from rlstudy.metrics import evaluation_means, mean_std, regret, regret_per_episode
from rlstudy.plots import plot_learning_curves
from rlstudy.results import RunResult, save_run

__all__ = ["write_run", "run_summary"]


def write_run(result: RunResult, cfg: Config, out_dir: str | Path, params_file: str | None,
              run_meta: dict[str, Any]) -> Any:
    """Save curve.png, returns.csv (evaluation.csv) and meta.json (last) into ``out_dir``.

    Returns the learning curve's matplotlib Axes (mean over seeds, ±1 std band).
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    name = cfg.label or Path(params_file or "run").stem
    ax = plot_learning_curves({cfg.label or "run": result.returns}, title=f"{name} — {cfg.env}",
                              optimal=cfg.optimal_return)
    ax.figure.savefig(out / "curve.png", dpi=110, bbox_inches="tight")
    save_run(result, out, config_to_dict(cfg), config_hash(cfg),
             {"params_file": params_file, **run_meta})
    return ax


def run_summary(result: RunResult, cfg: Config) -> tuple[str, pd.DataFrame]:
    """(one line: regret mean ± std, the published regret, evaluation, speed; a per-seed table
    with regret, regret per episode and, if evaluated, the mean evaluation return)."""
    optimal = float(cfg.optimal_return)  # type: ignore[arg-type]
    table = pd.DataFrame({"regret": regret(result.returns, optimal),
                          "regret per episode": regret_per_episode(result.returns, optimal)})
    m, s = mean_std(table["regret"])
    line = f"regret {m:,.1f} ± {s:,.1f} over {len(table)} seeds (published: {cfg.published_regret})"
    if result.evaluation is not None and len(result.evaluation):
        per_seed = evaluation_means(result.evaluation)
        table["evaluation return"] = per_seed
        em, es = mean_std(per_seed)
        line += f"; evaluation return {em:,.1f} ± {es:,.1f} ({cfg.eval_episodes} episodes per seed)"
    speed = result.seed_steps / result.wall_time_s if result.wall_time_s > 0 else float("nan")
    return line + f"; {result.wall_time_s:.1f} s, {speed:,.0f} seed-steps/s", table
