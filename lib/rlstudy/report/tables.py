"""The report's tables as data: each original table's rows beside ours, the greedy
evaluation, and what is missing.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from rlstudy.metrics import evaluation_means
from rlstudy.report.original import SEED_FIGURES, SEED_TABLES, seed_episodes
from rlstudy.report.store import RunStore, figure_runs, study_runs, table_runs
from rlstudy.report.text import bounds_text, fmt_pm, fmt_value, interval_text
from rlstudy.stats import final_returns, mean_ci


__all__ = ["table_rows", "format_table", "missing_runs", "evaluation_table"]


def table_rows(store: RunStore, table: int) -> pd.DataFrame:
    """Numbers of one table, one row per run: configuration, our regret (mean, std over
    seeds), regret per episode, the seed's published regret and published per episode."""
    t = table_runs(store, table).copy()
    if t.empty:
        return t
    t["published_per_episode"] = t["published_regret"] / [
        seed_episodes(table, int(r)) for r in t["row"]]
    return t.reset_index(drop=True)


def format_table(rows: pd.DataFrame, table: int) -> pd.DataFrame:
    """The display form of :func:`table_rows`: strings, the seed's columns first."""
    spec = SEED_TABLES[table]
    out = pd.DataFrame({"Row": rows["row"].astype(int)})
    if spec.algorithm == "dqn":
        eps = rows["policy"] == "epsilon_greedy"
        out["Policy"] = np.where(eps, "epsilon-greedy", "softmax")
        out["Epsilon / tau"] = [fmt_value(e if g else t) for e, t, g in
                                zip(rows["epsilon"], rows["temperature"], eps)]
        out["Epsilon min"] = [fmt_value(v) if g else "–" for v, g in zip(rows["epsilon_min"], eps)]
        out["Epsilon decay"] = [fmt_value(v) if g else "–" for v, g in zip(rows["epsilon_decay"], eps)]
        out["Learning rate"] = rows["learning_rate"].map(fmt_value)
    else:
        out["Policy hidden"] = rows["policy_hidden"].map(fmt_value)
        out["Policy learning rate"] = rows["learning_rate"].map(fmt_value)
        if spec.variant == "with baseline":
            out["Critic hidden"] = rows["critic_hidden"].map(fmt_value)
            out["Critic learning rate"] = rows["critic_learning_rate"].map(fmt_value)
    out["Episodes"] = rows["episodes_run"].astype(int)
    out["Seeds"] = rows["n_seeds"].astype(int)
    out["Our regret (mean ± std)"] = [fmt_pm(m, s) for m, s in
                                      zip(rows["regret_mean"], rows["regret_std"])]
    out["95% CI of the mean"] = [bounds_text(mean_ci(r)) for r in rows["seed_regrets"]]
    out["Our regret / episode"] = [fmt_pm(m, s, 2) for m, s in zip(
        rows["regret_per_episode_mean"], rows["regret_per_episode_std"])]
    out["Published regret"] = [f"{v:,.1f}" if v == v and v is not None else "–"
                               for v in rows["published_regret"]]
    out["Published / episode"] = [f"{v:,.2f}" if v == v and v is not None else "–"
                                  for v in rows["published_per_episode"]]
    return out


def missing_runs(store: RunStore, params_dir: str | Path | None = None) -> pd.DataFrame:
    """What the report lacks: table rows with no run, figures with fewer than two curves,
    params files (params/<algo>/<env>/<name>.yaml) without a finished run, and run folders
    left out (stray or unreadable)."""
    out = []
    runs = store.runs
    for t, spec in SEED_TABLES.items():
        have = set(int(r) for r in runs.loc[runs["table"] == t, "row"].dropna())
        for r in range(1, spec.n_rows + 1):
            if r not in have:
                out.append({"what": f"Table {t}, row {r}", "detail": f"no run has table: {t}, "
                            f"row: {r} ({spec.algorithm}, {spec.env}, {spec.variant})"})
    for f in SEED_FIGURES:
        n = len(figure_runs(store, f))
        if n < 2:
            out.append({"what": f"Figure {f}", "detail": f"{n} run(s) found, two variants needed"})
    if params_dir is not None and Path(params_dir).is_dir():
        pdir = Path(params_dir)
        for y in sorted(pdir.rglob("*.yaml")):
            rel = y.relative_to(pdir)
            if rel.parts[0] == "profiles" or len(rel.parts) < 3:
                continue
            run_dir = store.root / rel.with_suffix("")
            if not (run_dir / "meta.json").is_file():
                out.append({"what": f"params/{rel.as_posix()}",
                            "detail": f"no finished run in {run_dir}"})
    for run_id, why in store.skipped.items():
        out.append({"what": f"run folder {run_id}", "detail": f"left out: {why}"})
    return pd.DataFrame(out, columns=["what", "detail"])


def evaluation_table(store: RunStore) -> pd.DataFrame:
    """Greedy evaluation of the trained agents, one row per run with evaluation.csv (but
    the ablations, which have their own tables): evaluation return mean over seeds [95%
    CI] beside the training return over the last 100 episodes [95% CI]."""
    rows = []
    r = store.runs.loc[study_runs(store)].sort_values(["algorithm", "env", "table", "row", "figure", "run_id"], na_position="last")
    for run_id, row in r.iterrows():
        ev = store.evaluation.get(run_id)
        if ev is None or ev.empty:
            continue
        cfg = store.config(run_id)
        how = ("greedy" if cfg.get("algorithm") == "dqn"
               else "sampled policy" if cfg.get("eval_sample") else "policy's mode")
        per_seed = evaluation_means(ev).to_numpy()
        train = final_returns(store.matrix(run_id), 100).mean(axis=1)
        rows.append({
            "run": run_id,
            "table": (f"{int(row['table'])}.{int(row['row'])}" if row["table"] == row["table"]
                      and row["table"] is not None else "–"),
            "seeds": int(row["n_seeds"]), "episodes per seed": int(ev.groupby("seed").size().max()),
            "acting": how,
            "evaluation return [95% CI]": interval_text(mean_ci(per_seed)),
            "training, last 100 episodes [95% CI]": interval_text(mean_ci(train)),
        })
    return pd.DataFrame(rows, columns=["run", "table", "seeds", "episodes per seed", "acting",
                                       "evaluation return [95% CI]",
                                       "training, last 100 episodes [95% CI]"])
