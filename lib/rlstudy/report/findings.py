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

import pandas as pd

from rlstudy.report.claims import Claim
from rlstudy.report.store import RunStore
from rlstudy.report.tables import reproduction

__all__ = ["CLAIM_COLUMNS", "ROW_COLUMNS", "claims_frame", "rows_frame", "write_findings"]

CLAIM_COLUMNS = ["claim_id", "claim", "quantity", "runs", "n_a", "n_b", "estimate", "low",
                 "high", "clipped", "test", "p", "p_holm", "outcome_ours", "outcome_replica"]
ROW_COLUMNS = ["table", "row", "published", "ours_mean", "ours_sd", "ours_low", "ours_high",
               "replica_mean", "replica_sd", "replica_low", "replica_high", "n_seeds",
               "n_learned"]


def _num(x: float) -> float | None:
    """A finite number, or None (an empty cell)."""
    return float(x) if x is not None and math.isfinite(float(x)) else None


def claims_frame(ours: list[Claim], replica: list[Claim] | None = None) -> pd.DataFrame:
    """One line per check of ours (:data:`CLAIM_COLUMNS`): its result, Holm's p over the
    list, and the headline outcomes on our runs and on the replica's (matched by id; empty
    where the replica does not check it). ``runs``: ours then the replica's, ';'-separated."""
    by = {c.id: c for c in replica or []}
    rows = []
    for c in ours:
        r, q = c.result, by.get(c.id)
        rows.append({"claim_id": c.id, "claim": c.text, "quantity": r.quantity,
                     "runs": ";".join(c.runs + (q.runs if q else ())), "n_a": r.n_a,
                     "n_b": r.n_b, "estimate": _num(r.estimate), "low": _num(r.low),
                     "high": _num(r.high), "clipped": r.clipped, "test": r.test,
                     "p": _num(r.p), "p_holm": _num(c.p_holm), "outcome_ours": c.verdict,
                     "outcome_replica": q.verdict if q else ""})
    return pd.DataFrame(rows, columns=CLAIM_COLUMNS)


def rows_frame(store: RunStore) -> pd.DataFrame:
    """One line per table row (:data:`ROW_COLUMNS`): the published regret, ours and the
    replica's mean, sd and 95% t interval of per-seed regret (summed over the row's
    episodes), the row's seeds and how many of ours learn."""
    rep = reproduction(store)
    out = []
    for _, r in rep.iterrows():
        ci, rci = r["ours_ci"], r["replica_ci"]
        out.append({"table": int(r["table"]), "row": int(r["row"]),
                    "published": _num(r["published"]), "ours_mean": _num(r["ours_mean"]),
                    "ours_sd": _num(r["ours_std"]), "ours_low": _num(ci.low),
                    "ours_high": _num(ci.high), "replica_mean": _num(r["replica_mean"]),
                    "replica_sd": _num(r["replica_std"]),
                    "replica_low": _num(rci.low) if rci is not None else None,
                    "replica_high": _num(rci.high) if rci is not None else None,
                    "n_seeds": int(r["seeds"]),
                    "n_learned": int(r["seeds"]) - int(r["never_learned"])})
    return pd.DataFrame(out, columns=ROW_COLUMNS)


def _write(frame: pd.DataFrame, path: Path) -> None:
    """Write ``frame`` as CSV to ``path`` atomically; numbers as Python writes them (the
    shortest text that reads back to the same float)."""
    fd, tmp = tempfile.mkstemp(prefix=f".tmp-{path.stem}-", suffix=".csv", dir=path.parent)
    os.close(fd)
    try:
        frame.to_csv(tmp, index=False, lineterminator="\n")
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
    _write(claims_frame(ours, replica), paths["claims"])
    _write(rows_frame(store), paths["rows"])
    return paths
