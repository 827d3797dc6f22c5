"""The report: finished runs -> tidy tables, figure data and checked claims; and the
``report`` command that executes notebooks/report.ipynb and renders HTML and PDF.

Which run belongs where comes from each run's meta.json config: ``table`` and ``row`` place
it in one of the seed's Tables 1–8, ``figure`` in one of Figures 2–6 (a run may be in
both). No agent and no torch is imported here.
"""

from __future__ import annotations

import argparse
import html
import json
import logging
import math
import os
import re
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterable
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from rlstudy import claims as C
from rlstudy.envs import solved_threshold
from rlstudy.metrics import evaluation_means, mean_std, regret, regret_per_episode, returns_matrix
from rlstudy.results import load_evaluation, load_run, package_versions
from rlstudy.stats import final_returns, mean_ci
from rlstudy.layout import relative_path

__all__ = ["TableSpec", "FigureSpec", "SEED_TABLES", "SEED_FIGURES", "SECTIONS", "RunStore",
           "profile_paths", "convergence_window", "discover_runs", "load_runs", "variant_label", "table_rows",
           "format_table", "figure_runs", "figure_curves", "missing_runs", "method_settings",
           "equations", "timing_table", "provenance_table", "check_claims", "claims_table",
           "self_contained_html", "external_refs", "html_table", "caption_html", "tables_html",
           "figure_plot", "section_html", "bullets_html", "many_seed_runs", "many_seed_plot", "evaluation_table",
           "missing_html", "claims_html", "equation_html", "claims_summary", "method_text", "figure_caption",
           "figure_label", "build_report", "add_parser", "PRINT_CSS"]

log = logging.getLogger(__name__)


# --------------------------------------------------------------------------- the seed's layout

@dataclass(frozen=True)
class TableSpec:
    """One of the seed's hyper-parameter tables."""

    algorithm: str
    env: str
    variant: str  # "type 1" / "type 2" / "without baseline" / "with baseline"
    caption: str  # the seed's caption
    n_rows: int  # rows in the seed's table


@dataclass(frozen=True)
class FigureSpec:
    """One of the seed's learning-curve figures."""

    algorithm: str
    env: str
    caption: str  # the seed's caption, without the seed count
    default_rows: tuple[tuple[int, int], ...] = ()  # (table, row) runs if no run names it


SEED_TABLES: dict[int, TableSpec] = {
    1: TableSpec("dqn", "CartPole-v1", "type 1", "Configurations for Type 1 on CartPole", 4),
    2: TableSpec("dqn", "CartPole-v1", "type 2", "Configurations for Type 2 on CartPole", 4),
    3: TableSpec("dqn", "Acrobot-v1", "type 1", "Configurations for Type 1 on Acrobot", 3),
    4: TableSpec("dqn", "Acrobot-v1", "type 2", "Configurations for Type 2 on Acrobot", 3),
    5: TableSpec("reinforce", "CartPole-v1", "without baseline",
                 "Configurations for the without-baseline variant on CartPole", 2),
    6: TableSpec("reinforce", "CartPole-v1", "with baseline",
                 "Configurations for the with-baseline variant on CartPole", 5),
    7: TableSpec("reinforce", "Acrobot-v1", "without baseline",
                 "Configurations for the without-baseline variant on Acrobot", 2),
    8: TableSpec("reinforce", "Acrobot-v1", "with baseline",
                 "Configurations for the with-baseline variant on Acrobot", 4),
}

SEED_FIGURES: dict[int, FigureSpec] = {
    2: FigureSpec("dqn", "CartPole-v1", "Episodic return against episode for both types on "
                  "CartPole-v1, Dueling DQN", ((1, 1), (2, 1))),
    3: FigureSpec("dqn", "Acrobot-v1", "Episodic return against episode for both types on "
                  "Acrobot-v1, Dueling DQN", ((3, 1), (4, 1))),
    4: FigureSpec("dqn", "Acrobot-v1", "Episodic return against episode for both types on "
                  "Acrobot-v1, Dueling DQN, with more seeds"),
    5: FigureSpec("reinforce", "CartPole-v1", "Episodic return against episode for both "
                  "variants on CartPole-v1, REINFORCE", ((5, 2), (6, 5))),
    6: FigureSpec("reinforce", "Acrobot-v1", "Episodic return against episode for both "
                  "variants on Acrobot-v1, REINFORCE", ((7, 2), (8, 4))),
}

def seed_episodes(table: int, row: int) -> int:
    """Episodes the seed ran for one of its table rows: DQN CartPole 500, DQN Acrobot 1000;
    REINFORCE 500 for the last row of each table, 1000 for the others."""
    spec = SEED_TABLES[table]
    if spec.algorithm == "dqn":
        return 500 if spec.env == "CartPole-v1" else 1000
    return 500 if row == spec.n_rows else 1000


SEED_SOLVED = C.SEED_SOLVED  # the seed's own criterion (claims.py), gymnasium's beside it

# the seed's order: (section title, algorithm, env, tables, figures)
SECTIONS: list[tuple[str, str, str, tuple[int, ...], tuple[int, ...]]] = [
    ("Dueling DQN on CartPole-v1", "dqn", "CartPole-v1", (1, 2), (2,)),
    ("Dueling DQN on Acrobot-v1", "dqn", "Acrobot-v1", (3, 4), (3, 4)),
    ("REINFORCE on CartPole-v1", "reinforce", "CartPole-v1", (5, 6), (5,)),
    ("REINFORCE on Acrobot-v1", "reinforce", "Acrobot-v1", (7, 8), (6,)),
]


# --------------------------------------------------------------------------- finding runs

def profile_paths(profile: str, reports: str | Path = "reports") -> tuple[Path, Path]:
    """(runs root, output dir) of a profile: full -> reports/runs, reports;
    other -> reports/profiles/<profile>/runs, reports/profiles/<profile>."""
    reports = Path(reports)
    out = reports if profile == "full" else reports / "profiles" / profile
    return out / "runs", out


def discover_runs(runs_root: str | Path) -> list[Path]:
    """Every finished run directory (one holding meta.json) under ``runs_root``, sorted."""
    root = Path(runs_root)
    if not root.is_dir():
        return []
    return sorted(p.parent for p in root.rglob("meta.json") if (p.parent / "returns.csv").is_file())


def variant_label(config: dict[str, Any]) -> str:
    """'type 1 (mean)' / 'type 2 (max)' for DQN, 'with/without baseline' for REINFORCE."""
    if config.get("algorithm") == "dqn":
        return "type 1 (mean)" if config.get("aggregation", "mean") == "mean" else "type 2 (max)"
    return "with baseline" if config.get("baseline") else "without baseline"


