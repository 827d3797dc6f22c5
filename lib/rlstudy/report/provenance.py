"""Timing and provenance: each run's wall time, the sweep's elapsed time, commits,
versions and machines.
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from datetime import datetime
from typing import Any

import numpy as np
import pandas as pd

from rlstudy import algorithms
from rlstudy.report.store import RunStore, trained_runs
from rlstudy.report.text import fmt_minutes
from rlstudy.results import package_versions
from rlstudy.stats import is_number

__all__ = ["timing_table", "timing_summary", "elapsed_s", "busy_s", "provenance_table",
           "machines"]


def timing_table(store: RunStore) -> pd.DataFrame:
    """Wall time per run (all its seeds train at once, as one stack); env steps are summed
    over the run's seeds."""
    r = store.runs.copy()
    if r.empty:
        return pd.DataFrame(columns=["run", "table", "figure", "seeds", "episodes", "device",
                                     "wall time (min)", "env steps", "env steps/s"])
    r = r.sort_values(["algorithm", "env", "table", "row", "figure", "run_id"],
                      na_position="last")
    return pd.DataFrame({
        "run": r["run_id"],
        "table": [f"{int(t)}.{int(w)}" if is_number(t) else "–"
                  for t, w in zip(r["table"], r["row"])],
        "figure": [str(int(f)) if is_number(f) else "–" for f in r["figure"]],
        "seeds": r["n_seeds"], "episodes": [f"{int(e):,}" for e in r["episodes_run"]],
        "device": r["device"],
        "wall time (min)": [f"from {src}" if isinstance(src, str) else fmt_minutes(w)
                            for w, src in zip(r["wall_time_s"].astype(float), r["results_from"])],
        "env steps": [f"{int(n):,}" if not np.isnan(n) else "–"
                      for n in r["seed_steps"].astype(float)],
        "env steps/s": ["–" if isinstance(src, str) or not w else f"{n / w:,.0f}"
                        for n, w, src in zip(r["seed_steps"].astype(float),
                                             r["wall_time_s"].astype(float), r["results_from"])],
    }).reset_index(drop=True)


def _spans(metas: Iterable[dict[str, Any]]) -> list[tuple[float, float]]:
    """(start, finish) in epoch seconds of every timed run: its finish minus its training."""
    return sorted((datetime.fromisoformat(m["finished_at"]).timestamp()
                   - float(m.get("wall_time_s") or 0.0),
                   datetime.fromisoformat(m["finished_at"]).timestamp())
                  for m in metas if m.get("finished_at"))


def elapsed_s(metas: Iterable[dict[str, Any]]) -> float | None:
    """Seconds from the earliest run's start (its finish minus its training time) to the
    latest run's finish; None without timestamps. Counts no notebook start-up, so it reads
    a little under the sweep's own total."""
    spans = _spans(metas)
    if not spans:
        return None
    return max(b for _, b in spans) - spans[0][0]


def busy_s(metas: Iterable[dict[str, Any]]) -> float | None:
    """Wall-clock seconds during which at least one run trained (the union of the runs'
    training spans): the elapsed time less the pauses between sweeps; None without
    timestamps."""
    spans = _spans(metas)
    if not spans:
        return None
    total, (start, end) = 0.0, spans[0]
    for a, b in spans[1:]:
        if a > end:
            total += end - start
            start, end = a, b
        else:
            end = max(end, b)
    return total + end - start


def machines(store: RunStore) -> str:
    """The kinds of machine a store's trained runs were made on, in words, most runs first:
    the CPU model and vector extensions where the records have them, else the platform's
    kernel build ('v2771', named by the machines' platform strings)."""
    kinds: dict[str, int] = {}
    for meta in store.meta.values():
        if meta.get("results_from"):
            continue
        m: dict[str, Any] = meta.get("machine") or {}
        if m.get("cpu"):
            kind = f"{m['cpu']} with {', '.join(m.get('vector') or []) or 'no AVX2'}"
        else:
            platform = str(m.get("platform", "?"))
            build = next((part for part in platform.split("-") if part.startswith("v")
                          and part[1:].isdigit()), platform)
            kind = f"the {build} machines (no CPU facts recorded)"
        kinds[kind] = kinds.get(kind, 0) + 1
    return "; ".join(f"{k}: {n} runs" for k, n in sorted(kinds.items(), key=lambda x: -x[1]))


