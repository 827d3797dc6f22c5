"""The report's headline facts, computed once per build into frozen dataclasses: how each
algorithm's table rows sit against the published values (ours and the replica's), what each
defect of the original's code costs alone, the original's claims with their verdicts on both
codes, the published values no defect explains, and the seeds that never learn. The summary
words these facts (:mod:`rlstudy.report.summary`) and computes nothing of its own.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd

from rlstudy.report.ablations import CHANGED, ablation_effects, ablation_runs
from rlstudy.report.claims import Claim
from rlstudy.report.diagnosis import diagnoses, diagnosis_runs, dqn_stuck, fail_rates, study_extras
from rlstudy.report.explain import checked_claims, missed_rows
from rlstudy.report.failures import row_failures, wide_failures
from rlstudy.report.original import ALGORITHMS, DEFECTS, SECTIONS
from rlstudy.report.plan import reading, supports
from rlstudy.report.store import RunStore
from rlstudy.report.tables import reproduction, run_label
from rlstudy.stats import is_number, t_interval

__all__ = ["PartFacts", "part_facts", "section_facts", "DefectCost", "DefectEffects",
           "defect_effects", "ClaimFact", "Unexplained", "StuckFacts", "Facts",
           "report_facts", "claim_words", "covered_runs"]


@dataclass(frozen=True)
class PartFacts:
    """One part's table rows (an algorithm's, a section's or the whole study's): how many,
    their seeds, ours below / within / above the published value (95% t interval), the range
    of ours / published and the row furthest from it (by |log| of the ratio; '' and nan
    without one), and the rows the replica ran and the rows whose published value its
    interval holds."""

    algorithm: str  # '' for the whole study
    name: str
    rows: int
    seeds: tuple[int, ...]
    below: int
    within: int
    above: int
    ratio_low: float
    ratio_high: float
    replica_rows: int
    replica_held: int
    furthest_row: str = ""
    furthest_ratio: float = math.nan


@dataclass(frozen=True)
class DefectCost:
    """One defect switched on alone in runs of ours: its comparisons, the effects on regret
    (fractions of the run it changes), the comparisons that decide after Holm's adjustment,
    the largest effect's env and configuration ('T3.3'), and the table rows whose published
    value the defect's run alone holds in its 95% interval."""

    number: int
    name: str
    algorithm: str
    comparisons: int
    effects: tuple[float, ...]
    decided: int
    largest: float
    largest_env: str
    largest_where: str
    reaches: tuple[str, ...]


@dataclass(frozen=True)
class DefectEffects:
    """One defect switched on alone in one algorithm's runs of ours: each comparison's
    effect on regret (a fraction of the run it changes), in the ablations' order, whether
    it is a decided change after Holm's adjustment and before it, its env and the run it
    changes."""

    number: int
    algorithm: str
    effects: tuple[float, ...]
    held: tuple[bool, ...]  # a change (better or worse) after Holm's adjustment
    raw: tuple[bool, ...]  # before it
    envs: tuple[str, ...]
    runs: tuple[tuple[str, str], ...]  # (the defect's run, the run it changes)


@dataclass(frozen=True)
class ClaimFact:
    """One claim of the original: its words, its section, its headline verdicts on our runs
    and the replica's (None: not checked there), and the plain reading of the pair."""

    id: str
    words: str
    section: str
    ours: str
    replica: str | None
    reading: str
    holds: bool | None  # True: our runs support it; False: they contradict it; None: neither


@dataclass(frozen=True)
class Unexplained:
    """A published value outside the replica's interval that our run does not hold either:
    the row, the side the replica is on ('below': all defects at once leave it short) and the
    gap from the replica's interval to the published value."""

    row: str
    side: str
    gap: float


@dataclass(frozen=True)
class StuckFacts:
    """Seeds that never learn: per wider figure run (label, stuck, seeds), per table row
    with any (row, stuck, seeds), Dueling DQN's (runs, seeds, stuck), the learners' median
    first success and the stuck seeds' median collapse (episodes, None: none), whether the
    stuck seeds of a run whose policy stays spread out (an entropy bonus) still fail, and
    the change that leaves fewest stuck with its count, its learners' regret against the
    unchanged run's and its Fisher p after Holm's adjustment (nan: none)."""

    wide: tuple[tuple[str, int, int], ...]
    rows: tuple[tuple[str, int, int], ...]
    dqn: tuple[int, int, int]
    first_success: float | None
    collapse: float | None
    spread_still_fail: bool
    best_change: tuple[str, int, int, float, float, float] | None


