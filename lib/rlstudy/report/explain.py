"""What explains the original's numbers: per table row, published against the replica (the
original's code, every defect on) and our corrected code; for a row the replica misses,
the single defect that moves our run closest to the published value (the ablations); and
the original's claims re-checked on the replica, beside ours.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import pandas as pd

from rlstudy.report.ablations import ABLATIONS, reference
from rlstudy.report.claims import Claim
from rlstudy.report.numbering import REPORT, Numbering
from rlstudy.report.original import DEFECT_NAMES, INFERENCES
from rlstudy.report.plan import reading
from rlstudy.report.store import RunStore
from rlstudy.report.tables import reproduction
from rlstudy.report.text import fmt_regret, fmt_return

__all__ = ["single_defects", "closest_single", "Missed", "missed_rows", "explain_table",
           "unexplained_sentences",
           "claims_compared", "checked_claims", "checkable_claims", "changed_claims",
           "compared_sentence", "inferences_table", "replica_gap"]


def single_defects(store: RunStore) -> dict[str, list[tuple[str, str]]]:
    """Run id of a corrected table-row run -> [(label, run id)] of the finished ablation runs
    that switch on one defect of the original's code alone in it (not the open choices, not
    "no baseline"), each run once."""
    out: dict[str, list[tuple[str, str]]] = {}
    for ab in ABLATIONS:
        for g in ab.groups:
            for v in g.variants:
                ref = reference(g, v)
                if v.defect is None or ref is None or v.run not in store.returns:
                    continue
                base = g.published_row if ref is g.variants[0] and g.published_row else ref.run
                entry = (f"defect {v.defect} ({DEFECT_NAMES[v.defect]}, {v.label})"
                         if v.label != DEFECT_NAMES[v.defect] else
                         f"defect {v.defect} ({v.label})", v.run)
                if v.run not in {r for _, r in out.setdefault(base, [])}:
                    out[base].append(entry)
    return out


def _per_episode(store: RunStore, run_id: str) -> float:
    return float(store.seed_regrets(run_id).mean() / store.matrix(run_id).shape[1])


def closest_single(store: RunStore, row: pd.Series,
                   singles: dict[str, list[tuple[str, str]]]) -> tuple[str, float] | None:
    """For a row of :func:`~rlstudy.report.tables.reproduction`: (label, regret per episode)
    of the single-defect run of its configuration whose mean regret per episode comes
    closest to the published value; None without such a run or a published value."""
    options = singles.get(row["run_id"], [])
    if not options or not math.isfinite(row["published_per_episode"]):
        return None
    pub = float(row["published_per_episode"])
    label, run = min(options, key=lambda o: abs(_per_episode(store, o[1]) - pub))
    return label, _per_episode(store, run)


@dataclass(frozen=True)
class Missed:
    """A table row whose published value the replica's 95% interval misses: its name, the
    side the replica is on ('below' / 'above'), the gap from that interval to the published
    value (:func:`replica_gap`), whether our corrected run's interval holds it, and the
    single-defect run closest to it (:func:`closest_single`; None: none)."""

    name: str
    side: str
    gap: float
    ours_within: bool
    closest: tuple[str, float] | None


def missed_rows(store: RunStore) -> tuple[Missed, ...]:
    """Every row of :func:`~rlstudy.report.tables.reproduction` the replica misses, in the
    tables' order. Computed once per store."""
    def derive(store: RunStore) -> tuple[Missed, ...]:
        rep, singles = reproduction(store), single_defects(store)
        return tuple(Missed(str(r["name"]), str(r["replica_position"]), replica_gap(r),
                            r["ours_position"] == "within", closest_single(store, r, singles))
                     for _, r in rep.iterrows() if r["replica_position"] in ("below", "above"))

    return store.derived("missed_rows", derive)


