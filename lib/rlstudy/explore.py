"""Every finished run as tidy frames, for exploring the study: no torch, no report.

:func:`load_results` reads each run folder (meta.json, returns.csv, evaluation.csv) under a
runs root once and gives a :class:`Results` of three frames:

- ``episodes``: one row per (run, seed, episode): run, series, algorithm, env, table_row,
  the config fields that differ between the runs loaded, seed, episode, return, length;
- ``seeds``: one row per (run, seed): regret, regret per episode, learned (the report's
  never-learn rule, :func:`never_learned`), the greedy evaluation's mean return;
- ``runs``: one row per run: where it comes from (series, table row, params file), its
  budget, the published regret and its config's differing fields.

A run's **series** is ``study`` (a params file of the original's tables or figures),
``replica`` (or another variant's name: the study's files under the variant's fields),
``ablation`` (``params/ablations/``) or ``own`` (any other params file: a user's own). A
user's own run is set beside the table row it resembles (:func:`nearest_row`: same algorithm
and env, the fewest differing fields): ``runs.resembles`` and ``runs.differs``.

:meth:`Results.select` picks runs by glob over run ids (``"replica/*"``,
``"ablations/target-sync/*"``), by table row (``"T1.*"``, ``"T3.2"``: the study's run and the
replica's), by params file (``"params/dqn/cartpole/x.yaml"``) or by column value
(``env="Acrobot-v1"``). Nothing here writes a file.
"""

from __future__ import annotations

import fnmatch
import json
import logging
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from rlstudy import layout
from rlstudy.metrics import never_learned

__all__ = ["SERIES", "BOOKKEEPING", "Results", "load_results", "never_learned", "differences",
           "nearest_row", "series_of", "table_row"]

log = logging.getLogger(__name__)

#: The series a run belongs to (a variant other than the replica is named by its own name).
SERIES = ("study", "replica", "ablation", "own")
#: Config fields that say where a run belongs or how it is reported, not how it trains: they
#: are never counted as a difference between two runs.
BOOKKEEPING = frozenset({"algorithm", "env", "seeds", "label", "table", "row", "figure",
                         "published_regret", "results_from", "device", "eval_episodes",
                         "eval_sample", "optimal_return"})
_RETURN_DTYPES = {"seed": "int64", "episode": "int64", "return": "float64", "length": "int64"}


def table_row(config: Mapping[str, Any]) -> str | None:
    """'T1.3' for a config with table 1 and row 3, else None."""
    t, r = config.get("table"), config.get("row")
    return f"T{int(t)}.{int(r)}" if t is not None and r is not None else None


def series_of(run_id: str, meta: Mapping[str, Any]) -> str:
    """The series of a run (see the module docstring) from its run id and meta.json."""
    variant = (meta.get("inputs") or {}).get("variant")
    if isinstance(variant, str):
        return variant
    if run_id.startswith("ablations/"):
        return "ablation"
    cfg = meta.get("config", {})
    name = run_id.rsplit("/", 1)[-1]
    if cfg.get("table") is not None or cfg.get("figure") is not None or \
            fnmatch.fnmatch(name, "fig[0-9]*-*") or layout.study_extra(run_id):
        return "study"
    return "own"


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, (list, tuple)) or isinstance(b, (list, tuple)):
        return list(a or []) == list(b or [])
    if isinstance(a, float) and isinstance(b, float) and np.isnan(a) and np.isnan(b):
        return True
    return bool(a == b)


def differences(a: Mapping[str, Any], b: Mapping[str, Any],
                ignore: Iterable[str] = BOOKKEEPING) -> dict[str, tuple[Any, Any]]:
    """{field: (a's value, b's value)} of the training fields in which two configs differ
    (a field missing on one side counts as None), sorted by field name."""
    skip = set(ignore)
    keys = sorted((set(a) | set(b)) - skip)
    return {k: (a.get(k), b.get(k)) for k in keys if not _same(a.get(k), b.get(k))}


def nearest_row(config: Mapping[str, Any], rows: Mapping[str, Mapping[str, Any]]
                ) -> tuple[str, dict[str, tuple[Any, Any]]] | None:
    """The candidate (id -> config; e.g. the study's table rows) that ``config`` resembles
    most: same algorithm and env, the fewest differing fields (:func:`differences`; ties:
    the first id in sorted order), with those differences; None when no candidate has its
    algorithm and env."""
    best: tuple[int, str, dict[str, tuple[Any, Any]]] | None = None
    for rid in sorted(rows):
        other = rows[rid]
        if other.get("algorithm") != config.get("algorithm") or \
                other.get("env") != config.get("env"):
            continue
        diff = differences(config, other)
        if best is None or len(diff) < best[0]:
            best = (len(diff), rid, diff)
    return None if best is None else (best[1], best[2])