def _variant_key(config: dict[str, Any]) -> int:
    """Sort key: type 1 before type 2, without baseline before with."""
    if config.get("algorithm") == "dqn":
        return 0 if config.get("aggregation", "mean") == "mean" else 1
    return 1 if config.get("baseline") else 0


@dataclass
class RunStore:
    """All finished runs of a profile: ``runs`` one row per run (index run_id), and each
    run's tidy ``returns`` (seed, episode, return, ...) and ``meta``, keyed by run_id."""

    root: Path
    runs: pd.DataFrame
    returns: dict[str, pd.DataFrame]
    meta: dict[str, dict[str, Any]]
    skipped: dict[str, str] = field(default_factory=dict)  # run folder -> why it was left out
    evaluation: dict[str, pd.DataFrame] = field(default_factory=dict)  # run_id -> evaluation.csv

    def matrix(self, run_id: str) -> np.ndarray:
        """Returns of one run as [seeds, episodes]."""
        return returns_matrix(self.returns[run_id])[1]

    def config(self, run_id: str) -> dict[str, Any]:
        return self.meta[run_id]["config"]

    def seed_regrets(self, run_id: str) -> np.ndarray:
        """Per-seed regret of one run: [S], sorted by seed."""
        return np.asarray(self.runs.loc[run_id, "seed_regrets"], np.float64)


_RUN_FIELDS = ["algorithm", "env", "table", "row", "figure", "label", "episodes", "policy",
               "temperature", "epsilon", "epsilon_min", "epsilon_decay", "learning_rate",
               "aggregation", "baseline", "policy_hidden", "critic_hidden",
               "critic_learning_rate", "optimal_return", "published_regret"]


def _stray(run_id: str, meta: dict[str, Any]) -> str | None:
    """Why a run folder is not the run of its params file (None if it is): a scratch run of
    a notebook, or a folder left behind by a renamed params file."""
    params_file = meta.get("params_file")
    if not params_file or params_file == "synthetic":
        return None
    expected = Path(params_file).with_suffix("").as_posix()
    expected = expected[len("params/"):] if expected.startswith("params/") else expected
    if expected != run_id:
        return f"it was trained from {params_file}, whose run folder is {expected}"
    return None


def load_runs(runs_root: str | Path) -> RunStore:
    """Read every finished run under ``runs_root`` into a :class:`RunStore`.

    A folder that is not the run of its params file, or that cannot be read, is left out
    with a warning and listed in ``RunStore.skipped``.
    """
    root = Path(runs_root)
    rows, returns, metas, skipped, evaluations = [], {}, {}, {}, {}
    for d in discover_runs(root):
        run_id = d.relative_to(root).as_posix()
        try:
            ret, meta = load_run(d)
            ev = load_evaluation(d)
            cfg = meta["config"]
            optimal = cfg["optimal_return"]
            r = regret(ret, optimal)
            rpe = regret_per_episode(ret, optimal)
        except (OSError, ValueError, KeyError, TypeError) as err:
            skipped[run_id] = f"unreadable ({type(err).__name__}: {err})"
            log.warning("skipping run %s: %s", run_id, skipped[run_id])
            continue
        why = _stray(run_id, meta)
        if why:
            skipped[run_id] = why
            log.warning("skipping run %s: %s", run_id, why)
            continue
        rm, rs = mean_std(r)
        pm, ps = mean_std(rpe)
        row = {"run_id": run_id, "path": str(d), "name": d.name}
        row.update({k: cfg.get(k) for k in _RUN_FIELDS})
        n_ep = int(ret.groupby("seed")["episode"].count().max())
        source = meta.get("results_from") or {}
        wall = meta.get("wall_time_s")
        per_seed_episode = (float(wall) / (ret["seed"].nunique() * n_ep) if wall else None)
        if source.get("wall_time_s"):  # seeds taken from a wider run: time them there
            n_src = len(source.get("seeds") or []) or ret["seed"].nunique()
            per_seed_episode = float(source["wall_time_s"]) / (n_src * n_ep)
        row.update({
            "variant": variant_label(cfg), "variant_key": _variant_key(cfg),
            "n_seeds": int(ret["seed"].nunique()), "episodes_run": n_ep,
            "regret_mean": rm, "regret_std": rs, "seed_regrets": r.to_numpy(),
            "regret_per_episode_mean": pm, "regret_per_episode_std": ps,
            "wall_time_s": wall, "seed_steps": meta.get("seed_steps"),
            "time_per_seed_episode_s": per_seed_episode,
            "results_from": (Path(source["params_file"]).stem if source.get("params_file")
                             else None),
            "device": meta.get("device"), "git_commit": meta.get("git_commit"),
            "finished_at": meta.get("finished_at"), "config_hash": meta.get("config_hash"),
        })
        rows.append(row)
        returns[run_id] = ret
        metas[run_id] = meta
        if ev is not None:
            evaluations[run_id] = ev
    runs = pd.DataFrame(rows, columns=["run_id", "path", "name", *_RUN_FIELDS, "variant",
                                       "variant_key", "n_seeds", "episodes_run", "regret_mean",
                                       "regret_std", "seed_regrets", "regret_per_episode_mean",
                                       "regret_per_episode_std", "wall_time_s", "seed_steps",
                                       "time_per_seed_episode_s", "results_from",
                                       "device", "git_commit", "finished_at", "config_hash"])
    runs.index = pd.Index(runs["run_id"].to_numpy(), name=None)
    return RunStore(root, runs, returns, metas, skipped, evaluations)


# --------------------------------------------------------------------------- tables

def _table_runs(store: RunStore, table: int) -> pd.DataFrame:
    """The runs of one table, one per row (duplicates: the one with fewest seeds), by row."""
    runs = store.runs
    t = runs[runs["table"] == table]
    if t.empty:
        return t
    t = t.sort_values(["row", "n_seeds", "run_id"])
    dup = t["row"].duplicated(keep="first")
    if dup.any():
        log.warning("table %s: several runs for rows %s; using the one with fewest seeds",
                    table, sorted(t.loc[dup, "row"].unique()))
    return t[~dup]


def table_rows(store: RunStore, table: int) -> pd.DataFrame:
    """Numbers of one table, one row per run: configuration, our regret (mean, std over
    seeds), regret per episode, the seed's published regret and published per episode."""
    t = _table_runs(store, table).copy()
    if t.empty:
        return t
    t["published_per_episode"] = t["published_regret"] / [
        seed_episodes(table, int(r)) for r in t["row"]]
    return t.reset_index(drop=True)


