"""The report's tables as data: each original table's rows beside ours and the replica's,
the reproduction of every row (for the summary and the scatter), the other runs, and what
is missing. The seeds that never learn are :mod:`rlstudy.report.failures`'; whether a
figure's run is solved, :mod:`rlstudy.report.solved`'.

Intervals of a mean over seeds are Student's t intervals (their coverage holds at 5
seeds); a row is *within* the published value when our interval contains it.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import pandas as pd

from rlstudy import algorithms, layout
from rlstudy.envfacts import return_bounds
from rlstudy.report.original import DEFECTS, SEED_FIGURES, SEED_TABLES, seed_episodes
from rlstudy.report.store import (
    RunStore,
    figure_runs,
    never_learned,
    other_runs,
    series_runs,
    table_runs,
)
from rlstudy.report.text import (
    bounds_text,
    fmt_count,
    fmt_lr,
    fmt_pm,
    fmt_regret,
    fmt_return,
    interval_text,
)
from rlstudy.stats import Interval, is_number, t_interval, welch_interval

__all__ = ["run_label", "return_range", "defects_table", "table_rows", "configuration_text",
           "position", "reproduction", "format_table", "other_runs_table", "missing_runs",
           "REPLICA"]

REPLICA = "replica"  # the variant that runs the original's code, defects and all


def defects_table(options: bool = False) -> pd.DataFrame:
    """The original's defects, numbered: what its code does, its offending line quoted from
    its listing, and what ours does instead; or (``options``) the config option that switches
    each back on."""
    if options:
        return pd.DataFrame({"#": [d.number for d in DEFECTS], "Defect": [d.name for d in DEFECTS],
                             "Option": [d.option for d in DEFECTS]})
    return pd.DataFrame({"#": [d.number for d in DEFECTS], "Defect": [d.name for d in DEFECTS],
                         "The original's code": [d.original for d in DEFECTS],
                         "Its line": [f"{d.listing}: {d.quote}" if d.quote else "–"
                                      for d in DEFECTS],
                         "Ours": [d.ours for d in DEFECTS]})


def table_rows(store: RunStore, table: int, series: str | None = None) -> pd.DataFrame:
    """Numbers of one table, one row per run: configuration, our regret (mean, std over
    seeds), regret per episode, the published regret and published per episode."""
    t = table_runs(store, table, series).copy()
    if t.empty:
        return t
    t["published_per_episode"] = t["published_regret"] / [
        seed_episodes(table, int(r)) for r in t["row"]]
    return t.reset_index(drop=True)


def configuration_text(row: pd.Series | dict[str, Any]) -> str:
    """A row's settings in plain words: 'softmax τ = 1, lr 1e-4' or 'policy 32 units, lr
    1e-2; critic 16 units, lr 5e-3'."""
    if row.get("algorithm") == "dqn":
        if row.get("policy") == "epsilon_greedy":
            head = (f"ε-greedy ε = {row['epsilon']:g} → {fmt_lr(row['epsilon_min'])} "
                    f"(×{row['epsilon_decay']:g})")
        else:
            head = f"softmax τ = {row['temperature']:g}"
        return f"{head}, lr {fmt_lr(row['learning_rate'])}"
    hidden = row.get("policy_hidden")
    if hidden is None or pd.isna(hidden):  # a run without a policy network (uniform policy)
        return "no policy network"
    text = f"policy {int(hidden)} units, lr {fmt_lr(row['learning_rate'])}"
    if row.get("baseline"):
        text += (f"; critic {int(row['critic_hidden'])} units, lr "
                 f"{fmt_lr(row['critic_learning_rate'])}")
    return text


def run_label(row: pd.Series | dict[str, Any]) -> str:
    """A study run in the tables' words: 'type 1 (mean), softmax τ = 1, lr 1e-4'."""
    return f"{row['variant']}, {configuration_text(row)}"


def position(ci: Interval, value: float) -> str:
    """Where ``value`` lies against our interval: 'within', or our run is 'below'/'above' it."""
    if not math.isfinite(value):
        return "–"
    return "below" if ci.high < value else "above" if ci.low > value else "within"


def reproduction(store: RunStore) -> pd.DataFrame:
    """One line per table row with both our run and the published value: the row's name
    (T1.1), env, algorithm, configuration, published regret, ours and the replica's mean,
    std and t interval, ours and the replica's position against the published value, and
    regret per episode. Computed once per store; a copy."""
    return store.derived("reproduction", _reproduction).copy()


