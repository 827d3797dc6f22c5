"""Finding and loading runs: every finished run folder of a profile as one RunStore, and
which of its runs fill a table row, a figure or the study. No agent and no torch here.
"""

from __future__ import annotations

import json
import logging
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypeVar, cast

import numpy as np
import pandas as pd

from rlstudy import algorithms, layout
from rlstudy.metrics import (
    NEVER_LEARNED_WINDOW,
    mean_std,
    regret,
    regret_per_episode,
    returns_matrix,
)
from rlstudy.metrics import never_learned as metrics_never_learned
from rlstudy.report.original import SEED_FIGURES
from rlstudy.results import damaged, load_evaluation, load_run
from rlstudy.timing import load_timings

__all__ = ["read_only", "discover_runs", "left_out", "never_learned", "worst_return",
           "variant_label", "meta_series", "RunStore", "load_runs",
           "table_runs", "study_runs", "other_runs", "series_runs", "part_of", "trained_runs",
           "figure_runs", "figure_pair", "many_seed_runs", "timings_path"]


log = logging.getLogger(__name__)
_T = TypeVar("_T")


def read_only(a: np.ndarray) -> np.ndarray:
    """``a`` marked read-only: an array the store hands out more than once stays as made."""
    a.setflags(write=False)
    return a


def discover_runs(runs_root: str | Path) -> list[Path]:
    """Every finished run directory (one holding meta.json) under ``runs_root``, sorted."""
    root = Path(runs_root)
    if not root.is_dir():
        return []
    return sorted(p.parent for p in root.rglob("meta.json") if (p.parent / "returns.csv").is_file())


def variant_label(config: dict[str, Any]) -> str:
    """The original's name of a run's variant, from its algorithm's registry entry: 'type 1
    (mean)' / 'type 2 (max)' for DQN, 'with/without baseline' for REINFORCE; the algorithm's
    label for one the original did not study."""
    entry = algorithms.get(str(config.get("algorithm")))
    if entry.variant_field is None:
        return entry.label
    return entry.variant_label(config.get(entry.variant_field))


def _variant_key(config: dict[str, Any]) -> int:
    """Sort key: the original's order of its variants (type 1 before type 2, without
    baseline before with)."""
    entry = algorithms.get(str(config.get("algorithm")))
    values = [v for v, _ in entry.variant_labels]
    value = config.get(entry.variant_field) if entry.variant_field else None
    return values.index(value) if value in values else len(values)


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
    #: isolated timings (:mod:`rlstudy.timing`) from ``<runs root>/../timings/isolated.csv``
    timings: pd.DataFrame | None = None
    #: what the report derives from these runs, computed once per store (:meth:`derived`)
    cache: dict[str, Any] = field(default_factory=dict, repr=False, compare=False)

    def derived(self, key: str, compute: Callable[[RunStore], _T]) -> _T:
        """``compute(self)`` the first time ``key`` is asked for, then the same object: the
        report's per-build facts (the reproduction frame, ...) are computed once. The store's
        runs are not changed after loading."""
        if key not in self.cache:
            self.cache[key] = compute(self)
        return cast(_T, self.cache[key])

    def matrix(self, run_id: str) -> np.ndarray:
        """Returns of one run as [seeds, episodes], read-only (made once per run)."""
        return self.derived(f"matrix:{run_id}",
                            lambda s: read_only(returns_matrix(s.returns[run_id])[1]))

    def timings_for(self, claim_id: str, series: str | None, runs: tuple[str, str]
                    ) -> pd.DataFrame | None:
        """The isolated timings of one wall-time claim (:mod:`rlstudy.timing`'s rows of
        ``claim_id`` in ``series``, None: the study) when they time ``runs`` (side a, side
        b) as they are now (each run's inputs hash when timed is today's), else None."""
        t = self.timings
        if t is None:
            return None
        rows = t[(t["claim_id"] == claim_id) & (t["series"] == (series or "study"))]
        side = {k: rows[rows["side"] == k] for k in ("a", "b")}
        ok = [not side[k].empty and (side[k]["run_id"] == run).all() and
              (side[k]["inputs_hash"].astype(object).fillna("").astype(str) ==
               str(self.meta.get(run, {}).get("inputs_hash") or "")).all()
              for k, run in zip(side, runs)]
        same = set(side["a"]["repeat"]) == set(side["b"]["repeat"])  # paired by repeat
        return rows if all(ok) and same and len(side["a"]) == len(side["b"]) else None

    def config(self, run_id: str) -> dict[str, Any]:
        return self.meta[run_id]["config"]

    def seed_regrets(self, run_id: str, episodes: int | None = None) -> np.ndarray:
        """Per-seed regret of one run: [S], sorted by seed; over its first ``episodes``
        episodes only when given (to compare runs of different lengths)."""
        if episodes is None:
            return np.asarray(self.runs.loc[run_id, "seed_regrets"], np.float64)
        optimal = float(self.config(run_id)["optimal_return"])
        return (optimal - self.matrix(run_id)[:, :episodes]).sum(axis=1)

    def series(self, run_id: str) -> str | None:
        """The variant a run belongs to (e.g. 'replica'), None for the study itself."""
        value = self.runs.loc[run_id, "series"]
        return value if isinstance(value, str) else None


