"""Section 12 of the report: what the numbers say (per algorithm: where the published values
sit against the replica's and our corrected code's intervals, which single defects change
regret decidedly on their own; which claims change verdict with the code) and what they
cannot say, every sentence generated from the data.
"""

from __future__ import annotations

from rlstudy.report import plan
from rlstudy.report.claims import Claim, timed_alone
from rlstudy.report.explain import changed_claims, checkable_claims
from rlstudy.report.facts import PartFacts, defect_effects, part_facts
from rlstudy.report.numbering import REPORT, Numbering
from rlstudy.report.original import DEFECT_NAMES
from rlstudy.report.provenance import machines
from rlstudy.report.store import RunStore
from rlstudy.report.text import and_list, fmt_count, fmt_pct

__all__ = ["discussion", "claims_changed_sentence", "limitations"]


def _defects_alone(store: RunStore, algorithm: str, refs: Numbering = REPORT) -> str | None:
    """"Figure 10's single defects that change regret decidedly alone: defect 2 (target sync
    by episode) in 2 of 4 comparisons after Holm's adjustment (+125% to +181%), 4 before it",
    from one algorithm's single-defect comparisons (:func:`~rlstudy.report.facts.defect_effects`);
    None without any."""
    mine = [e for e in defect_effects(store) if e.algorithm == algorithm]
    if not mine:
        return None

    def span(effects: list[float]) -> str:
        e = sorted(effects)
        return fmt_pct(e[0]) if len(e) == 1 else f"{fmt_pct(e[0])} to {fmt_pct(e[-1])}"

    items = []
    for d in mine:
        raw = [x for x, r in zip(d.effects, d.raw) if r]
        kept = [x for x, h in zip(d.effects, d.held) if h]
        name = f"defect {d.number} ({DEFECT_NAMES[d.number]})"
        if kept:
            items.append(f"{name} in {len(kept)} of {len(d.effects)} comparisons after Holm's "
                         f"adjustment ({span(kept)})"
                         + (f", {len(raw)} before it" if len(raw) > len(kept) else ""))
        elif raw:
            items.append(f"{name} in {len(raw)} of {len(d.effects)}, only before Holm's "
                         f"adjustment ({span(raw)})")
    if not items:
        return f"in {refs.ref('effects')} no single defect changes regret decidedly on its own"
    return (f"{refs.ref('effects')}'s single defects that change regret decidedly alone: "
            + "; ".join(items))


def _reproduced(p: PartFacts) -> str:
    """"the replica holds the published value on 2 of 12 rows, our corrected code on none (10
    below, 0 above): its code as listed does not account for ...", from one algorithm's
    :class:`~rlstudy.report.facts.PartFacts`."""
    counts = f"({p.below} below, {p.above} above)"
    if not p.replica_rows:
        return (f"our corrected code holds the published value on {p.within or 'none'} of "
                f"{p.rows} rows {counts}")
    head = (f"the replica holds the published value on {p.replica_held} of {p.replica_rows} "
            f"rows, our corrected code on {p.within or 'none'} {counts}")
    seeds = min(p.seeds)
    if seeds < 2:
        said = "with one seed a row has no interval, so neither code is tested"
    elif 2 * p.replica_held <= p.replica_rows:
        said = "its code as listed does not account for most of its published numbers"
    elif 2 * p.within > p.rows:
        said = (f"the published values lie in both codes' intervals, so at {seeds} seeds these "
                f"rows do not tell the two codes apart")
    else:
        said = ("its published numbers are those of its own code, defects included, and "
                "correcting the code changes them")
    return f"{head}: {said}"


def discussion(store: RunStore, claims: list[Claim],
               replica_claims: list[Claim] | None = None, refs: Numbering = REPORT) -> list[str]:
    """One sentence per algorithm with table rows (:func:`~rlstudy.report.facts.part_facts`),
    and one on the claims when the replica's runs can check any
    (:func:`claims_changed_sentence`)."""
    parts = part_facts(store)
    if not parts:
        return []
    out = []
    for p in parts:
        alone = _defects_alone(store, p.algorithm, refs)
        out.append(f"{p.name}: {_reproduced(p)}" + (f"; {alone}." if alone else "."))
    said = claims_changed_sentence(claims, replica_claims, refs)
    return out + ([said] if said else [])