def _num(x: Any) -> str:
    if x is None or (isinstance(x, float) and not np.isfinite(x)):
        return "–"
    if isinstance(x, (int, np.integer)):
        return f"{x:d}"
    x = float(x)
    if x != 0 and (abs(x) < 1e-2 or abs(x) >= 1e5):
        return f"{x:.2e}".replace("e-0", "e-").replace("e+0", "e")
    return f"{x:g}"


def _pm(m: float, s: float, digits: int = 1) -> str:
    return f"{m:,.{digits}f} ± {s:,.{digits}f}"


def format_table(rows: pd.DataFrame, table: int) -> pd.DataFrame:
    """The display form of :func:`table_rows`: strings, the seed's columns first."""
    spec = SEED_TABLES[table]
    out = pd.DataFrame({"Row": rows["row"].astype(int)})
    if spec.algorithm == "dqn":
        eps = rows["policy"] == "epsilon_greedy"
        out["Policy"] = np.where(eps, "epsilon-greedy", "softmax")
        out["Epsilon / tau"] = [_num(e if g else t) for e, t, g in
                                zip(rows["epsilon"], rows["temperature"], eps)]
        out["Epsilon min"] = [_num(v) if g else "–" for v, g in zip(rows["epsilon_min"], eps)]
        out["Epsilon decay"] = [_num(v) if g else "–" for v, g in zip(rows["epsilon_decay"], eps)]
        out["Learning rate"] = rows["learning_rate"].map(_num)
    else:
        out["Policy hidden"] = rows["policy_hidden"].map(_num)
        out["Policy learning rate"] = rows["learning_rate"].map(_num)
        if spec.variant == "with baseline":
            out["Critic hidden"] = rows["critic_hidden"].map(_num)
            out["Critic learning rate"] = rows["critic_learning_rate"].map(_num)
    out["Episodes"] = rows["episodes_run"].astype(int)
    out["Seeds"] = rows["n_seeds"].astype(int)
    out["Our regret (mean ± std)"] = [_pm(m, s) for m, s in
                                      zip(rows["regret_mean"], rows["regret_std"])]
    out["95% CI of the mean"] = [C.bounds_text(mean_ci(r)) for r in rows["seed_regrets"]]
    out["Our regret / episode"] = [_pm(m, s, 2) for m, s in zip(
        rows["regret_per_episode_mean"], rows["regret_per_episode_std"])]
    out["Published regret"] = [f"{v:,.1f}" if v == v and v is not None else "–"
                               for v in rows["published_regret"]]
    out["Published / episode"] = [f"{v:,.2f}" if v == v and v is not None else "–"
                                  for v in rows["published_per_episode"]]
    return out


# --------------------------------------------------------------------------- figures

def figure_runs(store: RunStore, figure: int) -> pd.DataFrame:
    """The runs drawn in one figure: those whose config.figure equals it; if none, the
    seed's (table, row) pairs for it. Ordered type 1 / without baseline first."""
    runs = store.runs
    f = runs[runs["figure"] == figure]
    if f.empty:
        spec = SEED_FIGURES[figure]
        picks = [_table_runs(store, t).query("row == @r") for t, r in spec.default_rows]
        picks = [p for p in picks if not p.empty]
        f = pd.concat(picks) if picks else runs.iloc[0:0]
    return f.sort_values(["variant_key", "run_id"])


def figure_label(row: pd.Series) -> str:
    """The curve's legend label: config.label, else the variant."""
    return row["label"] if isinstance(row["label"], str) and row["label"] else row["variant"]


def figure_curves(store: RunStore, figure: int) -> dict[str, pd.DataFrame]:
    """label -> tidy returns of every run in one figure (for plots.plot_learning_curves)."""
    out: dict[str, pd.DataFrame] = {}
    for run_id, row in figure_runs(store, figure).iterrows():
        label = figure_label(row)
        if label in out:
            label = f"{label} [{row['name']}]"
        out[label] = store.returns[run_id]
    return out


def figure_caption(store: RunStore, figure: int) -> str:
    """'Figure N: <seed caption>, mean over S seeds, band ±1 std.' with S from the data."""
    runs = figure_runs(store, figure)
    seeds = sorted(set(int(s) for s in runs["n_seeds"])) if not runs.empty else []
    s = " / ".join(str(x) for x in seeds) if seeds else "no"
    return (f"Figure {figure}: {SEED_FIGURES[figure].caption}; mean over {s} seeds, "
            f"shaded band ±1 std across seeds.")


# --------------------------------------------------------------------------- missing runs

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


# --------------------------------------------------------------------------- method

_DQN_SETTINGS = [("gamma", "discount factor γ"), ("max_steps", "steps per episode (cap)"),
                 ("shared_hidden", "shared layer width (ReLU)"),
                 ("value_hidden", "value stream width (ReLU)"),
                 ("advantage_hidden", "advantage stream width (ReLU)"),
                 ("buffer_size", "replay buffer size"), ("batch_size", "batch size"),
                 ("target_update", "target network update"),
                 ("target_update_every", "gradient steps between target copies"),
                 ("polyak_tau", "Polyak rate (if polyak)"),
                 ("aggregation_scope", "aggregation over"), ("target_sync", "target sync counted in")]
_REINFORCE_SETTINGS = [("gamma", "discount factor γ"), ("max_steps", "steps per episode (cap)"),
                       ("policy_hidden", "policy hidden width (ReLU)"),
                       ("critic_hidden", "critic hidden width (ReLU, with baseline)"),
                       ("critic_target", "critic target"), ("critic_trained", "critic trained"),
                       ("normalize", "weights standardised per episode")]


def _study_runs(store: RunStore) -> list[str]:
    """Run ids of the study itself: every run but the ablations (which change its settings)."""
    return [i for i in store.runs.index if not str(i).startswith("ablations/")]