@dataclass(frozen=True)
class Facts:
    """Everything the summary says, computed once."""

    parts: tuple[PartFacts, ...]
    defects: tuple[DefectCost, ...]
    claims: tuple[ClaimFact, ...]
    unexplained: tuple[Unexplained, ...]
    stuck: StuckFacts


def covered_runs(store: RunStore) -> set[str]:
    """The runs a section of the report covers beyond the original's tables and figures: the
    ablations', the diagnosis's and the study's extras (the rest are "other runs")."""
    return ablation_runs() | diagnosis_runs() | study_extras(store)


def claim_words(c: Claim) -> str:
    """The claim's words without where the original says them, from its spec (set by the
    checks); a hand-made claim without them gives its whole text."""
    return c.words or c.text.rstrip(".")


def part_facts(store: RunStore) -> tuple[PartFacts, ...]:
    """Per algorithm with table rows (:data:`ALGORITHMS`' order), its :class:`PartFacts`
    from :func:`reproduction`. Computed once per store."""
    return store.derived("part_facts", lambda s: _parts(reproduction(s)))


def _parts(rep: pd.DataFrame) -> tuple[PartFacts, ...]:
    """Per algorithm with table rows, its :class:`PartFacts`."""
    parts = ((algo, name, rep[rep["algorithm"] == algo] if not rep.empty else rep)
             for algo, name in ALGORITHMS)
    return tuple(_part(algo, name, part) for algo, name, part in parts if not part.empty)


def section_facts(store: RunStore) -> tuple[PartFacts, ...]:
    """Per section of :data:`SECTIONS` (in its order), then the whole study (``algorithm``
    ''), the :class:`PartFacts` of its table rows (zeros where it has none). Computed once
    per store."""
    def derive(s: RunStore) -> tuple[PartFacts, ...]:
        rep = reproduction(s)
        out = [_part(algo, title, rep[rep["table"].isin(tables)] if not rep.empty else rep)
               for title, algo, _, tables, _ in SECTIONS]
        return tuple(out + [_part("", "All", rep)])

    return store.derived("section_facts", derive)


def _part(algorithm: str, name: str, part: pd.DataFrame) -> PartFacts:
    """The :class:`PartFacts` of one part's rows of :func:`reproduction` (possibly none)."""
    if part.empty:
        return PartFacts(algorithm, name, 0, (), 0, 0, 0, math.nan, math.nan, 0, 0)
    ratio = (part["ours_mean"] / part["published"]).astype(float)
    ratio = ratio[ratio.map(math.isfinite)]
    positive = ratio[ratio > 0]
    furthest = positive.map(lambda r: abs(math.log(r))).idxmax() if len(positive) else None
    ran = part[part["replica_ci"].map(lambda c: c is not None)]
    b, w, a = (int((part["ours_position"] == k).sum()) for k in ("below", "within", "above"))
    return PartFacts(
        algorithm, name, len(part), tuple(sorted({int(s) for s in part["seeds"]})), b, w, a,
        float(ratio.min()) if len(ratio) else math.nan,
        float(ratio.max()) if len(ratio) else math.nan,
        len(ran), int((ran["replica_position"] == "within").sum()),
        "" if furthest is None else str(part.loc[furthest, "name"]),
        math.nan if furthest is None else float(ratio[furthest]))


def _where(store: RunStore, rep: pd.DataFrame, run_id: str) -> str:
    """'T3.3' for a table row's run, 'Figure 5' for a figure's, else the run's label."""
    named = rep[rep["run_id"] == run_id] if not rep.empty else rep
    if len(named):
        return str(named["name"].iloc[0])
    if run_id in store.runs.index and is_number(store.runs.loc[run_id, "figure"]):
        return f"Figure {int(store.runs.loc[run_id, 'figure'])}"
    return run_label(store.runs.loc[run_id]) if run_id in store.runs.index else run_id


def _reaches(store: RunStore, rep: pd.DataFrame, variant_run: str, reference: str) -> list[str]:
    """The table row of ``reference`` when our corrected run misses its published value and
    ``variant_run`` (one defect switched on, same episodes) moves towards it and holds it in
    its 95% interval; else nothing."""
    row = rep[rep["run_id"] == reference] if not rep.empty else rep
    if row.empty or variant_run not in store.returns:
        return []
    r = row.iloc[0]
    regrets = store.seed_regrets(variant_run)
    if (r["ours_position"] == "within" or regrets.size < 2
            or store.matrix(variant_run).shape[1] != int(r["episodes"])):
        return []
    ci, pub = t_interval(regrets), float(r["published"])
    closer = abs(ci.estimate - pub) < abs(float(r["ours_mean"]) - pub)
    return [str(r["name"])] if closer and ci.low <= pub <= ci.high else []