def _closest_text(m: Missed | None, published_per_episode: float) -> str:
    """The explain table's last cell: what closes the gap of a row the replica misses."""
    if m is None:
        return "–"
    if m.ours_within:
        return "none needed: our corrected run's interval holds the published value"
    if m.closest is None:
        return "no single-defect run of this row (its defects only all at once, in the replica)"
    label, value, pub = *m.closest, published_per_episode
    return (f"{label}: {fmt_return(value)} per episode vs published {fmt_return(pub)} (gap "
            f"{fmt_return(value - pub, signed=True)})")


def explain_table(store: RunStore, missed_only: bool = False) -> pd.DataFrame:
    """One line per table row: published, replica and corrected regret (mean ± std over
    seeds), whether the published value lies in the replica's 95% interval, and for a row
    it does not (:func:`missed_rows`): the single-defect run closest to the published value
    (per episode) and the gap that remains. ``missed_only``: just the rows the replica
    misses (the others say nothing Tables 1-8 do not)."""
    rep = reproduction(store)
    if rep.empty:
        return pd.DataFrame()
    missed = {m.name: m for m in missed_rows(store)}
    rows = []
    for _, r in rep.iterrows():
        if missed_only and r["name"] not in missed:
            continue
        rows.append({
            "Row": r["name"], "Configuration": r["configuration"],
            "Published": fmt_regret(r["published"]),
            "Replica": (f"{fmt_regret(r['replica_mean'])} ± {fmt_regret(r['replica_std'])}"
                        if math.isfinite(r["replica_mean"]) else "not run yet"),
            "Corrected": f"{fmt_regret(r['ours_mean'])} ± {fmt_regret(r['ours_std'])}",
            "Replica holds it?": {"within": "yes", "below": "no (lower)",
                                  "above": "no (higher)", "–": "–"}[r["replica_position"]],
            "Closest single defect (per episode)": _closest_text(
                missed.get(r["name"]), float(r["published_per_episode"]))})
    return pd.DataFrame(rows)


def replica_gap(row: pd.Series) -> float:
    """For a row of :func:`~rlstudy.report.tables.reproduction` whose published value lies
    outside the replica's 95% interval: how far that interval stays from it (>= 0)."""
    ci, pub = row["replica_ci"], float(row["published"])
    return abs((ci.high if row["replica_position"] == "below" else ci.low) - pub)


def unexplained_sentences(store: RunStore) -> list[str]:
    """One sentence per table row whose published value lies outside the replica's 95%
    interval (:func:`missed_rows`): how far the replica's interval stays from it, the single
    defect that comes closest (the explain table's choice), and the gap no defect we know
    explains."""
    rep = reproduction(store)
    by_name = {str(r["name"]): r for _, r in rep.iterrows()}
    out = []
    for m in missed_rows(store):
        r = by_name[m.name]
        ci, pub = r["replica_ci"], float(r["published"])
        head = (f"{m.name}: the replica's {fmt_regret(r['replica_mean'])} "
                f"[{fmt_regret(ci.low)}, {fmt_regret(ci.high)}] is {m.side} the published "
                f"{fmt_regret(pub)}")
        if m.ours_within:
            oc = r["ours_ci"]
            out.append(f"{head}, and our corrected run's interval [{fmt_regret(oc.low)}, "
                       f"{fmt_regret(oc.high)}] holds it: no defect is needed to explain it.")
            continue
        what = (f"; of the single defects, {m.closest[0]} comes closest, to "
                f"{fmt_regret(m.closest[1] * r['episodes'])}" if m.closest is not None else
                "; no single-defect run of this row exists")
        rest = (f"even all defects at once stay at least {fmt_regret(m.gap)} short of it "
                f"(the replica's interval to the published value): a gap no defect we know "
                f"explains" if m.side == "below" else
                f"all defects at once overshoot it by at least {fmt_regret(m.gap)} (the "
                f"replica's interval to the published value): the original's run did better "
                f"than its own code does here")
        out.append(f"{head}{what}; {rest}.")
    return out