def _differing_fields(configs: Iterable[Mapping[str, Any]]) -> list[str]:
    """The training fields whose value is not the same in every config (sorted)."""
    configs = list(configs)
    keys = sorted(set().union(*configs) - BOOKKEEPING) if configs else []
    out = []
    for k in keys:
        values = [c.get(k) for c in configs]
        if any(not _same(values[0], v) for v in values[1:]):
            out.append(k)
    return out


def _column(values: list[Any]) -> pd.Series:
    """One per-run column: numbers stay numbers (None -> NaN), anything else a category."""
    s = pd.Series(values, dtype="object")
    nums = [v for v in values if v is not None]
    if nums and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in nums):
        return pd.to_numeric(s)
    return s.map(lambda v: None if v is None else str(v) if isinstance(v, (list, tuple))
                 else v).astype("category")


@dataclass(frozen=True)
class Results:
    """All finished runs under ``root`` as tidy frames (see the module docstring).

    ``fields``: the config fields that differ between the runs (columns of ``runs`` and
    ``episodes``); ``skipped``: run folders that could not be read, and why."""

    root: Path
    runs: pd.DataFrame
    seeds: pd.DataFrame
    episodes: pd.DataFrame
    fields: tuple[str, ...] = ()
    skipped: dict[str, str] = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.runs)

    def __repr__(self) -> str:
        counts = self.runs["series"].value_counts().to_dict() if len(self.runs) else {}
        parts = ", ".join(f"{n} {s}" for s, n in counts.items())
        return (f"Results({len(self.runs)} runs from {self.root}"
                f"{': ' + parts if parts else ''}; {len(self.episodes):,} episodes)")

    def select(self, *patterns: str, **equals: Any) -> Results:
        """The runs matching any of ``patterns`` (all runs when none is given) and every
        ``column=value`` of ``equals`` (a list: any of its values). A pattern is a table row
        (``"T1.*"``, ``"T3.2"``), a params file (``"params/....yaml"``, relative to the
        project root) or a glob over run ids (``"replica/*"``, ``"*softmax*"``)."""
        runs = self.runs
        keep = pd.Series(not patterns, index=runs.index)
        for pattern in patterns:
            keep |= self._matches(pattern)
        for column, value in equals.items():
            if column not in runs.columns:
                raise KeyError(f"no column {column!r}; columns: {', '.join(runs.columns)}")
            values = value if isinstance(value, (list, tuple, set)) else [value]
            keep &= runs[column].isin(list(values))
        chosen = list(runs.loc[keep, "run"])
        return replace(self, runs=self.runs[self.runs["run"].isin(chosen)],
                       seeds=self.seeds[self.seeds["run"].isin(chosen)],
                       episodes=self.episodes[self.episodes["run"].isin(chosen)])

    def _matches(self, pattern: str) -> pd.Series:
        runs = self.runs
        if pattern.endswith((".yaml", ".yml")):
            want = layout.relative_path(layout.resolve(pattern), layout.project_root())
            return (runs["params_file"] == want) & (runs["variant"].isna())
        if pattern[:1] == "T" and pattern[1:2].isdigit():
            rows = runs["table_row"].astype("object").fillna("")
            return rows.map(lambda r: bool(r) and fnmatch.fnmatchcase(r, pattern))
        return runs["run"].map(lambda r: fnmatch.fnmatchcase(r, pattern))

    def curves(self, label: str = "run") -> dict[str, pd.DataFrame]:
        """{the run's ``label`` column (run id, 'label', 'table_row', ...): its returns
        (seed, episode, return, length)}, in ``runs`` order: what
        :func:`rlstudy.plots.plot_learning_curves` draws."""
        by_run = dict(tuple(self.episodes.groupby("run", observed=True, sort=False)))
        out = {}
        for _, r in self.runs.iterrows():
            if r["run"] in by_run:
                name = r[label] if isinstance(r[label], str) and r[label] else r["run"]
                key = name if name not in out else f"{name} ({r['run']})"
                out[key] = by_run[r["run"]][["seed", "episode", "return", "length"]]
        return out

    def beside(self) -> pd.DataFrame:
        """One row per table row among the runs: each series' regret (mean and std over
        seeds, seeds) and the published regret, for ours beside the replica beside the
        original."""
        rows = self.runs[self.runs["table_row"].notna()]
        if rows.empty:
            return pd.DataFrame()
        wide = rows.pivot_table(index="table_row", columns="series", observed=True,
                                values=["regret_mean", "regret_std", "n_seeds"],
                                aggfunc="first")
        wide.columns = [f"{series} {what.replace('_', ' ')}" for what, series in wide.columns]
        wide = wide[sorted(wide.columns, key=lambda c: (c.split(" ")[0] != "study", c))]
        published = rows.groupby("table_row", observed=True)["published_regret"].first()
        wide["published regret"] = published
        order = sorted(wide.index, key=lambda s: tuple(int(x) for x in s[1:].split(".")))
        return wide.loc[order]

    def never_learned(self) -> pd.DataFrame:
        """The seeds that never learn (the report's rule), one row per (run, seed)."""
        return self.seeds[~self.seeds["learned"]].reset_index(drop=True)

    def regrets(self, run: str, episodes: int | None = None) -> np.ndarray:
        """Per-seed regret of one run, sorted by seed: [S]; over its first ``episodes``
        episodes only when given (to compare runs of different lengths)."""
        if episodes is None:
            s = self.seeds[self.seeds["run"] == run].sort_values("seed")
            if s.empty:
                raise KeyError(f"no run {run!r} among these results")
            return s["regret"].to_numpy(np.float64)
        e = self.episodes[(self.episodes["run"] == run) & (self.episodes["episode"] < episodes)]
        if e.empty:
            raise KeyError(f"no run {run!r} among these results")
        optimal = float(self.runs.loc[self.runs["run"] == run, "optimal_return"].iloc[0])
        return (optimal - e["return"]).groupby(e["seed"]).sum().sort_index().to_numpy()

    def groups(self, column: str) -> list[tuple[Any, Results]]:
        """[(value, the runs with that value of ``column``)], e.g. one per env to draw each
        env's curves on its own axes."""
        values = self.runs[column].dropna().unique()
        return [(v, self.select(**{column: v})) for v in sorted(values, key=str)]

    def return_limits(self) -> tuple[float, float] | None:
        """(worst, best) episodic return the runs can have when they share one env (with
        one unit of reward per step: optimal - max_steps to optimal), else None: where
        learning-curve bands are cut."""
        if self.runs.empty or self.runs["env"].nunique() != 1:
            return None
        best = float(self.runs["optimal_return"].max())
        return float((self.runs["optimal_return"] - self.runs["max_steps"]).min()), best