_RUN_FIELDS = ["algorithm", "env", "table", "row", "figure", "label", "episodes", "policy",
               "temperature", "epsilon", "epsilon_min", "epsilon_decay", "learning_rate",
               "aggregation", "baseline", "policy_hidden", "critic_hidden",
               "critic_learning_rate", "optimal_return", "published_regret"]


def meta_series(meta: dict[str, Any]) -> str | None:
    """The variant (e.g. 'replica') a run's meta.json says it belongs to; None: the study."""
    value = (meta.get("inputs") or {}).get("variant")
    return value if isinstance(value, str) else None


def _stray(run_id: str, meta: dict[str, Any]) -> str | None:
    """Why a run folder is not the run of its params file (None if it is): a scratch run of
    a notebook, or a folder left behind by a renamed params file."""
    params_file = meta.get("params_file")
    if not params_file or params_file == "synthetic":
        return None
    expected = Path(params_file).with_suffix("").as_posix()
    expected = expected[len("params/"):] if expected.startswith("params/") else expected
    if meta_series(meta):
        expected = f"{meta_series(meta)}/{expected}"
    if expected != run_id:
        return f"it was trained from {params_file}, whose run folder is {expected}"
    return None


def _run_row(run_id: str, d: Path, ret: pd.DataFrame, meta: dict[str, Any], r: pd.Series,
             rpe: pd.Series) -> dict[str, Any]:
    """One line of ``RunStore.runs``: the run's config fields, its variant, seeds, regret
    (per seed ``r`` and per episode ``rpe``, mean and std) and provenance."""
    cfg = meta["config"]
    rm, rs = mean_std(r)
    pm, ps = mean_std(rpe)
    row: dict[str, Any] = {"run_id": run_id, "path": str(d), "name": d.name,
                           "series": meta_series(meta)}
    row.update({k: cfg.get(k) for k in _RUN_FIELDS})
    source = meta.get("results_from") or {}
    wall = meta.get("wall_time_s")
    row.update({
        "variant": variant_label(cfg), "variant_key": _variant_key(cfg),
        "n_seeds": int(ret["seed"].nunique()),
        "episodes_run": int(ret.groupby("seed")["episode"].count().max()),
        "regret_mean": rm, "regret_std": rs, "seed_regrets": r.to_numpy(),
        "regret_per_episode_mean": pm, "regret_per_episode_std": ps,
        "wall_time_s": wall, "seed_steps": meta.get("seed_steps"),
        "time_per_step_s": (float(wall) / float(meta["seed_steps"])
                            if wall and meta.get("seed_steps") else None),
        "results_from": (Path(source["params_file"]).stem if source.get("params_file")
                         else None),
        "results_from_dir": source.get("run_dir"),
        "device": meta.get("device"), "git_commit": meta.get("git_commit"),
        "finished_at": meta.get("finished_at"), "config_hash": meta.get("config_hash"),
    })
    return row


