"""A run notebook's side: its parameters -> the Config it trains, the run folder it writes
(curve.png, returns.csv, evaluation.csv, then meta.json last) and its one-screen summary.

:func:`write_run` is the one writer of a run folder: the notebooks, ``python -m rlstudy run``
and the sweep's derived runs all call it.

Notebook parameters. The sweep calls papermill with ``-p params_file PATH`` plus a YAML of
the other notebook parameters (``-y``): ``out_dir``, ``threads``, ``run_meta`` and the
profile's budget overrides (``episodes``, ``seeds``; ``eval_episodes`` goes in as a config
field). :func:`notebook_config` builds the config: every name papermill injected that is
not one of :data:`NOTEBOOK_PARAMETERS` is a config field, so ``papermill ... -f
params/dqn/cartpole/x.yaml`` (a whole params file as parameters) works as well, and a
misspelt parameter fails with the library's one-line ConfigError instead of papermill's
mere warning.

Paths. A relative ``params_file`` or ``out_dir`` resolves against the project root
(:func:`rlstudy.layout.project_root`), never the kernel's working directory: the notebooks
run the same from JupyterLab (whose kernel starts in ``notebooks/``), from the project root
and from any other folder. Interactively they write under ``reports/scratch/``, which git
ignores and no report reads.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import pandas as pd
import yaml
from matplotlib.figure import Figure

from rlstudy import algorithms, layout
from rlstudy.config import (
    Config,
    ConfigError,
    config_hash,
    config_to_dict,
    load_config,
    make_config,
)
from rlstudy.envs import OPTIMAL_RETURN
from rlstudy.metrics import evaluation_means, mean_std, regret, regret_per_episode
from rlstudy.plots import plot_learning_curves
from rlstudy.results import RunResult, save_run

__all__ = ["NOTEBOOK_PARAMETERS", "notebook_config", "injected_fields", "write_run",
           "run_summary", "regret_line", "params_path", "return_limits", "row_budget",
           "published_text"]

#: The parameters cell of notebooks/dqn.ipynb and notebooks/reinforce.ipynb; any other
#: injected name is a config field.
NOTEBOOK_PARAMETERS = ("params_file", "episodes", "seeds", "out_dir", "threads", "progress",
                       "run_meta")


def injected_fields(namespace: Mapping[str, Any], before: set[str]) -> dict[str, Any]:
    """Names defined after ``before`` was taken that are not notebook parameters, less a
    field the parameters cell declares (``algorithms.notebook_fields``) left at None.

    ``before`` is ``set(globals())`` at the end of the notebook's imports cell, so what is
    left is what papermill injected beyond the parameters cell: config fields (or typos).
    """
    declared = algorithms.notebook_fields()
    return {k: v for k, v in namespace.items()
            if k not in before and k not in NOTEBOOK_PARAMETERS and not k.startswith("_")
            and not k.startswith("PAPERMILL_")  # papermill --inject-paths
            and not (k in declared and v is None)}


def _check_controls(p: Mapping[str, Any]) -> None:
    def bad(name: str, expected: str) -> ConfigError:
        return ConfigError(f"notebook parameter '{name}': expected {expected}, got {p[name]!r}")

    if p["params_file"] is not None and not isinstance(p["params_file"], str):
        raise bad("params_file", "a path string or None")
    if not isinstance(p["out_dir"], str) or not p["out_dir"]:
        raise bad("out_dir", "a directory path string")
    t = p["threads"]
    if t is not None and (isinstance(t, bool) or not isinstance(t, int) or t < 1):
        raise bad("threads", "an integer >= 1 or None")
    if not isinstance(p["progress"], bool):
        raise bad("progress", "true or false")
    if not isinstance(p["run_meta"], dict):
        raise bad("run_meta", "a mapping")


def notebook_config(namespace: Mapping[str, Any], before: set[str], algorithm: str) -> Config:
    """The config a parameterised notebook runs, from its globals after papermill's injection.

    ``params_file`` is read with the injected config fields and the ``episodes``/``seeds``
    overrides (None: keep the file's) on top. When the injected fields name an
    ``algorithm`` they are a whole params file (``papermill -f params/....yaml``) and
    ``params_file`` is not read. Raises ConfigError (one line) on any unknown or invalid
    parameter, or on a params file for the other notebook.
    """
    p = {name: namespace.get(name) for name in NOTEBOOK_PARAMETERS}
    _check_controls(p)
    fields = injected_fields(namespace, before)
    overrides = {k: p[k] for k in ("episodes", "seeds") if p[k] is not None}
    if "algorithm" in fields or p["params_file"] is None:
        source = "<notebook parameters>"
        cfg = make_config({**fields, **overrides}, source)
    else:
        source = p["params_file"]
        cfg = load_config(params_path(p["params_file"]), **fields, **overrides)
    if cfg.algorithm != algorithm:
        raise ConfigError(f"{source}: field 'algorithm': {cfg.algorithm!r} runs in "
                          f"notebooks/{cfg.algorithm}.ipynb, not in the {algorithm} notebook")
    return cfg


def params_path(params_file: str | Path) -> Path:
    """The params file a notebook parameter names: a relative path lies below the project
    root, wherever the kernel runs. ConfigError (one line) when there is no such file."""
    path = layout.resolve(params_file)
    if not path.is_file():
        raise ConfigError(f"{params_file}: no such params file (looked for {path})")
    given = Path(params_file)
    # the name as given when it means the same file here (the sweep's papermill runs in the
    # root): a params file's one-line errors then name it as the user wrote it
    return given if given.resolve() == path.resolve() else path


def return_limits(cfg: Config) -> tuple[float, float] | None:
    """(worst, best) episodic return a run of ``cfg`` can have, for an env with one unit of
    reward per step (CartPole-v1: 0 to max_steps, Acrobot-v1: -max_steps to 0); None for
    an env the study does not know. Learning-curve bands are cut there."""
    if cfg.env not in OPTIMAL_RETURN or cfg.optimal_return is None or cfg.max_steps is None:
        return None
    best = float(cfg.optimal_return)
    return best - float(cfg.max_steps), best


def write_run(result: RunResult, cfg: Config, out_dir: str | Path, params_file: str | None,
              run_meta: dict[str, Any], title: str | None = None) -> Any:
    """Save curve.png, returns.csv (evaluation.csv) and meta.json (last) into ``out_dir``.

    ``title``: the curve's title (default: the label or the params file's name, and the env).
    Returns the learning curve's matplotlib Axes (mean over seeds with its 95% interval band).
    """
    out = layout.resolve(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    (out / "meta.json").unlink(missing_ok=True)  # not done until the new one is in place
    name = cfg.label or Path(params_file or "run").stem
    ax = plot_learning_curves({cfg.label or "run": result.returns},
                              title=title or f"{name} — {cfg.env}", optimal=cfg.optimal_return,
                              limits=return_limits(cfg))
    fig = ax.figure
    assert isinstance(fig, Figure)  # plot_learning_curves made it (no ax given)
    fig.savefig(out / "curve.png", dpi=110, bbox_inches="tight")
    save_run(result, out, config_to_dict(cfg), config_hash(cfg),
             {"params_file": params_file, **run_meta})
    return ax


def regret_line(returns: pd.DataFrame, optimal: float) -> str:
    """'regret m ± s over N seeds' of returns[seed, episode, return, ...]."""
    m, s = mean_std(regret(returns, optimal))
    n = returns["seed"].nunique()
    return f"regret {m:,.1f} ± {s:,.1f} over {n} seed{'' if n == 1 else 's'}"


def row_budget(table: int, row: int, algorithm: str | None = None,
               params_root: str | Path | None = None) -> tuple[int, int] | None:
    """(episodes, number of seeds) of the params file that claims table ``table``, row
    ``row`` (for ``algorithm``, if given) under ``params_root`` (default: the project's
    params/): the budget its published regret is for. None when no file claims the row."""
    root = layout.resolve(params_root if params_root is not None else "params")
    for path in layout.params_files(root):
        try:
            raw = yaml.safe_load(path.read_text())
        except (OSError, yaml.YAMLError):
            continue
        if not isinstance(raw, dict) or raw.get("table") != table or raw.get("row") != row:
            continue
        if algorithm is not None and raw.get("algorithm") != algorithm:
            continue
        seeds = raw.get("seeds")
        if isinstance(raw.get("episodes"), int) and isinstance(seeds, list):
            return raw["episodes"], len(seeds)
    return None


def published_text(cfg: Config, params_root: str | Path | None = None) -> str:
    """'published: 160,185.8' when the run has its table row's episodes and number of seeds
    (:func:`row_budget`), else 'published: for 500 episodes × 5 seeds' (a shorter run's
    regret is not comparable with it); '' when the config has no published regret or names
    no table row that a params file claims (a user's variant: the value is not its own)."""
    if cfg.published_regret is None:
        return ""
    budget = (row_budget(int(cfg.table), int(cfg.row), cfg.algorithm, params_root)
              if cfg.table is not None and cfg.row is not None else None)
    if budget is None:
        return ""
    episodes, n_seeds = budget
    if (cfg.episodes, len(cfg.seeds)) == (episodes, n_seeds):
        return f"published: {cfg.published_regret:,.1f}"
    return f"published: for {episodes:,} episodes × {n_seeds} seeds"


def run_summary(result: RunResult, cfg: Config) -> tuple[str, pd.DataFrame]:
    """(one line: regret mean ± std, the published regret (only beside a run of its row's
    budget: :func:`published_text`), evaluation, speed; a per-seed table with regret, regret
    per episode and, if evaluated, the mean evaluation return)."""
    optimal = float(cfg.optimal_return)  # type: ignore[arg-type]
    table = pd.DataFrame({"regret": regret(result.returns, optimal),
                          "regret per episode": regret_per_episode(result.returns, optimal)})
    published = published_text(cfg)
    line = regret_line(result.returns, optimal) + (f" ({published})" if published else "")
    if result.evaluation is not None and len(result.evaluation):
        per_seed = evaluation_means(result.evaluation)
        table["evaluation return"] = per_seed
        em, es = mean_std(per_seed)
        line += f"; evaluation return {em:,.1f} ± {es:,.1f} ({cfg.eval_episodes} episodes per seed)"
    speed = result.seed_steps / result.wall_time_s if result.wall_time_s > 0 else float("nan")
    return line + f"; {result.wall_time_s:.1f} s, {speed:,.0f} seed-steps/s", table