def method_settings(store: RunStore, algorithm: str) -> pd.DataFrame:
    """The settings of every run of ``algorithm`` (but the ablations), as read from the
    configs: one row per setting with its value(s) over runs (several values are listed,
    with run counts)."""
    fields = _DQN_SETTINGS if algorithm == "dqn" else _REINFORCE_SETTINGS
    cfgs = [store.config(i) for i in _study_runs(store) if store.config(i).get("algorithm") ==
            algorithm]
    if algorithm == "reinforce":
        with_b = [c for c in cfgs if c.get("baseline")]
    rows = []
    for key, desc in fields:
        pool = with_b if algorithm == "reinforce" and key in ("critic_hidden", "critic_target",
                                                               "critic_trained") else cfgs
        vals = pd.Series([json.dumps(c.get(key)) if not isinstance(c.get(key), str)
                          else c.get(key) for c in pool if key in c], dtype=object)
        if vals.empty:
            continue
        counts = vals.value_counts()
        text = ", ".join(v if len(counts) == 1 else f"{v} ({n} runs)" for v, n in counts.items())
        rows.append({"setting": desc, "field": key, "value": text})
    return pd.DataFrame(rows, columns=["setting", "field", "value"])


_EQUATIONS = {
    ("dqn", "mean"): ("Type 1 (mean)", r"Q(s,a) = V(s) + \left(A(s,a) - \frac{1}{|\mathcal{A}|}"
                      r"\sum_{a'}\, A(s,a')\right)"),
    ("dqn", "max"): ("Type 2 (max)", r"Q(s,a) = V(s) + \left(A(s,a) - \max_{a'}\, A(s,a')\right)"),
    ("reinforce", False): ("Without baseline", r"\theta \leftarrow \theta + \alpha\, G_t\, "
                           r"\nabla_\theta \ln \pi(A_t \mid S_t, \theta)"),
    ("reinforce", True): ("With baseline", r"\theta \leftarrow \theta + \alpha\, (G_t - "
                          r"V(S_t; \phi))\, \nabla_\theta \ln \pi(A_t \mid S_t, \theta)"),
}


def equations(store: RunStore, algorithm: str) -> list[tuple[str, str]]:
    """(name, mathtext) of the update/aggregation equation of every variant present in the
    runs of ``algorithm`` (aggregation for DQN, baseline for REINFORCE), in the seed's order."""
    key = "aggregation" if algorithm == "dqn" else "baseline"
    present = {store.config(i).get(key) for i in _study_runs(store)
               if store.config(i).get("algorithm") == algorithm}
    order = ["mean", "max"] if algorithm == "dqn" else [False, True]
    return [_EQUATIONS[(algorithm, v)] for v in order if v in present]


# --------------------------------------------------------------------------- timing, provenance

def timing_table(store: RunStore) -> pd.DataFrame:
    """Wall time per run (all its seeds train at once, as one stack)."""
    r = store.runs.copy()
    if r.empty:
        return pd.DataFrame(columns=["run", "table", "figure", "seeds", "episodes", "device",
                                     "wall time (min)", "seed-steps", "seed-steps/s"])
    r = r.sort_values(["algorithm", "env", "table", "row", "figure", "run_id"],
                      na_position="last")
    return pd.DataFrame({
        "run": r["run_id"],
        "table": [f"{int(t)}.{int(w)}" if t == t and t is not None else "–"
                  for t, w in zip(r["table"], r["row"])],
        "figure": [str(int(f)) if f == f and f is not None else "–" for f in r["figure"]],
        "seeds": r["n_seeds"], "episodes": r["episodes_run"], "device": r["device"],
        "wall time (min)": [f"from {src}" if isinstance(src, str) else f"{w / 60:.2f}"
                            for w, src in zip(r["wall_time_s"].astype(float), r["results_from"])],
        "seed-steps": r["seed_steps"],
        "seed-steps/s": [None if isinstance(src, str) or not w else round(n / w)
                         for n, w, src in zip(r["seed_steps"].astype(float),
                                              r["wall_time_s"].astype(float), r["results_from"])],
    }).reset_index(drop=True)


def elapsed_s(metas: Iterable[dict[str, Any]]) -> float | None:
    """Seconds from the earliest run's start (its finish minus its training time) to the
    latest run's finish; None without timestamps. Counts no notebook start-up, so it reads
    a little under the sweep's own total."""
    spans = [(datetime.fromisoformat(m["finished_at"]), float(m.get("wall_time_s") or 0.0))
             for m in metas if m.get("finished_at")]
    if not spans:
        return None
    start = min(t.timestamp() - w for t, w in spans)
    return max(t.timestamp() for t, _ in spans) - start


def provenance_table(store: RunStore, profile: str) -> pd.DataFrame:
    """Where the numbers come from: commits, versions, machines, dates, profile, total time."""
    metas = list(store.meta.values())

    def uniq(values: Iterable[Any]) -> str:
        vals = sorted({json.dumps(v, sort_keys=True) if not isinstance(v, str) else v
                       for v in values if v is not None})
        return "; ".join(vals) if vals else "–"

    versions: dict[str, set[str]] = {}
    for m in metas:
        for k, v in (m.get("versions") or {}).items():
            versions.setdefault(k, set()).add(str(v))
    finished = sorted(m.get("finished_at") for m in metas if m.get("finished_at"))
    total = float(np.nansum([m.get("wall_time_s") or 0.0 for m in metas]))
    span = elapsed_s(metas)
    rows = [
        ("profile", profile),
        ("runs", str(len(metas))),
        ("training time summed over the runs (one core each)",
         f"{total / 60:,.1f} min ({total / 3600:,.2f} h)"),
        ("elapsed, first run's start to last run's finish",
         "–" if span is None else f"{span / 60:,.1f} min (runs trained side by side)"),
        ("runs finished", f"{finished[0]} … {finished[-1]}" if finished else "–"),
        ("git commit of the runs", uniq(m.get("git_commit") for m in metas)),
        ("machine of the runs", uniq(m.get("machine") for m in metas)),
        ("devices", uniq(m.get("device") for m in metas)),
    ]
    rows += [(f"version: {k} (runs)", "; ".join(sorted(v))) for k, v in sorted(versions.items())]
    rows += [("report built", datetime.now(timezone.utc).isoformat(timespec="seconds"))]
    rows += [(f"version: {k} (report)", v) for k, v in sorted(package_versions().items())
             if k in ("python", "rlstudy", "pandas", "matplotlib", "seaborn", "nbconvert",
                      "papermill", "weasyprint")]
    return pd.DataFrame(rows, columns=["item", "value"])


# --------------------------------------------------------------------------- claims

def _fig_pair(store: RunStore, figure: int) -> tuple[pd.Series, pd.Series] | None:
    """(type 1 / without-baseline run, type 2 / with-baseline run) of a figure, or None."""
    f = figure_runs(store, figure)
    a, b = f[f["variant_key"] == 0], f[f["variant_key"] == 1]
    if a.empty or b.empty:
        return None
    return a.iloc[0], b.iloc[0]