def _read_run(folder: Path) -> tuple[dict[str, Any], pd.DataFrame, pd.DataFrame | None]:
    meta = json.loads((folder / "meta.json").read_text())
    returns = pd.read_csv(folder / "returns.csv", usecols=list(_RETURN_DTYPES),
                          dtype=_RETURN_DTYPES)
    ev_path = folder / "evaluation.csv"
    evaluation = pd.read_csv(ev_path, usecols=["seed", "return"]) if ev_path.is_file() else None
    return meta, returns, evaluation


def _seed_rows(run: str, cfg: Mapping[str, Any], returns: pd.DataFrame,
               evaluation: pd.DataFrame | None) -> pd.DataFrame:
    optimal = float(cfg["optimal_return"])
    worst = optimal - float(cfg.get("max_steps") or 500)
    seed = returns["seed"].to_numpy()
    ret = returns["return"].to_numpy(np.float64)
    ids, where, n = np.unique(seed, return_inverse=True, return_counts=True)
    regret = np.bincount(where, weights=optimal - ret, minlength=ids.size)
    if n.min() == n.max():  # every seed the same episodes: one [S, E] matrix
        order = np.lexsort((returns["episode"].to_numpy(), seed))
        matrix = ret[order].reshape(ids.size, int(n[0]))
    else:
        wide = returns.pivot(index="seed", columns="episode", values="return").sort_index()
        matrix = wide.fillna(worst).to_numpy(np.float64)
    out = pd.DataFrame({"run": run, "seed": ids, "episodes": n, "regret": regret,
                        "regret_per_episode": regret / n,
                        "learned": ~never_learned(matrix, worst, optimal)})
    ev = (evaluation.groupby("seed")["return"].mean() if evaluation is not None
          else pd.Series(dtype=float))
    out["evaluation_return"] = out["seed"].map(ev).astype(float)
    return out


def load_results(root: str | Path = "reports/runs") -> Results:
    """Every finished run (a folder holding meta.json and returns.csv) under ``root``
    (relative: to the project root, :func:`rlstudy.layout.project_root`) as a
    :class:`Results`. A folder that cannot be read is left out and named in ``skipped``.
    The 92 committed runs load in about a second."""
    base = layout.resolve(root)
    folders = sorted(p.parent for p in base.rglob("meta.json")
                     if (p.parent / "returns.csv").is_file()) if base.is_dir() else []
    metas, frames, seed_frames, skipped = [], [], [], {}
    for folder in folders:
        run = folder.relative_to(base).as_posix()
        try:
            meta, returns, evaluation = _read_run(folder)
            seed_frames.append(_seed_rows(run, meta["config"], returns, evaluation))
        except (OSError, ValueError, KeyError, TypeError) as err:
            skipped[run] = f"unreadable ({type(err).__name__}: {err})"
            log.warning("skipping run %s: %s", run, skipped[run])
            continue
        metas.append((run, meta))
        frames.append(returns)
    return _assemble(base, metas, frames, seed_frames, skipped)