def _reproduction(store: RunStore) -> pd.DataFrame:
    out = []
    for t in SEED_TABLES:
        ours, rep = table_rows(store, t), table_rows(store, t, REPLICA).set_index("row")
        for _, r in ours.iterrows():
            pub = (float(r["published_regret"]) if is_number(r["published_regret"])
                   else math.nan)
            ci = t_interval(r["seed_regrets"])
            learned = ~never_learned(store, r["run_id"])
            line = {"name": f"T{t}.{int(r['row'])}", "table": t, "row": int(r["row"]),
                    "env": r["env"], "algorithm": r["algorithm"], "variant": r["variant"],
                    "configuration": configuration_text(r), "run_id": r["run_id"],
                    "episodes": int(r["episodes_run"]), "seeds": int(r["n_seeds"]),
                    "published": pub, "published_per_episode": r["published_per_episode"],
                    "ours_mean": r["regret_mean"], "ours_std": r["regret_std"], "ours_ci": ci,
                    "ours_position": position(ci, pub),
                    "ours_learners": _learners(r["seed_regrets"], learned),
                    "ours_per_episode": r["regret_per_episode_mean"],
                    "replica_mean": math.nan, "replica_std": math.nan, "replica_ci": None,
                    "replica_position": "–", "replica_run_id": None, "replica_learners": None}
            if int(r["row"]) in rep.index:
                q = rep.loc[int(r["row"])]
                rci = t_interval(q["seed_regrets"])
                line["replica_learners"] = _learners(q["seed_regrets"],
                                                     ~never_learned(store, str(q["run_id"])))
                line.update(replica_mean=q["regret_mean"], replica_std=q["regret_std"],
                            replica_ci=rci, replica_position=position(rci, pub),
                            replica_run_id=q["run_id"])
            out.append(line)
    return pd.DataFrame(out)


def _learners(regrets: Any, learned: Any) -> tuple[int, int, Interval] | None:
    """(seeds that learn, seeds, the t interval of their regret) of a row with a seed that
    never learns (the mixture rule: its interval over all seeds mixes two populations),
    None when every seed learns or fewer than two do."""
    import numpy as np

    r, ok = np.asarray(regrets, np.float64), np.asarray(learned, bool)
    if ok.all() or ok.sum() < 2:
        return None
    return int(ok.sum()), int(ok.size), t_interval(r[ok])


def _cell(mean: float, std: float, ci: Interval | None,
          learners: tuple[int, int, Interval] | None = None) -> str:
    """'130.9k ± 12.3k\n[115.6k, 146.2k]' (the newline becomes a line break in HTML); on a
    row with a seed that never learns, the learners' interval below it."""
    if ci is None or not math.isfinite(mean):
        return "–"
    out = f"{fmt_pm(mean, std)}\n{bounds_text(ci, fmt_regret)}"
    if learners is not None:
        k, n, lci = learners
        out += f"\nlearners ({k} of {n}): {bounds_text(lci, fmt_regret)}"
    return out


_MARK = {"within": "✓ within", "below": "below", "above": "above", "–": "–"}


def format_table(store: RunStore, table: int) -> pd.DataFrame:
    """Display form of one original table: row, configuration, episodes × seeds, our regret
    and the replica's (mean ± std over seeds, 95% t interval below it), the published
    regret, where it lies against each interval, and regret per episode (ours / published)."""
    rep = reproduction(store)
    rep = rep[rep["table"] == table] if not rep.empty else rep
    if rep.empty:
        return pd.DataFrame()
    return pd.DataFrame({
        "Row": rep["row"].astype(int),
        "Configuration": rep["configuration"],
        "Episodes × seeds": [f"{e:,} × {s}" for e, s in zip(rep["episodes"], rep["seeds"])],
        "Ours: regret\n[95% CI]": [_cell(m, s, c, k) for m, s, c, k in
                                   zip(rep["ours_mean"], rep["ours_std"], rep["ours_ci"],
                                       rep["ours_learners"])],
        "Replica: regret\n[95% CI]": [_cell(m, s, c, k) for m, s, c, k in
                                      zip(rep["replica_mean"], rep["replica_std"],
                                          rep["replica_ci"], rep["replica_learners"])],
        "Published": rep["published"].map(fmt_regret),
        "Ours / replica vs published": [f"{_MARK[a]} / {_MARK[b]}" for a, b in
                                        zip(rep["ours_position"], rep["replica_position"])],
        "Per episode: ours / published": [f"{fmt_return(a)} / {fmt_return(b)}" for a, b in
                                          zip(rep["ours_per_episode"],
                                              rep["published_per_episode"])],
    }).reset_index(drop=True)


def return_range(env: str) -> tuple[float, float] | None:
    """(worst, best) episodic return of a known env with one unit of reward per step
    (CartPole-v1: 0 to 500, Acrobot-v1: -500 to 0); None for another env."""
    return return_bounds(env)


#: Plain words for the config fields a user's run may change (others: the field's name).
_FIELD_WORDS = {"learning_rate": "lr", "critic_learning_rate": "critic lr", "temperature": "τ",
                "epsilon": "ε", "epsilon_min": "minimum ε", "epsilon_decay": "ε decay",
                "gamma": "γ", "episodes": "episodes", "policy_hidden": "policy units",
                "critic_hidden": "critic units"}


def _field_value(value: Any) -> str:
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return fmt_lr(value) if 0 < abs(value) < 0.01 else f"{value:g}"
    return "–" if value is None else str(value)


def _differs_text(diff: dict[str, tuple[Any, Any]]) -> str:
    """'lr 5e-4 (the row: 1e-4); episodes 100 (the row: 500)', or 'nothing'."""
    return "; ".join(f"{_FIELD_WORDS.get(k, k.replace('_', ' '))} {_field_value(a)} "
                     f"(the row: {_field_value(b)})" for k, (a, b) in diff.items()) or "nothing"