def _per_seed_episode_time(row: pd.Series) -> float:
    """Wall seconds per (seed, episode); a run derived from a wider one is timed there."""
    t = row["time_per_seed_episode_s"]
    return float(t) if t is not None and t == t else math.nan


def convergence_window(episodes: int) -> int:
    """Trailing window for 'converged': 100 episodes (gymnasium's), less for short runs."""
    return int(min(100, max(5, episodes // 5)))


def check_claims(store: RunStore) -> list[C.Claim]:
    """Every inference of the seed (sections 1.3 and 2.3), checked against ``store``."""
    out: list[C.Claim] = []
    for title, algo, env, tables, figures in SECTIONS:
        thr, gym = SEED_SOLVED[env], solved_threshold(env)  # the seed's criterion, gymnasium's
        fig = figures[0]
        pair = _fig_pair(store, fig)
        win = convergence_window(min(int(p["episodes_run"]) for p in pair)) if pair else 100
        miss = f"Figure {fig} lacks one of its two runs"
        t_a, t_b = tables
        rows = pd.concat([table_rows(store, t) for t in tables])
        if algo == "dqn":
            la, lb = "type 1", "type 2"
            text = (f"In general softmax has lower regret than epsilon-greedy "
                    f"(Tables {t_a}, {t_b}).")
            out.append(C.softmax_beats_epsilon(title, text, rows) if not rows.empty
                       else C.missing_claim(title, text, f"Tables {t_a} and {t_b} have no runs"))
            text = f"Both types vary about equally across seeds (Figure {fig})."
            out.append(C.similar_variance(title, text, store.matrix(pair[0].name),
                                          store.matrix(pair[1].name), la, lb)
                       if pair else C.missing_claim(title, text, miss))
            if env == "CartPole-v1":
                text = f"Type 1 converges sooner than type 2 (Figure {fig})."
                out.append(C.converges_sooner(title, text, store.matrix(pair[0].name),
                                              store.matrix(pair[1].name), la, lb, thr, win)
                           if pair else C.missing_claim(title, text, miss))
            text = f"Type 1 has lower regret than type 2 (Figure {fig} runs)."
            out.append(C.lower_regret(title, text, store.seed_regrets(pair[0].name),
                                      store.seed_regrets(pair[1].name), la, lb)
                       if pair else C.missing_claim(title, text, miss))
            text = f"Type 1 has lower regret than type 2 row for row (Tables {t_a}, {t_b})."
            out.append(_rowwise_regret(store, title, text, t_a, t_b, la, lb))
            text = (f"Both types solve {env} (the seed's criterion: mean of the last 100 "
                    f"episodes ≥ {thr:g}; gymnasium's threshold {gym:g} is given beside it).")
            if pair:
                out.append(C.solved(title, text, {la: store.matrix(pair[0].name),
                                                   lb: store.matrix(pair[1].name)}, thr,
                                    also=gym if gym != thr else None))
            else:
                out.append(C.missing_claim(title, text, miss))
            text = "Both types take about the same wall time."
            out.append(C.wall_time_relation(title, text, _per_seed_episode_time(pair[0]),
                                            _per_seed_episode_time(pair[1]), la, lb, "similar")
                       if pair else C.missing_claim(title, text, miss))
            if env == "Acrobot-v1":
                text = ("Averaging over more seeds gives a smoother learning curve "
                        "(Figure 4 against Figure 3).")
                many = _fig_pair(store, 4)
                if pair and many:
                    out.append(C.smoother_with_more_seeds(
                        title, text, {la: store.matrix(pair[0].name), lb: store.matrix(pair[1].name)},
                        {la: store.matrix(many[0].name), lb: store.matrix(many[1].name)}))
                else:
                    out.append(C.missing_claim(title, text, "Figure 3 or 4 lacks a run"))
        else:
            la, lb = "without baseline", "with baseline"
            text = (f"The rows run for fewer episodes (32 neurons, they converge fast) have the "
                    f"lowest regret per episode (Tables {t_a}, {t_b}).")
            out.append(C.short_rows_lowest_regret_per_episode(title, text, rows)
                       if not rows.empty else C.missing_claim(title, text, "no table rows"))
            relation = "lower" if env == "CartPole-v1" else "equal"
            text = (f"The regret-optimal with-baseline configuration has a critic learning rate "
                    f"{relation} {'than' if relation == 'lower' else 'to'} the policy learning rate "
                    f"(Table {t_b}).")
            rb = table_rows(store, t_b)
            out.append(C.best_row_relation(title, text, rb, relation) if not rb.empty
                       else C.missing_claim(title, text, f"Table {t_b} has no runs"))
            text = f"The baseline lowers the variance across seeds (Figure {fig})."
            out.append(C.lower_variance(title, text, store.matrix(pair[1].name),
                                        store.matrix(pair[0].name), lb, la)
                       if pair else C.missing_claim(title, text, miss))
            text = f"The baseline variant converges faster (Figure {fig})."
            out.append(C.converges_sooner(title, text, store.matrix(pair[1].name),
                                          store.matrix(pair[0].name), lb, la, thr, win)
                       if pair else C.missing_claim(title, text, miss))
            text = f"The baseline variant has lower regret (Figure {fig} runs)."
            out.append(C.lower_regret(title, text, store.seed_regrets(pair[1].name),
                                      store.seed_regrets(pair[0].name), lb, la)
                       if pair else C.missing_claim(title, text, miss))
            text = (f"Both variants solve {env} (the seed's criterion: mean of the last 100 "
                    f"episodes ≥ {thr:g}; gymnasium's threshold {gym:g} is given beside it).")
            out.append(C.solved(title, text, {la: store.matrix(pair[0].name),
                                              lb: store.matrix(pair[1].name)}, thr,
                               also=gym if gym != thr else None)
                       if pair else C.missing_claim(title, text, miss))
            many = many_seed_runs(store, fig)
            m0, m1 = many[many["variant_key"] == 0], many[many["variant_key"] == 1]
            n = int(many["n_seeds"].min()) if not many.empty else 0
            text = f"The baseline lowers the variance across seeds (Figure {fig}, {n} seeds)."
            if not m0.empty and not m1.empty:
                a, b = m1.index[0], m0.index[0]
                out.append(C.lower_variance(title, text, store.matrix(a), store.matrix(b), lb, la))
                text = f"The baseline variant has lower regret (Figure {fig}, {n} seeds)."
                out.append(C.lower_regret(title, text, store.seed_regrets(a),
                                          store.seed_regrets(b), lb, la))
            text = "The baseline variant takes longer to train (it also trains a critic)."
            out.append(C.wall_time_relation(title, text, _per_seed_episode_time(pair[1]),
                                            _per_seed_episode_time(pair[0]), lb, la, "longer")
                       if pair else C.missing_claim(title, text, miss))
    return out


def _rowwise_regret(store: RunStore, title: str, text: str, t_a: int, t_b: int, la: str,
                    lb: str) -> C.Claim:
    """Matched rows of two tables (same row number): in how many is a's regret lower?"""
    ra = _table_runs(store, t_a).set_index("row")
    rb = _table_runs(store, t_b).set_index("row")
    common = sorted(set(ra.index) & set(rb.index))
    if not common:
        return C.missing_claim(title, text, f"Tables {t_a} and {t_b} share no rows")
    parts, wins, res_a, res_b, n = [], 0, 0, 0, []
    for r in common:
        c = C.compare_means(store.seed_regrets(ra.loc[r, "run_id"]),
                            store.seed_regrets(rb.loc[r, "run_id"]))
        wins += c.diff.estimate < 0
        res_a += c.resolved and c.diff.high < 0
        res_b += c.resolved and c.diff.low > 0
        n += [c.n_a, c.n_b]
        parts.append(f"row {int(r)}: {C.fmt_number(c.mean_a)} vs {C.fmt_number(c.mean_b)}, "
                     f"difference {C.interval_text(c.diff)} ({c.evidence})")
    verdict = wins * 2 > len(common)
    sentence = (f"{la} has the lower mean regret in {wins} of {len(common)} matched rows ("
                + "; ".join(parts) + f"); resolved (95% bootstrap CI excludes 0): {res_a} rows "
                f"for {la}, {res_b} for {lb}.")
    return C.Claim(title, text, verdict, sentence, {"wins": wins, "rows": len(common),
                                                    "resolved wins": res_a, "resolved losses": res_b},
                   C.evidence_text(2 * (res_a if verdict else res_b) > len(common), min(n), max(n)))


def claims_table(claims: list[C.Claim]) -> pd.DataFrame:
    """Display form of the claims: section, the seed's claim, verdict, evidence, finding."""
    return pd.DataFrame({
        "section": [c.section for c in claims],
        "the seed's claim": [c.text for c in claims],
        "verdict": [c.verdict_text for c in claims],
        "evidence": [c.evidence or "–" for c in claims],
        "what our data show": [c.sentence for c in claims],
    })


# --------------------------------------------------------------------------- display helpers

def html_table(df: pd.DataFrame, wrap: bool = False) -> str:
    """A plain, print-friendly HTML table (escaped, no index); ``wrap``: cells may wrap
    at spaces in print (for wide tables)."""
    classes = "rl-table rl-wrap" if wrap else "rl-table"
    return df.to_html(index=False, classes=classes, border=0, escape=True, na_rep="–")


def caption_html(text: str) -> str:
    """'Table N: ...' / 'Figure N: ...' as a caption paragraph, the label in bold."""
    head, _, rest = text.partition(":")
    return f'<p class="caption"><b>{html.escape(head)}:</b>{html.escape(rest)}</p>'


def tables_html(store: RunStore, tables: Iterable[int]) -> str:
    """Each seed table's caption and our rows beside the published ones, as HTML."""
    parts = []
    for t in tables:
        rows, spec = table_rows(store, t), SEED_TABLES[t]
        parts.append(caption_html(f"Table {t}: {spec.caption} ({spec.algorithm}, {spec.variant}). "
                                  "Our regret is mean ± std over seeds; the seed's published "
                                  "regret is beside it."))
        parts.append("<p class='missing'>No runs for this table.</p>" if rows.empty
                     else html_table(format_table(rows, t)))
    return "".join(parts)


def _curves_plot(curves: dict[str, pd.DataFrame], env: str) -> Any:
    """A matplotlib Figure of learning curves with the env's solved threshold dotted."""
    import matplotlib.pyplot as plt

    from rlstudy.plots import plot_learning_curves

    fig, ax = plt.subplots(figsize=(7.5, 3.9))
    plot_learning_curves(curves, ax=ax, optimal=solved_threshold(env))
    ax.legend(loc="lower right", frameon=True, fontsize=8)
    return fig


def figure_plot(store: RunStore, figure: int, env: str) -> tuple[Any, str]:
    """(a matplotlib Figure of the seed figure's curves or None when it has no runs, its
    caption as HTML). The dotted line is the env's solved threshold."""
    caption = caption_html(figure_caption(store, figure)
                           + f" Dotted line: the solved threshold ({solved_threshold(env):g}).")
    curves = figure_curves(store, figure)
    if not curves:
        return None, "<p class='missing'>No runs for this figure.</p>" + caption
    return _curves_plot(curves, env), caption


def many_seed_runs(store: RunStore, figure: int) -> pd.DataFrame:
    """The wider runs behind a figure (params named fig<N>-…, not themselves in a figure or
    table), e.g. Figures 5-6's 20-seed runs; ordered without baseline / type 1 first."""
    r = store.runs
    pick = r[r["name"].str.startswith(f"fig{figure}-") & r["figure"].isna() & r["table"].isna()]
    return pick.sort_values(["variant_key", "run_id"])


def many_seed_plot(store: RunStore, figure: int, env: str) -> tuple[Any, str]:
    """(Figure, caption HTML) of :func:`many_seed_runs`; (None, a notice) without them."""
    runs = many_seed_runs(store, figure)
    if runs.empty:
        return None, f"<p class='missing'>No many-seed runs for Figure {figure}.</p>"
    seeds = " / ".join(str(int(n)) for n in sorted(set(runs["n_seeds"])))
    curves = {figure_label(row): store.returns[i] for i, row in runs.iterrows()}
    caption = caption_html(f"Figure {figure} with {seeds} seeds: {SEED_FIGURES[figure].caption};"
                           f" the same configurations as Figure {figure} (its seeds 0–4 are "
                           f"these runs' first five), shaded band ±1 std across seeds.")
    return _curves_plot(curves, env), caption


def evaluation_table(store: RunStore) -> pd.DataFrame:
    """Greedy evaluation of the trained agents, one row per run with evaluation.csv (but
    the ablations, which have their own tables): evaluation return mean over seeds [95%
    CI] beside the training return over the last 100 episodes [95% CI]."""
    rows = []
    r = store.runs.loc[_study_runs(store)].sort_values(["algorithm", "env", "table", "row", "figure", "run_id"], na_position="last")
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
            "evaluation return [95% CI]": C.interval_text(mean_ci(per_seed)),
            "training, last 100 episodes [95% CI]": C.interval_text(mean_ci(train)),
        })
    return pd.DataFrame(rows, columns=["run", "table", "seeds", "episodes per seed", "acting",
                                       "evaluation return [95% CI]",
                                       "training, last 100 episodes [95% CI]"])


def section_html(heading: str, text: str = "", level: int = 3) -> str:
    """A heading and a paragraph, escaped."""
    para = f"<p>{html.escape(text)}</p>" if text else ""
    return f"<h{level}>{html.escape(heading)}</h{level}>{para}"


def bullets_html(items: Iterable[str]) -> str:
    """An escaped bullet list."""
    return "<ul>" + "".join(f"<li>{html.escape(t)}</li>" for t in items) + "</ul>"


def missing_html(missing: pd.DataFrame) -> str:
    """A boxed notice listing the missing runs, or a line saying nothing is missing."""
    if missing.empty:
        return "<p><b>All runs are present:</b> every row of Tables 1–8 and every curve of " \
               "Figures 2–6 has a finished run.</p>"
    items = "".join(f"<li><b>{html.escape(w)}</b>: {html.escape(d)}</li>"
                    for w, d in zip(missing["what"], missing["detail"]))
    return (f'<div class="missing"><p><b>{len(missing)} item(s) missing.</b> The report below '
            f"is partial: tables, figures and claims that need these runs say so.</p>"
            f"<ul>{items}</ul></div>")


def claims_html(claims: list[C.Claim]) -> str:
    """The claims as a list: the seed's claim, the verdict (coloured), evidence, finding."""
    items = []
    for c in claims:
        cls = "verdict-" + c.verdict_text.replace(" ", "-")
        ev = f" ({c.evidence})" if c.evidence else ""
        items.append(f'<li><p><i>Seed: {html.escape(c.text)}</i><br><span class="{cls}">'
                     f"{c.verdict_text.capitalize()}</span>{html.escape(ev)}. "
                     f"{html.escape(c.sentence)}</p></li>")
    return f'<ol class="claims">{"".join(items)}</ol>'


def claims_summary(claims: list[C.Claim]) -> pd.DataFrame:
    """Counts of verdicts per section: section, supported, not supported, undecided."""
    t = claims_table(claims)
    out = pd.DataFrame({"section": list(dict.fromkeys(t["section"]))})
    for v in ("supported", "not supported", "undecided"):
        out[v] = [int(((t["section"] == s) & (t["verdict"] == v)).sum()) for s in out["section"]]
    return out


def equation_html(name: str, tex: str, scale: float = 0.5) -> str:
    """One equation as an embedded PNG (matplotlib mathtext) with its name; ``scale``
    maps the PNG's pixels (drawn at 200 dpi) to CSS pixels, so all equations share a size."""
    import base64
    import struct

    from rlstudy.plots import render_math

    png = render_math(tex, fontsize=13, dpi=200)
    width = struct.unpack(">I", png[16:20])[0]
    data = base64.b64encode(png).decode()
    return (f'<p class="equation"><b>{html.escape(name)}</b>:<br><img alt="{html.escape(tex)}" '
            f'src="data:image/png;base64,{data}" style="width:{width * scale:.0f}px"></p>')


def method_text(store: RunStore, algorithm: str) -> str:
    """One paragraph describing the architecture, with every number read from the configs."""
    st = method_settings(store, algorithm).set_index("field")["value"]
    if st.empty:
        return f"No finished {algorithm} runs yet: the architecture is read from their configs."
    g = st.get
    if algorithm == "dqn":
        return (f"A shared layer of {g('shared_hidden', '?')} ReLU units feeds a value stream of "
                f"{g('value_hidden', '?')} and an advantage stream of {g('advantage_hidden', '?')}"
                f" ReLU units; the aggregation is taken per state over the actions "
                f"({g('aggregation_scope', '?')}). TD(0) targets from a target network updated "
                f"by '{g('target_update', '?')}' every {g('target_update_every', '?')} gradient "
                f"steps; replay buffer {g('buffer_size', '?')} transitions, batch "
                f"{g('batch_size', '?')}, γ = {g('gamma', '?')}, at most {g('max_steps', '?')} "
                f"steps per episode; bootstrapping continues on truncation.")
    return (f"A policy network with one hidden ReLU layer (widths {g('policy_hidden', '?')}) "
            f"gives action probabilities; the with-baseline variant adds a critic of "
            f"{g('critic_hidden', '?')} hidden ReLU units trained with a "
            f"{g('critic_target', '?')} target and detached in the actor's loss. "
            f"γ = {g('gamma', '?')}, at most {g('max_steps', '?')} steps per episode, per-episode "
            f"standardisation of the weights: {g('normalize', '?')}.")


# --------------------------------------------------------------------------- HTML and PDF

PRINT_CSS = """
<style id="rlstudy-print">
  body { max-width: 72em; margin: 0 auto; }
  table.rl-table td { white-space: nowrap; }
  table.rl-table { border-collapse: collapse; font-size: 0.85em; margin: 0.3em 0 1em 0; }
  table.rl-table th, table.rl-table td { border: 1px solid #bbb; padding: 2px 6px;
    text-align: left; vertical-align: top; }
  table.rl-table th { background: #eee; }
  p.caption { font-size: 0.95em; margin: 0.2em 0 0.6em 0; }
  .verdict-supported { color: #1a7f37; font-weight: bold; }
  .verdict-not-supported { color: #b42318; font-weight: bold; }
  .verdict-undecided { color: #8a6d00; font-weight: bold; }
  div.missing { border: 2px solid #b42318; padding: 0.4em 0.8em; background: #fff4f2; }
  @page { size: A4; margin: 14mm 12mm 16mm 12mm;
          @bottom-center { content: counter(page) " / " counter(pages); font-size: 8pt; } }
  @media print {
    body { font-size: 9pt; max-width: none; }
    .jp-Cell, .jp-OutputArea-output { overflow: visible !important; }
    .jp-Cell, .jp-Cell-outputWrapper, .jp-OutputArea, .jp-OutputArea-child,
    .jp-OutputArea-output { break-inside: auto !important; page-break-inside: auto !important; }
    ol.claims li { break-inside: avoid; }
    table.rl-table { font-size: 7pt; width: 100%; table-layout: auto; }
    table.rl-table th, table.rl-table td { padding: 1px 3px; word-break: normal; }
    table.rl-table th, table.rl-wrap td { white-space: normal; }
    img { max-width: 100% !important; height: auto; break-inside: avoid; }
    h1, h2, h3 { break-after: avoid; }
    .jp-OutputArea-output pre { white-space: pre-wrap; }
  }
</style>
"""

_SCRIPT_RE = re.compile(r"<script\b[^>]*>.*?</script\s*>", re.S | re.I)
_EXT_LINK_RE = re.compile(r"<link\b[^>]*href\s*=\s*[\"']?https?://[^>]*>", re.I)
_REF_RE = re.compile(r"""(?:\bsrc|\bhref)\s*=\s*["']?(https?://[^"'\s>]+)|"""
                     r"""url\(\s*["']?(https?://[^"')]+)|@import\s+["'](https?://[^"']+)""", re.I)


def self_contained_html(html: str) -> str:
    """Drop every <script> (the report needs none: no MathJax, no require.js) and every
    external stylesheet link, and add the report's screen and print CSS."""
    html = _SCRIPT_RE.sub("", html)
    html = _EXT_LINK_RE.sub("", html)
    return html.replace("</head>", PRINT_CSS + "</head>", 1)


def external_refs(html: str) -> list[str]:
    """Every http(s) URL the page would load: src=, href= of stylesheets/scripts, CSS url()
    and @import. Plain <a href> links to outside pages are not loads and are ignored."""
    refs = []
    for m in _REF_RE.finditer(html):
        url = next(g for g in m.groups() if g)
        start = html.rfind("<", 0, m.start())
        tag = html[start:start + 3].lower() if start >= 0 else ""
        if m.group(1) and tag.startswith("<a"):
            continue
        refs.append(url)
    return refs


def _atomic_replace(tmp: Path, final: Path) -> None:
    os.replace(tmp, final)


def build_report(profile: str = "full", runs_root: str | Path | None = None,
                 out_dir: str | Path | None = None, params_dir: str | Path | None = "params",
                 notebook: str | Path = "notebooks/report.ipynb", pdf: bool = True,
                 timeout_s: int = 1800) -> dict[str, Path]:
    """Execute the report notebook on a profile's runs, then write report.ipynb,
    report.html (self-contained) and report.pdf into ``out_dir``, each atomically.

    Returns the paths written. Raises subprocess.CalledProcessError if the notebook fails.
    """
    from nbconvert import HTMLExporter
    import nbformat

    default_runs, default_out = profile_paths(profile)
    runs_root = Path(runs_root or default_runs).resolve()
    out_dir = Path(out_dir or default_out).resolve()
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = {"ipynb": out_dir / "report.ipynb", "html": out_dir / "report.html",
             "pdf": out_dir / "report.pdf"}
    tmp = {k: Path(tempfile.mkstemp(prefix=".tmp-report-", suffix=f".{k}", dir=out_dir)[1])
           for k in paths}
    try:
        cwd = Path.cwd()  # papermill runs the notebook there (--cwd .): paths shown below it
        cmd = [sys.executable, "-m", "papermill", "-k", "python3", "--cwd", ".",
               "--no-progress-bar", "--execution-timeout", str(timeout_s), str(notebook),
               str(tmp["ipynb"]), "-p", "runs_dir", relative_path(runs_root, cwd),
               "-p", "profile", profile,
               "-p", "params_dir", relative_path(Path(params_dir), cwd) if params_dir else ""]
        log.info("executing %s", notebook)
        subprocess.run(cmd, check=True)
        nb = nbformat.read(tmp["ipynb"], as_version=4)
        exporter = HTMLExporter(template_name="lab", exclude_input=True,
                                exclude_input_prompt=True, exclude_output_prompt=True)
        body, _ = exporter.from_notebook_node(
            nb, resources={"metadata": {"name": f"rlstudy report ({profile} profile)"}})
        html = self_contained_html(body)
        refs = external_refs(html)
        if refs:
            raise RuntimeError(f"report HTML still loads external resources: {refs[:5]}")
        tmp["html"].write_text(html, encoding="utf-8")
        for t in tmp.values():
            t.chmod(0o644)
        if pdf:
            import weasyprint

            for name in ("weasyprint", "weasyprint.progress"):
                logging.getLogger(name).setLevel(logging.ERROR)
            logging.getLogger("fontTools").setLevel(logging.ERROR)
            weasyprint.HTML(filename=str(tmp["html"]), base_url=str(out_dir)).write_pdf(
                str(tmp["pdf"]))
        for k in paths:
            if k == "pdf" and not pdf:
                continue
            _atomic_replace(tmp[k], paths[k])
    finally:
        for t in tmp.values():
            t.unlink(missing_ok=True)
    return {k: v for k, v in paths.items() if v.exists()}


def _cmd(args: argparse.Namespace) -> int:
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    t = time.perf_counter()
    runs_root = args.runs_root or profile_paths(args.profile, args.reports)[0]
    out_dir = args.out_dir or profile_paths(args.profile, args.reports)[1]
    n = len(discover_runs(runs_root))
    print(f"report ({args.profile} profile): {n} finished runs under {runs_root}", flush=True)
    try:
        paths = build_report(args.profile, runs_root, out_dir, args.params_dir, args.notebook,
                             pdf=not args.no_pdf, timeout_s=args.timeout)
    except subprocess.CalledProcessError as err:
        print(f"error: the report notebook failed (exit {err.returncode}); see the traceback "
              f"above", file=sys.stderr)
        return 1
    for p in paths.values():
        print(f"wrote {p}")
    print(f"report built in {time.perf_counter() - t:.0f} s")
    return 0


def add_parser(sub: Any) -> None:
    p = sub.add_parser("report", help="execute notebooks/report.ipynb on a profile's runs and "
                                      "write report.ipynb, report.html and report.pdf")
    p.add_argument("--profile", default="full",
                   help="profile whose runs to report (default full: reports/runs -> reports/; "
                        "other: reports/profiles/NAME/)")
    p.add_argument("--reports", default="reports", help="reports folder (default reports)")
    p.add_argument("--runs-root", help="read runs from here instead of the profile's runs folder")
    p.add_argument("--out-dir", help="write the report here instead of the profile's folder")
    p.add_argument("--params-dir", default="params",
                   help="params folder, to list params files without a finished run")
    p.add_argument("--notebook", default="notebooks/report.ipynb", help="the report notebook")
    p.add_argument("--no-pdf", action="store_true", help="skip the PDF")
    p.add_argument("--timeout", type=int, default=1800, help="notebook cell timeout, seconds")
    p.set_defaults(func=_cmd)