def claims_compared(ours: list[Claim], replica: list[Claim], changed_only: bool = False
                    ) -> pd.DataFrame:
    """The report's claims table, one row per claim: the original's words, where it is
    checked, our estimate and the replica's with their 95% intervals, the headline verdicts on
    our corrected runs and on the replica's (matched by claim id; "not checked" where the
    replica has no runs for it) and the plain reading of the pair
    (:func:`rlstudy.report.plan.reading`);
    ``changed_only``: just those whose verdicts differ (:func:`changed_claims`)."""
    by = checked_claims(replica)
    rows = []
    for c in ours:
        q = by.get(c.id)
        if changed_only and (q is None or q.verdict == c.verdict):
            continue
        rows.append({"Claim (the original's words)": c.text,
                     "Checked on": c.section.replace(" on ", ", "),
                     "Our estimate [95% CI]": c.estimate,
                     "The replica's estimate": q.estimate if q else "–", "Our code": c.verdict,
                     "The original's code": q.verdict if q else "not checked",
                     "Reading": reading(c.kind, c.verdict, q.verdict if q else None)})
    return pd.DataFrame(rows)


def compared_sentence(ours: list[Claim], replica: list[Claim], refs: Numbering = REPORT) -> str:
    """'Under the original's own code, 9 of the 33 claims get another verdict than under ours
    (3 cannot be checked on the replica's runs); Table 10 reads each pair.'"""
    by = checked_claims(replica)
    changed = changed_claims(ours, replica)
    unchecked = sum(c.id not in by for c in ours)
    return (f"Under the original's own code, {len(changed)} of the {len(ours)} claims get "
            f"another verdict than under ours ({unchecked} cannot be checked on the replica's "
            f"runs); {refs.ref('claims')} reads each pair.")


def inferences_table(claims: list[Claim]) -> pd.DataFrame:
    """Every sentence of the original's inferences (:data:`INFERENCES`) with the checks that
    cover it and their verdicts on our runs, or why none does."""
    by = {c.id: c for c in claims}
    rows = []
    for inf in INFERENCES:
        said = "; ".join(f"{cid.split('/', 1)[1]}: {by[cid].verdict}" for cid in inf.checks
                         if cid in by)
        rows.append({"Part": inf.section.replace(" on ", ", "), "The original infers": inf.words,
                     "Checked by (our verdict)": said or f"not tested: {inf.untested}"})
    return pd.DataFrame(rows)


def checked_claims(claims: list[Claim]) -> dict[str, Claim]:
    """The claims that could be checked (their runs exist and they are testable), by id."""
    return {c.id: c for c in claims if not c.awaiting and c.result.test != "none"}


def checkable_claims(ours: list[Claim], replica: list[Claim]) -> list[Claim]:
    """Those of our claims that the replica's runs can check too (matched by claim id)."""
    by = checked_claims(replica)
    return [c for c in ours if c.id in by]


def changed_claims(ours: list[Claim], replica: list[Claim]) -> list[tuple[Claim, Claim]]:
    """(ours, replica's) pairs whose verdicts differ; a claim the replica cannot check (its
    runs are missing) is not a difference."""
    by = checked_claims(replica)
    return [(c, by[c.id]) for c in ours if c.id in by and by[c.id].verdict != c.verdict]


def construction_sentence(notes: list[Claim]) -> str:
    """The statements true by construction, as one note with what the runs measure ('' when
    there are none): not verdicts, not counted."""
    if not notes:
        return ""
    where = "; ".join(f"{c.section}: {c.sentence.rstrip('.')}" for c in notes)
    return (f"Not counted among the verdicts: the original's “averaging over more seeds gives "
            f"a smoother learning curve” (said {len(notes)} times) is true by construction: "
            f"the mean curve of n seeds varies as 1/√n of one seed's, whatever the algorithm. "
            f"What the runs measure: {where}.")