def load_runs(runs_root: str | Path) -> RunStore:
    """Read every finished run under ``runs_root`` into a :class:`RunStore`.

    A folder that is not the run of its params file, that cannot be read, or whose data
    files are not those its meta.json records (damaged), is left out with a warning and
    listed in ``RunStore.skipped``.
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
        why = _stray(run_id, meta) or damaged(d, meta, _shown(d))
        if why:
            skipped[run_id] = why
            log.warning("skipping run %s: %s", run_id, why)
            continue
        rows.append(_run_row(run_id, d, ret, meta, r, rpe))
        returns[run_id] = ret
        metas[run_id] = meta
        if ev is not None:
            evaluations[run_id] = ev
    runs = pd.DataFrame(rows, columns=["run_id", "path", "name", "series", *_RUN_FIELDS, "variant",
                                       "variant_key", "n_seeds", "episodes_run", "regret_mean",
                                       "regret_std", "seed_regrets", "regret_per_episode_mean",
                                       "regret_per_episode_std", "wall_time_s", "seed_steps",
                                       "time_per_step_s",
                                       "results_from", "results_from_dir",
                                       "device", "git_commit", "finished_at", "config_hash"])
    runs.index = pd.Index(runs["run_id"].to_numpy(), name=None)
    _time_steps_at_source(runs)
    timings = load_timings(timings_path(root))
    return RunStore(root, runs, returns, metas, skipped, evaluations, timings)


def _shown(run_dir: Path) -> Path:
    """A run folder as a line names it: relative to the project root where it lies inside."""
    return Path(layout.relative_path(run_dir, layout.project_root()))


def left_out(runs_root: str | Path) -> dict[str, str]:
    """The finished run folders under ``runs_root`` that :func:`load_runs` would leave out
    because they cannot be read or are damaged, with why (one line each); cheap (no returns
    parsed), for the console before a build."""
    root = Path(runs_root)
    out = {}
    for d in discover_runs(root):
        try:
            meta = json.loads((d / "meta.json").read_text())
        except (OSError, ValueError) as err:
            out[d.relative_to(root).as_posix()] = f"unreadable meta.json ({type(err).__name__})"
            continue
        why = (damaged(d, meta, _shown(d)) if isinstance(meta, dict)
               else "meta.json is not a mapping")
        if why:
            out[d.relative_to(root).as_posix()] = why
    return out


def worst_return(config: dict[str, Any]) -> float:
    """The worst episodic return with unit rewards per step: optimal - max_steps
    (CartPole-v1: 0, Acrobot-v1: -500)."""
    return float(config["optimal_return"]) - float(config.get("max_steps") or 500)


def never_learned(store: RunStore, run_id: str, window: int = NEVER_LEARNED_WINDOW
                  ) -> np.ndarray:
    """Per seed (sorted), the study's never-learn rule (:func:`rlstudy.metrics.never_learned`)
    on one run of ``store``: [S] bool, read-only (computed once per run and window)."""
    def derive(s: RunStore) -> np.ndarray:
        cfg = s.config(run_id)
        return read_only(metrics_never_learned(s.matrix(run_id), worst_return(cfg),
                                               float(cfg["optimal_return"]), window))

    return store.derived(f"never_learned:{run_id}:{window}", derive)


def timings_path(runs_root: str | Path) -> Path:
    """Where a profile's isolated timings live: ``timings/isolated.csv`` beside its runs."""
    return Path(runs_root).parent / "timings" / "isolated.csv"


def _time_steps_at_source(runs: pd.DataFrame) -> None:
    """A run that takes its seeds from a wider run has no wall time of its own: give it the
    wider run's time per step (seconds per env step of one seed), when that run is loaded."""
    for rid, src in runs["results_from_dir"].items():
        if not src:
            continue
        match = runs[runs["path"].map(lambda p, src=src: Path(p).as_posix().endswith(str(src)))]
        if not match.empty:
            runs.loc[rid, "time_per_step_s"] = match["time_per_step_s"].iloc[0]


