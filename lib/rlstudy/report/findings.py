"""The findings as data, beside the report: ``claims.csv`` (one line per check, both codes'
outcomes) and ``rows.csv`` (one line per table row, ours and the replica's regret). Both
read facts computed elsewhere (the checks' results, :func:`tables.reproduction`) and write
them exactly, so the same runs give the same bytes.
"""

from __future__ import annotations

import math
import os
import tempfile
from pathlib import Path
from typing import Any

import pandas as pd

from rlstudy.report.claim_specs import spec_of_id
from rlstudy.report.claims import Claim
from rlstudy.report.explain import checked_claims
from rlstudy.report.failures import Failures, row_failures
from rlstudy.report.store import RunStore
from rlstudy.report.tables import reproduction

__all__ = ["CLAIM_COLUMNS", "ROW_COLUMNS", "claims_frame", "rows_frame", "write_findings"]

CLAIM_COLUMNS = ["claim_id", "claim", "said_in", "reads", "direction", "margin", "quantity",
                 "runs", "n_a", "n_b", "estimate", "low",
                 "high", "clipped", "test", "p", "p_holm", "outcome_ours", "outcome_replica",
                 "estimate_replica", "low_replica", "high_replica", "p_replica",
                 "p_holm_replica", "n_a_replica", "n_b_replica", "replica_not_checked",
                 "seeds_needed", "runs_needed", "minutes_needed", "seeds_needed_replica",
                 "runs_needed_replica", "minutes_needed_replica"]
#: outcome_replica where the replica's runs cannot check a claim (replica_not_checked: why)
NOT_CHECKED = "not checked"
ROW_COLUMNS = ["table", "row", "published", "ours_mean", "ours_sd", "ours_low", "ours_high",
               "replica_mean", "replica_sd", "replica_low", "replica_high", "n_seeds",
               "n_learned", "learned_low", "learned_high", "replica_n_seeds",
               "replica_n_learned", "replica_learned_low", "replica_learned_high"]


def _num(x: float) -> float | None:
    """A finite number, or None (an empty cell)."""
    return float(x) if x is not None and math.isfinite(float(x)) else None


def need(c: Claim, store: RunStore | None) -> dict[str, Any]:
    """What deciding an undecided claim would take: ``seeds_needed`` per side (its unit:
    seeds, or repeats for a timing) at the worst-case Holm level, ``runs_needed`` (the runs
    it reads, each retrained with that many seeds; none for more timing repeats) and
    ``minutes_needed`` (their training time per seed, from their own wall time, times the
    seeds they lack; unknown without a store). Empty where it is decided or no number fits."""
    n = c.seeds_needed
    if n is None:
        return {"seeds_needed": None, "runs_needed": None, "minutes_needed": None}
    if c.result.unit != "seeds a side" or not c.runs:
        return {"seeds_needed": n, "runs_needed": None, "minutes_needed": None}
    minutes = 0.0
    for r in c.runs:
        if store is None or r not in store.runs.index:
            minutes = math.nan
            break
        row = store.runs.loc[r]
        per_seed = (float(row["time_per_step_s"] or math.nan) * float(row["seed_steps"] or 0)
                    / max(1, int(row["n_seeds"]))) if row["results_from"] else \
            float(row["wall_time_s"] or math.nan) / max(1, int(row["n_seeds"]))
        minutes += per_seed * max(0, n - int(row["n_seeds"])) / 60
    return {"seeds_needed": n, "runs_needed": len(c.runs), "minutes_needed": _num(minutes)}


def claims_frame(ours: list[Claim], replica: list[Claim] | None = None,
                 store: RunStore | None = None) -> pd.DataFrame:
    """One line per check of ours (:data:`CLAIM_COLUMNS`): its result, Holm's p over the
    list, the headline outcomes on our runs and on the replica's (matched by id), and the
    replica's own estimate, interval, p, Holm's p and seeds per side, so that both codes'
    verdicts can be audited; where the replica's runs cannot check a claim, its outcome is
    :data:`NOT_CHECKED` and ``replica_not_checked`` says why. ``runs``: the runs each code's
    check read, ours then the replica's, ';'-separated."""
    by = {c.id: c for c in replica or []}
    checked = checked_claims(replica or [])
    rows = []
    for c in ours:
        r, q = c.result, checked.get(c.id)
        row = {"claim_id": c.id, "claim": c.text, **_spec_fields(c), "quantity": r.quantity,
               "runs": ";".join(c.runs + (q.runs if q else ())), "n_a": r.n_a,
               "n_b": r.n_b, "estimate": _num(r.estimate), "low": _num(r.low),
               "high": _num(r.high), "clipped": r.clipped, "test": r.test,
               "p": _num(r.p), "p_holm": _num(c.p_holm), "outcome_ours": c.verdict,
               "outcome_replica": q.verdict if q else NOT_CHECKED,
               "replica_not_checked": "" if q else _why_unchecked(by.get(c.id)),
               **need(c, store)}
        if q is not None:
            qr = q.result
            row.update(estimate_replica=_num(qr.estimate), low_replica=_num(qr.low),
                       high_replica=_num(qr.high), p_replica=_num(qr.p),
                       p_holm_replica=_num(q.p_holm), n_a_replica=qr.n_a, n_b_replica=qr.n_b,
                       **{f"{k}_replica": v for k, v in need(q, store).items()})
        rows.append(row)
    return pd.DataFrame(rows, columns=CLAIM_COLUMNS)