def provenance_table(store: RunStore, profile: str) -> pd.DataFrame:
    """Where the numbers come from: commits, versions, machines, dates, profile, total time.
    No build date: the same runs give the same table (the runs' own dates are in it)."""
    metas = list(store.meta.values())

    def uniq(values: Iterable[Any]) -> str:
        vals = sorted({json.dumps(v, sort_keys=True) if not isinstance(v, str) else v
                       for v in values if v is not None})
        return "; ".join(vals) if vals else "–"

    versions: dict[str, set[str]] = {}
    for m in metas:
        for k, v in (m.get("versions") or {}).items():
            versions.setdefault(k, set()).add(str(v))
    finished = sorted(m["finished_at"] for m in metas if m.get("finished_at"))
    total = float(np.nansum([m.get("wall_time_s") or 0.0 for m in metas]))
    span, busy = elapsed_s(metas), busy_s(metas)
    rows = [
        ("profile (the settings the runs were trained with)", profile),
        ("runs", str(len(metas))),
        ("training time summed over the runs (one core each)",
         f"{fmt_minutes(total)} min"),
        ("wall time while at least one run trained",
         "–" if busy is None else f"{fmt_minutes(busy)} min (runs trained side by side)"),
        ("first run's start to last run's finish",
         "–" if span is None else f"{fmt_minutes(span)} min (pauses between sweeps included)"),
        ("runs finished", f"{finished[0]} … {finished[-1]}" if finished else "–"),
        ("git commits of the runs (each run's is in its record)",
         uniq(m.get("git_commit") for m in metas)),
        ("machines of the runs", uniq(_machine(m.get("machine")) for m in metas)),
        ("what reproduces where", f"made on {machines(store) or 'no recorded machine'}; the "
         "same config and seed give the same returns bit for bit on one kind of CPU in one "
         "environment (make verify retrains every run and says which do here), not across "
         "kinds"),
        ("devices", uniq(m.get("device") for m in metas)),
    ]
    rows += [(f"version: {k} (runs)", "; ".join(sorted(v))) for k, v in sorted(versions.items())]
    rows += [(f"version: {k} (report)", v) for k, v in sorted(package_versions().items())
             if k in ("python", "rlstudy", "pandas", "matplotlib", "seaborn", "nbconvert",
                      "papermill", "weasyprint")]
    return pd.DataFrame(rows, columns=["item", "value"])


def timing_summary(store: RunStore) -> pd.DataFrame:
    """Training time per part of the study (algorithm, env; the replica and the ablations
    apart): runs, seeds trained, minutes of training summed, and env steps per second summed
    over a run's seeds (runs that take their seeds from a wider run are not counted twice)."""
    r = trained_runs(store)
    if r.empty:
        return pd.DataFrame(columns=["Part", "Runs", "Seeds", "Training (min)", "Env steps/s"])
    r["part"] = [f"{algorithms.label(a)}, {e} ({p})"
                 for a, e, p in zip(r["algorithm"], r["env"], r["part"])]
    g = r.groupby("part", sort=True)
    return pd.DataFrame({
        "Part": list(g.groups),
        "Runs": g.size().to_numpy(),
        "Seeds": g["n_seeds"].sum().to_numpy(),
        "Training (min)": [fmt_minutes(w) for w in g["wall_time_s"].sum().to_numpy(float)],
        "Env steps/s": [f"{n / w:,.0f}" if w else "–" for n, w in
                    zip(g["seed_steps"].sum().to_numpy(float),
                        g["wall_time_s"].sum().to_numpy(float))],
    })


def _machine(machine: dict[str, Any] | None) -> str | None:
    """'2 CPUs, x86_64, Linux-6.18..., AMD EPYC (avx2)' from a run's machine record (the
    CPU and its vector extensions where the record has them)."""
    if not machine:
        return None
    cpu = machine.get("cpu")
    if cpu and "vector" in machine:
        cpu = f"{cpu} ({', '.join(machine['vector']) or 'no AVX2'})"
    return ", ".join(str(x) for x in (f"{machine.get('cpus')} CPUs", machine.get("processor"),
                                      machine.get("platform"), cpu) if x)