def series_runs(store: RunStore, series: str | None) -> pd.DataFrame:
    """The runs of the study (``series`` None) or of one variant, e.g. 'replica'."""
    runs = store.runs
    return runs[runs["series"].isna()] if series is None else runs[runs["series"] == series]


def part_of(store: RunStore, run_id: str) -> str:
    """Which part of the study a run belongs to: 'study', 'ablations' or its variant's name."""
    if run_id.startswith("ablations/"):
        return "ablations"
    return store.series(run_id) or "study"


def trained_runs(store: RunStore) -> pd.DataFrame:
    """The runs that trained their own seeds (one that takes its seeds from a wider run is
    timed there), with the part of the study each belongs to (:func:`part_of`) as ``part``:
    a copy of the frame derived once per store (the caller may change it)."""
    def derive(s: RunStore) -> pd.DataFrame:
        r = s.runs[s.runs["results_from"].isna()].copy()
        r["part"] = [part_of(s, i) for i in r.index]
        return r

    return store.derived("trained_runs", derive).copy()


def table_runs(store: RunStore, table: int, series: str | None = None) -> pd.DataFrame:
    """The runs of one table, one per row (duplicates: the one with fewest seeds), by row;
    of the study, or of a variant (``series``, e.g. 'replica')."""
    runs = series_runs(store, series)
    t = runs[runs["table"] == table]
    if t.empty:
        return t
    t = t.sort_values(["row", "n_seeds", "run_id"])
    dup = t["row"].duplicated(keep="first")
    if dup.any():
        log.warning("table %s: several runs for rows %s; using the one with fewest seeds",
                    table, sorted(t.loc[dup, "row"].unique()))
    return t[~dup]


def study_runs(store: RunStore) -> list[str]:
    """Run ids of the study itself: every run but the ablations (which change its settings)
    and the variants' runs (the replica)."""
    return [i for i in series_runs(store, None).index if not str(i).startswith("ablations/")]


def other_runs(store: RunStore, read: Iterable[str] = ()) -> list[str]:
    """The study's runs that belong to no table or figure: a user's own params files (not
    the ablations, nor the wider runs behind a figure, fig<N>-..., nor the runs in ``read``,
    which other sections show)."""
    r = store.runs.loc[study_runs(store)]
    keep = r["table"].isna() & r["figure"].isna() & ~r["name"].str.match(r"fig\d+-") & \
        ~r.index.isin(list(read))
    return list(r.index[keep])


def figure_runs(store: RunStore, figure: int, series: str | None = None) -> pd.DataFrame:
    """The runs drawn in one figure: those whose config.figure equals it; if none, the
    original's (table, row) pairs for it. Ordered type 1 / without baseline first."""
    runs = series_runs(store, series)
    f = runs[runs["figure"] == figure]
    if f.empty:
        spec = SEED_FIGURES[figure]
        picks = [table_runs(store, t, series).query("row == @r") for t, r in spec.default_rows]
        picks = [p for p in picks if not p.empty]
        f = pd.concat(picks) if picks else runs.iloc[0:0]
    return f.sort_values(["variant_key", "run_id"])


def figure_pair(store: RunStore, figure: int, series: str | None = None
                ) -> tuple[pd.Series, pd.Series] | None:
    """(type 1 / without-baseline run, type 2 / with-baseline run) of a figure, or None."""
    f = figure_runs(store, figure, series)
    a, b = f[f["variant_key"] == 0], f[f["variant_key"] == 1]
    if a.empty or b.empty:
        return None
    return a.iloc[0], b.iloc[0]


def many_seed_runs(store: RunStore, figure: int, series: str | None = None) -> pd.DataFrame:
    """The wider runs behind a figure (params named fig<N>-…, not themselves in a figure or
    table), e.g. Figures 5-6's 20-seed runs; ordered without baseline / type 1 first."""
    r = series_runs(store, series)
    pick = r[r["name"].str.startswith(f"fig{figure}-") & r["figure"].isna() & r["table"].isna()]
    return pick.sort_values(["variant_key", "run_id"])