def claims_changed_sentence(claims: list[Claim], replica_claims: list[Claim] | None,
                            refs: Numbering = REPORT) -> str | None:
    """How the verdicts of the claims the replica's runs can check move under the original's
    own code: between confirmed and refuted (a conclusion that comes from the defects),
    decided there only, or undecided there; None when the replica checks none."""
    if not replica_claims:
        return None
    n = len(checkable_claims(claims, replica_claims))
    if not n:
        return None
    pairs = changed_claims(claims, replica_claims)
    flipped = sum(o.verdict != "inconclusive" and q.verdict != "inconclusive" for o, q in pairs)
    gained = sum(o.verdict == "inconclusive" for o, _ in pairs)
    lost = sum(q.verdict == "inconclusive" for _, q in pairs)
    if not pairs:
        return (f"All {n} claims the replica's runs can check keep their verdict under the "
                f"original's own code: none of those conclusions comes from its defects.")
    said = [f"{fmt_count(flipped, 'claim')} {'turns' if flipped == 1 else 'turn'} from one "
            "decided verdict to another (a conclusion that comes from the defects)"]
    said += [f"{gained} {'is' if gained == 1 else 'are'} decided on the original's code only"]
    said += [f"{lost} {'is' if lost == 1 else 'are'} decided on ours only"]
    return (f"Of the {n} claims the replica's runs can check, {len(pairs)} get another verdict "
            f"under the original's own code ({refs.ref('claims')}): " + and_list(said) + ".")


def limitations(store: RunStore, claims: list[Claim], refs: Numbering = REPORT,
                cross: bool = False) -> list[str]:
    """What the numbers above cannot say, with the numbers that bound it; ``cross``: the
    appendix compares a retrain on another kind of CPU (its tables are numbered)."""
    seeds = sorted({s for p in part_facts(store) for s in p.seeds})
    undecided = sum(c.verdict == "inconclusive" for c in claims)
    out = [f"Seeds: each table row has {' or '.join(map(str, seeds)) or 'no'} seeds, as in the "
           f"original (the figures' claims read the wider runs where there are some); "
           f"{undecided} of {len(claims)} claims stay inconclusive after Holm's adjustment, "
           f"each saying what it would need, and the intervals of Tables 1–8 are wide where "
           f"seeds disagree (a seed that never learns widens its row's interval most).",
           "Each published value is the mean of one 5-seed run of the original's code, whose "
           "REINFORCE networks were built before seeding (defect 6) and whose seeds are not "
           "given: they cannot be re-run, so a published value is compared with our interval, "
           "not seed by seed.",
           "The replica follows the original's listings; where they are cut off (the line that "
           "standardises the returns: we divide by the per-episode standard deviation, as the "
           "rest of the line implies) or leave a choice open, it does what the listing does.",
           f"One precision, several machines: every run trained on "
           f"{', '.join(sorted({str(m.get('device')) for m in store.meta.values()})) or 'cpu'} "
           f"in float32, on {machines(store) or 'one machine'}. The same config and seed give "
           f"the same returns bit for bit on one kind of CPU, not across kinds: another "
           f"kind's kernels round differently and learning amplifies it ("
           + (f"{refs.ref('cross-cpu-rows')} and {refs.ref('cross-cpu-claims')} say which "
              f"numbers and verdicts hold on another kind" if cross else
              "no retrain on another kind is committed yet")
           + "); " + (
               "the wall-time claims are judged on the first episodes of both runs, timed "
               "alone, not on whole runs, and on one machine's speed."
               if timed_alone(claims)
               else f"the wall-time claims are not tested: {plan.UNTIMED}."),
           "Regret counts exploration: a softmax policy with τ = 1 keeps exploring, so its "
           f"training return stays below its greedy evaluation ({refs.ref('solved')}). The "
           "reverse can "
           "happen to REINFORCE: its greedy evaluation takes the policy's most likely action, "
           "which a policy trained by sampling need not make good (on Acrobot-v1 it often "
           f"scores below the last training episodes, {refs.ref('solved')})."]
    return out