def _spec_fields(c: Claim) -> dict[str, str]:
    """Where the original says a claim, what each code's check reads, the direction and the
    margin its words give: from its spec (empty for a claim that has none)."""
    try:
        s = spec_of_id(c.id, c.section)
    except (KeyError, IndexError):
        return {"said_in": "", "reads": "", "direction": "", "margin": ""}
    return {"said_in": c.text[len(c.words):].strip(" .()") if c.words else "",
            "reads": s.reads, "direction": s.direction, "margin": s.margin}


def _why_unchecked(q: Claim | None) -> str:
    """Why the replica's runs do not check a claim (one line)."""
    if q is None:
        return "the replica has no check of this claim"
    if q.awaiting:
        return f"awaiting the replica's runs: {q.awaiting}"
    return q.result.reason or "not testable from the replica's runs"


def rows_frame(store: RunStore) -> pd.DataFrame:
    """One line per table row (:data:`ROW_COLUMNS`): the published regret, ours and the
    replica's mean, sd and 95% t interval of per-seed regret (summed over the row's
    episodes), and for each code the row's seeds, how many learn (not
    :func:`metrics.never_learned`) and the exact 95% interval of that fraction (empty cells
    where the replica has no run)."""
    rep = reproduction(store)
    failures = {f.name: f for f in row_failures(store)}
    out = []
    for _, r in rep.iterrows():
        f = failures[str(r["name"])]
        ci, rci = r["ours_ci"], r["replica_ci"]
        out.append({"table": int(r["table"]), "row": int(r["row"]),
                    "published": _num(r["published"]), "ours_mean": _num(r["ours_mean"]),
                    "ours_sd": _num(r["ours_std"]), "ours_low": _num(ci.low),
                    "ours_high": _num(ci.high), "replica_mean": _num(r["replica_mean"]),
                    "replica_sd": _num(r["replica_std"]),
                    "replica_low": _num(rci.low) if rci is not None else None,
                    "replica_high": _num(rci.high) if rci is not None else None,
                    **_learned(f.ours, ""), **_learned(f.replica, "replica_")})
    return pd.DataFrame(out, columns=ROW_COLUMNS)


def _learned(f: Failures | None, prefix: str) -> dict[str, float | None]:
    """``{prefix}n_seeds``, ``{prefix}n_learned`` and the exact interval of the fraction that
    learns (``{prefix}learned_low/high``) from a run's :class:`Failures`; all None for a run
    that is not there."""
    keys = [f"{prefix}{k}" for k in ("n_seeds", "n_learned", "learned_low", "learned_high")]
    if f is None:
        return dict.fromkeys(keys)
    ci = f.rate  # of the seeds that never learn: the fraction that learns is its complement
    return dict(zip(keys, (f.seeds, f.seeds - f.dead, 1 - ci.high, 1 - ci.low)))


#: significant digits of a float in claims.csv and rows.csv
DIGITS = 12


def _write(frame: pd.DataFrame, path: Path) -> None:
    """Write ``frame`` as CSV to ``path`` atomically; floats to :data:`DIGITS` significant
    digits, so that the file is the same on every machine (a regression's last digits
    follow the BLAS it ran on)."""
    fd, tmp = tempfile.mkstemp(prefix=f".tmp-{path.stem}-", suffix=".csv", dir=path.parent)
    os.close(fd)
    try:
        frame.to_csv(tmp, index=False, lineterminator="\n", float_format=f"%.{DIGITS}g")
        Path(tmp).chmod(0o644)
        os.replace(tmp, path)
    finally:
        Path(tmp).unlink(missing_ok=True)


def write_findings(out_dir: str | Path, store: RunStore, ours: list[Claim],
                   replica: list[Claim] | None = None) -> dict[str, Path]:
    """Write claims.csv and rows.csv into ``out_dir``; returns their paths."""
    d = Path(out_dir)
    d.mkdir(parents=True, exist_ok=True)
    paths = {"claims": d / "claims.csv", "rows": d / "rows.csv"}
    _write(claims_frame(ours, replica, store), paths["claims"])
    _write(rows_frame(store), paths["rows"])
    return paths