def _assemble(base: Path, metas: list[tuple[str, dict[str, Any]]], frames: list[pd.DataFrame],
              seed_frames: list[pd.DataFrame], skipped: dict[str, str]) -> Results:
    configs = {run: meta["config"] for run, meta in metas}
    fields = _differing_fields(configs.values())
    ids = [run for run, _ in metas]
    runs = pd.DataFrame({
        "run": ids,
        "series": [series_of(run, meta) for run, meta in metas],
        "variant": [(meta.get("inputs") or {}).get("variant") for _, meta in metas],
        "algorithm": [configs[r].get("algorithm") for r in ids],
        "env": [configs[r].get("env") for r in ids],
        "table_row": [table_row(configs[r]) for r in ids],
        "label": [configs[r].get("label") for r in ids],
        "params_file": [meta.get("params_file") for _, meta in metas],
        "episodes": [configs[r].get("episodes") for r in ids],
        "published_regret": [configs[r].get("published_regret") for r in ids],
        "optimal_return": [float(configs[r]["optimal_return"]) for r in ids],
        "max_steps": [float(configs[r].get("max_steps") or 500) for r in ids],
    })
    for col in ("series", "algorithm", "env", "table_row"):
        runs[col] = runs[col].astype("category")
    runs["published_regret"] = pd.to_numeric(runs["published_regret"])
    for f in fields:
        runs[f] = _column([configs[r].get(f) for r in ids])
    seeds = (pd.concat(seed_frames, ignore_index=True) if seed_frames else
             pd.DataFrame(columns=["run", "seed", "episodes", "regret", "regret_per_episode",
                                   "learned", "evaluation_return"]))
    per_run = seeds.groupby("run", sort=False).agg(
        n_seeds=("seed", "size"), regret_mean=("regret", "mean"),
        regret_std=("regret", "std"), regret_per_episode_mean=("regret_per_episode", "mean"),
        never_learned=("learned", lambda s: int((~s.astype(bool)).sum())),
        evaluation_mean=("evaluation_return", "mean"))
    runs = runs.join(per_run, on="run")
    _resemblance(runs, configs)
    codes = np.repeat(np.arange(len(ids)), [len(f) for f in frames])
    episodes = (pd.concat(frames, ignore_index=True) if frames else
                pd.DataFrame({c: pd.Series(dtype=t) for c, t in _RETURN_DTYPES.items()}))
    lead = {"run": pd.Categorical.from_codes(codes, categories=ids)}
    for col in ("series", "algorithm", "env", "table_row", *fields):
        per_run = runs[col]
        if isinstance(per_run.dtype, pd.CategoricalDtype):  # the run's code, repeated
            lead[col] = pd.Categorical.from_codes(per_run.cat.codes.to_numpy()[codes],
                                                  dtype=per_run.dtype)
        else:
            lead[col] = per_run.to_numpy()[codes]
    episodes = pd.concat([pd.DataFrame(lead), episodes[list(_RETURN_DTYPES)]], axis=1)
    meta_cols = ["series", "algorithm", "env", "table_row", "label"]
    seeds = seeds.merge(runs[["run", *meta_cols]], on="run", how="left")
    seeds = seeds[["run", *meta_cols, "seed", "episodes", "regret", "regret_per_episode",
                   "learned", "evaluation_return"]]
    seeds["run"] = pd.Categorical(seeds["run"], categories=ids)
    runs = runs.reset_index(drop=True)
    return Results(base, runs, seeds, episodes, tuple(fields), skipped)


def _resemblance(runs: pd.DataFrame, configs: Mapping[str, Mapping[str, Any]]) -> None:
    """``resembles`` (the study's table-row run) and ``differs`` ('field: ours vs its') for
    each of a user's own runs; None elsewhere."""
    rows = {r: configs[r] for r, s in zip(runs["run"], runs["series"])
            if s == "study" and table_row(configs[r]) is not None}
    resembles, differs = [], []
    for run, series in zip(runs["run"], runs["series"]):
        near = nearest_row(configs[run], rows) if series == "own" else None
        resembles.append(near[0] if near else None)
        differs.append("; ".join(f"{k}: {a} vs {b}" for k, (a, b) in near[1].items())
                       if near else None)
    runs["resembles"] = resembles
    runs["differs"] = differs