def defect_effects(store: RunStore) -> tuple[DefectEffects, ...]:
    """Every defect's single-defect comparisons (:func:`ablation_effects`), one entry per
    (defect, algorithm of the run it changes), by defect number."""
    def derive(store: RunStore) -> tuple[DefectEffects, ...]:
        eff = ablation_effects(store)
        if eff.empty:
            return ()
        eff = eff[eff["single"].astype(bool) & eff["defect"].map(is_number)]
        algo = eff["reference"].map(lambda r: str(store.runs.loc[r, "algorithm"])
                                    if r in store.runs.index else "")
        out = []
        for (number, a), rows in eff.groupby([eff["defect"].astype(int), algo], sort=True):
            out.append(DefectEffects(
                int(number), str(a), tuple(float(e.estimate) for e in rows["effect"]),
                tuple(bool(x) for x in rows["holm_direction"].isin(CHANGED)),
                tuple(bool(x) for x in rows["direction"].isin(CHANGED)),
                tuple(str(e) for e in rows["env"]),
                tuple((str(v), str(r)) for v, r in zip(rows["run"], rows["reference"]))))
        return tuple(out)

    return store.derived("defect_effects", derive)


def _defects(store: RunStore, rep: pd.DataFrame) -> tuple[DefectCost, ...]:
    """Per defect, across algorithms: what it costs alone (:func:`defect_effects`)."""
    out = []
    for d in DEFECTS:
        mine = [e for e in defect_effects(store) if e.number == d.number]
        if not mine:
            continue
        est = [x for e in mine for x in e.effects]
        envs = [x for e in mine for x in e.envs]
        runs = [x for e in mine for x in e.runs]
        k = int(np.argmax(np.abs(est)))
        reaches = sorted({name for v, r in runs for name in _reaches(store, rep, v, r)})
        out.append(DefectCost(d.number, d.name, str(store.runs.loc[runs[k][1], "algorithm"]),
                              len(est), tuple(est), sum(x for e in mine for x in e.held),
                              est[k], envs[k], _where(store, rep, runs[k][1]),
                              tuple(reaches)))
    return tuple(out)


def _claims(claims: list[Claim], replica: list[Claim] | None) -> tuple[ClaimFact, ...]:
    by = checked_claims(replica or [])
    out = []
    for c in claims:
        q = by.get(c.id)
        out.append(ClaimFact(c.id, claim_words(c), c.section, c.verdict,
                             q.verdict if q else None,
                             reading(c.kind, c.verdict, q.verdict if q else None),
                             supports(c.kind, c.verdict)))
    return tuple(out)


def _unexplained(store: RunStore) -> tuple[Unexplained, ...]:
    return tuple(Unexplained(m.name, m.side, m.gap) for m in missed_rows(store)
                 if not m.ours_within)


def _stuck(store: RunStore) -> StuckFacts:
    wide = [(f"Figure {w.figure}, {w.variant}", w.failures.dead, w.failures.seeds)
            for w in wide_failures(store) if w.failures.dead]
    rows = [(r.name, r.ours.dead, r.ours.seeds)
            for r in row_failures(store) if r.ours is not None and r.ours.dead]
    diag = diagnoses(store)
    firsts = [c.first_success for d in diag for c in d.courses
              if c.learned and c.first_success is not None]
    collapses = [c.collapse for d in diag for c in d.courses
                 if not c.learned and c.collapse is not None]
    spread = any(any(not c.learned for c in d.courses)
                 and all(c.collapse is None for c in d.courses if not c.learned) for d in diag)
    rates = fail_rates(store)
    base = {r.run: r for r in rates}
    tried = [r for r in rates if r.reference is not None and r.learner_regret is not None
             and r.reference in base and base[r.reference].learner_regret is not None]
    best = min(tried, key=lambda r: (r.stuck, r.learner_regret.estimate), default=None)  # type: ignore[union-attr]
    best_change = None
    if best is not None and best.learner_regret is not None:
        ref = base[best.reference]  # type: ignore[index]
        best_change = (best.change, best.stuck, best.seeds, best.learner_regret.estimate,
                       ref.learner_regret.estimate,  # type: ignore[union-attr]
                       best.p_holm if best.p_holm is not None else math.nan)
    return StuckFacts(tuple(wide), tuple(rows), dqn_stuck(store),
                      float(np.median(firsts)) if firsts else None,
                      float(np.median(collapses)) if collapses else None, spread, best_change)


def report_facts(store: RunStore, claims: list[Claim],
                 replica_claims: list[Claim] | None = None) -> Facts:
    """The headline facts of one build (reads every run once through ``store``)."""
    return Facts(part_facts(store), _defects(store, reproduction(store)),
                 _claims(claims, replica_claims), _unexplained(store), _stuck(store))
