"""The conclusions across kinds of CPU: the committed runs beside the same runs retrained on
another kind of CPU (a profile of its own, named ``cpu-<kind>``: same code, configs and seeds;
what differs is how the CPU's kernels round, which the learning dynamics amplify). Per table
row, whether the retrained mean regret lies inside the committed 95% interval; per claim, the
verdict on both, for our code and the replica's. Facts, then words; no torch here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from rlstudy import layout
from rlstudy.report.claims import Claim
from rlstudy.report.explain import checked_claims
from rlstudy.report.provenance import machines
from rlstudy.report.store import RunStore, load_runs
from rlstudy.report.tables import reproduction
from rlstudy.report.text import fmt_regret

__all__ = ["CROSS_PREFIX", "cross_profiles", "CrossCpu", "cross_cpu_facts", "cross_cpu_table",
           "cross_cpu_sentence", "load_cross"]

#: profiles whose runs retrain the study and the replica on another kind of CPU
CROSS_PREFIX = "cpu-"


def cross_profiles(params_root: str | Path = "params") -> list[str]:
    """The profiles (``params/profiles/cpu-*.yaml``) that retrain the study on another CPU."""
    return [p for p in layout.profile_names(params_root) if p.startswith(CROSS_PREFIX)]


@dataclass(frozen=True)
class CrossCpu:
    """The comparison: the two stores' machines, one line per table row (``rows``) and per
    claim (``claims``), and the counts the sentence names."""

    committed: str
    retrained: str
    rows: pd.DataFrame  # name, ours/replica committed interval, retrained mean, inside
    claims: pd.DataFrame  # id, claim, ours committed/retrained, replica committed/retrained
    ours_held: tuple[int, int]  # rows whose retrained mean lies inside the committed interval
    replica_held: tuple[int, int]
    ours_same: tuple[int, int]  # claims with the same verdict on both
    replica_same: tuple[int, int]
    same_kind: int = 0  # runs whose committed record names the retrain's kind of CPU too


def _held(ci: Any, mean: float) -> bool | None:
    if ci is None or not math.isfinite(mean):
        return None
    return not ci.excludes(mean)


def cross_cpu_facts(committed: RunStore, retrained: RunStore,
              claims: tuple[list[Claim], list[Claim]],
              retrained_claims: tuple[list[Claim], list[Claim]]) -> CrossCpu:
    """Compare ``committed`` with ``retrained`` (the same runs on another kind of CPU): the
    claims of each are (ours, the replica's) as :func:`check_claims` makes them."""
    a, b = (f.set_index("name") if "name" in f else f
            for f in (reproduction(committed), reproduction(retrained)))
    rows = []
    for name in a.index:
        r = a.loc[name]
        q = b.loc[name] if name in b.index else None
        line: dict[str, Any] = {"Row": name}
        for side in ("ours", "replica"):
            mean = float(q[f"{side}_mean"]) if q is not None else math.nan
            line[side] = (r[f"{side}_ci"], mean, _held(r[f"{side}_ci"], mean))
        rows.append(line)
    frame = pd.DataFrame(rows)

    def held(side: str) -> tuple[int, int]:
        known = [h for _, _, h in frame[side]] if not frame.empty else []
        return sum(h is True for h in known), sum(h is not None for h in known)

    def verdicts(pair: tuple[list[Claim], list[Claim]]) -> tuple[dict[str, str], dict[str, str]]:
        """Each code's headline verdicts of the claims its runs check (by id)."""
        ours, rep = pair
        return ({c.id: c.verdict for c in checked_claims(ours).values()},
                {c.id: c.verdict for c in checked_claims(rep).values()})

    (oa, ra), (ob, rb) = verdicts(claims), verdicts(retrained_claims)
    words = {c.id: c.text for c in claims[0]}
    lines = [{"id": cid, "claim": words[cid], "ours": oa.get(cid), "ours_retrained": ob.get(cid),
              "replica": ra.get(cid), "replica_retrained": rb.get(cid)} for cid in words]
    cl = pd.DataFrame(lines, columns=["id", "claim", "ours", "ours_retrained", "replica",
                                      "replica_retrained"])

    def same(x: str, y: str) -> tuple[int, int]:
        both = cl[cl[x].notna() & cl[y].notna()]
        return int((both[x] == both[y]).sum()), len(both)

    def kind(meta: dict[str, Any]) -> tuple[Any, ...]:
        m = meta.get("machine") or {}
        return (m.get("cpu"), tuple(sorted(m.get("vector") or [])))

    same_kind = sum(1 for r, meta in retrained.meta.items() if r in committed.meta
                    and kind(meta)[0] and kind(meta) == kind(committed.meta[r])
                    and meta.get("files") and meta.get("files") == committed.meta[r].get("files"))
    return CrossCpu(machines(committed), machines(retrained), frame, cl, held("ours"),
                    held("replica"), same("ours", "ours_retrained"),
                    same("replica", "replica_retrained"), same_kind)


def _cell(ci: Any, mean: float, held: bool | None) -> str:
    if ci is None:
        return "–"
    mark = {True: "inside", False: "outside", None: "not retrained"}[held]
    got = fmt_regret(mean) if math.isfinite(mean) else "–"
    return f"{fmt_regret(ci.low)}–{fmt_regret(ci.high)}: {got}, {mark}"


def cross_cpu_table(x: CrossCpu) -> tuple[pd.DataFrame, pd.DataFrame]:
    """(per table row: the committed 95% interval, the retrained mean and whether it lies
    inside, for ours and the replica; the claims whose verdict differs between the two, on
    either code)."""
    rows = pd.DataFrame({"Row": x.rows["Row"],
                         "Ours: committed 95% interval: retrained mean": [
                             _cell(*v) for v in x.rows["ours"]],
                         "Replica: committed 95% interval: retrained mean": [
                             _cell(*v) for v in x.rows["replica"]]}) if not x.rows.empty \
        else pd.DataFrame()
    c = x.claims.fillna("")

    def differs(a: str, b: str) -> pd.Series:  # both runs check it, and the verdicts differ
        return (c[a] != "") & (c[b] != "") & (c[a] != c[b])

    moved = c[differs("ours", "ours_retrained") | differs("replica", "replica_retrained")]

    def pair(a: str, b: str) -> str:
        return f"{a or 'not checked'} → {b or 'not checked'}"

    claims = pd.DataFrame({"Claim": moved["claim"],
                           "Ours: committed → retrained": [
                               pair(a, b) for a, b in zip(moved["ours"], moved["ours_retrained"])],
                           "Replica: committed → retrained": [
                               pair(a, b) for a, b in zip(moved["replica"],
                                                          moved["replica_retrained"])]})
    return rows, claims


def cross_cpu_sentence(x: CrossCpu) -> str:
    """What holds across the two kinds of CPU, in one paragraph."""
    (ok, on), (rk, rn) = x.ours_held, x.replica_held
    (om, omn), (rm, rmn) = x.ours_same, x.replica_same
    return (f"Retrained on another kind of CPU ({x.retrained}) with the same code, configs and "
            f"seeds as the committed runs ({x.committed}), a seed's returns part from the "
            f"committed ones after some episodes (the kernels round differently and learning "
            f"amplifies it). What holds: the retrained mean regret lies inside the committed "
            f"95% interval on {ok} of {on} table rows of ours and {rk} of {rn} of the "
            f"replica's; {om} of {omn} verdicts on our code and {rm} of {rmn} on the "
            f"replica's are the same (of the claims both runs check)"
            + (f"; {x.same_kind} of the retrained runs were made on this kind for the "
               f"committed study too, and are the same files" if x.same_kind else "") + ".")


def load_cross(params_root: str | Path, reports: str | Path = "reports"
               ) -> dict[str, RunStore]:
    """{profile: its store} of every cross-CPU profile with finished runs."""
    out = {}
    for p in cross_profiles(params_root):
        root = layout.resolve(layout.runs_root(p, reports))
        if root.is_dir():
            store = load_runs(root)
            if not store.runs.empty:
                out[p] = store
    return out