def other_runs_table(store: RunStore, read: Iterable[str] = ()) -> pd.DataFrame:
    """Every finished run that belongs to no table or figure (a user's own params files) and
    is not in ``read`` (the runs other sections show), set beside the study's table row it
    resembles (:func:`rlstudy.explore.nearest_row`: same algorithm and env, the fewest
    differing fields): the fields that differ, episodes × seeds, its regret and the row's
    over their common episodes and seeds' (95% t intervals), and the difference with
    Welch's interval. A run that resembles no row lists its algorithm and configuration."""
    from rlstudy.explore import nearest_row

    study = series_runs(store, None)
    rows = {rid: store.config(rid) for rid in study.index[study["table"].notna()]}
    out = []
    for run_id in other_runs(store, read):
        r = store.runs.loc[run_id]
        near = nearest_row(store.config(run_id), rows)
        algorithm = algorithms.label(r["algorithm"])
        size = f"{int(r['episodes_run']):,} × {int(r['n_seeds'])}"
        if near is None:
            out.append({"Run": r["label"] or r["name"], "Env": r["env"],
                        "Beside": f"no table row of {algorithm} on this environment",
                        "Differs from it": f"{r['variant']}; {configuration_text(r)}",
                        "Episodes × seeds": size,
                        "Regret [95% CI]": interval_text(
                            t_interval(store.seed_regrets(run_id)), fmt_regret),
                        "run_id": run_id})
            continue
        row_id, diff = near
        q = store.runs.loc[row_id]
        common = int(min(r["episodes_run"], q["episodes_run"]))
        ours, theirs = store.seed_regrets(run_id, common), store.seed_regrets(row_id, common)
        over = "" if r["episodes_run"] == q["episodes_run"] else \
            f" (first {common:,} episodes)"
        out.append({"Run": r["label"] or r["name"], "Env": r["env"],
                    "Beside": f"Table {int(q['table'])}, row {int(q['row'])} ({algorithm})",
                    "Differs from it": _differs_text(diff),
                    "Episodes × seeds": f"{size} (the row: {int(q['episodes_run']):,} × "
                                        f"{int(q['n_seeds'])})",
                    "Regret [95% CI]": (
                        f"this run {interval_text(t_interval(ours), fmt_regret)}; the row "
                        f"{interval_text(t_interval(theirs), fmt_regret)}; difference "
                        f"{interval_text(welch_interval(ours, theirs), fmt_regret)}{over}"),
                    "run_id": run_id})
    return pd.DataFrame(out, columns=["Run", "Env", "Beside", "Differs from it",
                                      "Episodes × seeds", "Regret [95% CI]", "run_id"])


def missing_runs(store: RunStore, params_dir: str | Path | None = None) -> pd.DataFrame:
    """What the report lacks: table rows with no run (of the study or of the replica),
    figures with fewer than two curves, params files without a finished run, and run folders
    left out (stray or unreadable)."""
    out = []
    for series in (None, REPLICA):
        runs = series_runs(store, series)
        if series is not None and runs.empty and not store.runs.empty and \
                not _replica_expected(params_dir):
            continue
        lacking = []
        for t, spec in SEED_TABLES.items():
            have = set(int(r) for r in runs.loc[runs["table"] == t, "row"].dropna())
            lacking += [(t, r, spec) for r in range(1, spec.n_rows + 1) if r not in have]
        if series is not None and lacking:  # one line for the variant's rows
            out.append({"what": f"The {series}",
                        "detail": f"{len(lacking)} of {sum(s.n_rows for s in SEED_TABLES.values())}"
                                  f" table rows have no finished run: "
                                  + ", ".join(f"T{t}.{r}" for t, r, _ in lacking)})
            continue
        for t, r, spec in lacking:
            out.append({"what": f"Table {t}, row {r}",
                        "detail": f"no finished run ({spec.algorithm}, {spec.env}, "
                                  f"{spec.variant})"})
    for f in SEED_FIGURES:
        n = len(figure_runs(store, f))
        if n < 2:
            out.append({"what": f"Figure {f}",
                        "detail": f"{fmt_count(n, 'run')} found, two variants needed"})
    if params_dir is not None and Path(params_dir).is_dir():
        pdir = Path(params_dir)
        for y in layout.params_files(pdir):
            run_dir = store.root / layout.run_id(y, pdir)
            if not (run_dir / "meta.json").is_file():
                out.append({"what": f"params/{y.relative_to(pdir).as_posix()}",
                            "detail": "no finished run in "
                                      f"{layout.relative_path(run_dir, layout.project_root())}"})
    for run_id, why in store.skipped.items():
        out.append({"what": f"run folder {run_id}", "detail": f"left out: {why}"})
    return pd.DataFrame(out, columns=["what", "detail"])


def _replica_expected(params_dir: str | Path | None) -> bool:
    return params_dir is not None and (Path(params_dir) / "variants" / f"{REPLICA}.yaml").is_file()
