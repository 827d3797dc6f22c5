"""The report's first page: the findings in plain sentences, worded from the build's
headline facts (:mod:`rlstudy.report.facts`), then one small table that counts them per part
of the study (rows against the published values, by interval; the claims' verdicts; the
replica; the row furthest from its published value; training time).
"""

from __future__ import annotations

import math

import pandas as pd

from rlstudy.report.claims import Claim
from rlstudy.report.facts import (
    ClaimFact,
    DefectCost,
    PartFacts,
    StuckFacts,
    Unexplained,
    report_facts,
    section_facts,
)
from rlstudy.report.numbering import REPORT, Numbering
from rlstudy.report.original import SECTIONS
from rlstudy.report.plan import ALPHA, OUTCOMES
from rlstudy.report.store import RunStore, trained_runs
from rlstudy.report.text import (
    and_list,
    fmt_minutes,
    fmt_pct,
    fmt_regret,
    number_word,
)

__all__ = ["summary_table", "summary_sentences", "part_times"]


def summary_table(store: RunStore, claims: list[Claim]) -> pd.DataFrame:
    """One line per part of the study (and a total), worded from :func:`section_facts`: table
    rows with ours below / within / above the published value, rows whose published value
    lies in the replica's interval, the claims confirmed / refuted / equivalent /
    inconclusive, the row furthest from the published value and the minutes of training of
    the study's runs (the replica's and ablations' apart)."""
    rows = []
    for p, (_, algo, env, _, _) in zip(section_facts(store),
                                       SECTIONS + [("All", None, None, (), ())]):
        mine = [c for c in claims if algo is None or c.section == p.name]
        rows.append({"Part": p.name, "Rows": p.rows,
                     "Ours: below / within / above published": f"{p.below} / {p.within} / "
                                                               f"{p.above}",
                     "Replica holds the published value": f"{p.replica_held} of "
                                                          f"{p.replica_rows}",
                     "Claims: " + " / ".join(OUTCOMES):
                         " / ".join(str(sum(c.verdict == v for c in mine)) for v in OUTCOMES),
                     "Largest gap (ours / published)":
                         f"{p.furthest_row}: {p.furthest_ratio:.2f}×" if p.furthest_row else "–",
                     "Training (min)": _training_min(store, algo, env)})
    return pd.DataFrame(rows)


def _training_min(store: RunStore, algorithm: str | None, env: str | None) -> str:
    """Minutes of training summed over the study's runs of one algorithm and env (all: None)."""
    r = trained_runs(store)
    r = r[r["part"] == "study"]
    if algorithm is not None:
        r = r[(r["algorithm"] == algorithm) & (r["env"] == env)]
    return fmt_minutes(r["wall_time_s"].fillna(0).astype(float).sum()) if len(r) else "–"


def part_times(store: RunStore) -> list[tuple[str, int, float]]:
    """(part, runs trained, training seconds summed) for the study, the replica and the
    ablations; a run that takes its seeds from a wider run is not counted (timed there)."""
    r = trained_runs(store)
    wall = r["wall_time_s"].fillna(0).astype(float).groupby(r["part"], sort=False)
    n, total = wall.size(), wall.sum()
    first = [p for p in ("study", "replica", "ablations") if p in n.index]
    return [(p, int(n[p]), float(total[p])) for p in first + [p for p in n.index
                                                              if p not in first]]


def summary_sentences(store: RunStore, claims: list[Claim],
                      replica_claims: list[Claim] | None = None,
                      refs: Numbering = REPORT) -> list[str]:
    """The findings, six to ten plain sentences worded from :func:`report_facts`: did the
    reproduction reproduce the published numbers (with the original's code, with correct
    code), what the defects were and what each costs, which of the original's conclusions
    hold, what stays unexplained, what never learns (training time: Table 9, section 13)."""
    f = report_facts(store, claims, replica_claims)
    if not f.parts:
        return ["No table row has a finished run yet: every section below says what is missing."]
    out = [s for s in (_replica_finding(f.parts),) if s]
    out += [_corrected_finding(p, replica=any(q.replica_rows for q in f.parts)) for p in f.parts]
    out += [s for s in (_defects_finding(f.defects), *_claims_findings(f.claims, refs),
                        _unexplained_finding(f.unexplained), *_stuck_findings(f.stuck, refs)) if s]
    return out


def _replica_finding(parts: tuple[PartFacts, ...]) -> str | None:
    """'Run as the original's code ran ..., its published regrets come back: ...'."""
    ran = [p for p in parts if p.replica_rows]
    if not ran:
        return None
    held, rows = sum(p.replica_held for p in ran), sum(p.replica_rows for p in ran)
    verb = "come back" if 2 * held > rows else "do not come back"
    return (f"Run as the original's code ran (our replica of its listings, every defect on), "
            f"its published regrets {verb}: the replica's 95% interval holds the published "
            f"value on " + and_list(f"{p.replica_held} of {p.replica_rows} {p.name} rows"
                                    for p in ran) + ".")


def _ratio(p: PartFacts) -> str:
    return (f"{p.ratio_low:.2f}–{p.ratio_high:.2f}×" if math.isfinite(p.ratio_low) else "–")


def _corrected_finding(p: PartFacts, replica: bool) -> str:
    """What correcting the code does to one algorithm's rows."""
    seeds = " or ".join(map(str, p.seeds))
    if p.below == p.rows or p.above == p.rows:
        side = "below" if p.below == p.rows else "above"
        return (f"With the defects corrected, {p.name}'s regret is {_ratio(p)} the published "
                f"values, {side} them on all {p.rows} rows"
                + (": the published numbers are those of the original's defects" if replica
                   and 2 * p.replica_held > p.replica_rows else "") + ".")
    if 2 * p.within > p.rows:
        both = replica and 2 * p.replica_held > p.replica_rows
        return (f"{p.name}'s corrected rows hold the published value on {p.within} of "
                f"{p.rows} rows ({_ratio(p)} of it)"
                + (f": they agree with either code, and at {seeds} seeds they cannot tell the "
                   "two apart" if both else "") + ".")
    return (f"With the defects corrected, {p.name}'s regret is {_ratio(p)} the published "
            f"values: below them on {p.below} of {p.rows} rows, within our interval on "
            f"{p.within}, above on {p.above}.")


def _defects_finding(defects: tuple[DefectCost, ...]) -> str | None:
    """Each defect named, with what it costs alone; the costliest first."""
    if not defects:
        return None
    items = []
    for d in sorted(defects, key=lambda d: -abs(d.largest)):
        lo, hi = min(d.effects), max(d.effects)
        span = fmt_pct(lo) if len(d.effects) == 1 else f"{fmt_pct(lo)} to {fmt_pct(hi)}"
        said = (f"{d.decided} of {d.comparisons} comparisons decided after Holm's adjustment, "
                f"the largest {fmt_pct(d.largest)} in {d.largest_where}'s configuration on "
                f"{d.largest_env}" if d.decided else
                f"no comparison of {d.comparisons} decided after Holm's adjustment")
        reach = (f"; alone it brings {and_list(d.reaches)} to the published value"
                 if d.reaches else "")
        items.append(f"({d.number}) {d.name}: {span} ({said}){reach}")
    return ("Switched on one at a time in runs of ours, the original's defects change regret "
            "by: " + "; ".join(items) + ".")


_VERDICT_WORDS = {"confirmed": "confirmed", "refuted": "refuted",
                  "equivalent": "the two sides equal within the margin",
                  "inconclusive": "undecided"}


def _claims_findings(claims: tuple[ClaimFact, ...], refs: Numbering) -> list[str]:
    """The original's conclusions that our runs support, then those they contradict, each in
    its own words with the env(s) it is checked on, and how the same checks come out on the
    original's own code (the replica); the undecided counted. Each sentence is put together
    from its parts (never cut out of another sentence), so every mix of outcomes words."""
    if not claims:
        return []
    depends = [c for c in claims if c.ours == "depends"]
    open_ = sum(c.holds is None for c in claims) - len(depends)
    if open_ == len(claims):
        return [f"All {len(claims)} checks of the original's conclusions stay undecided at "
                f"these seeds ({refs.ref('claims-detail')} says what each would need)."]
    lead = (f"Of {len(claims)} checks of the original's conclusions, {open_} stay undecided at "
            f"these seeds ({refs.ref('claims-detail')} says what each would need); our "
            "corrected runs" if open_ else "Of the original's conclusions, our corrected runs")
    out: list[str] = []
    for holds, verb in ((True, "support"), (False, "contradict")):
        mine = [c for c in claims if c.holds is holds]
        if not mine:
            continue
        items = []
        for words in dict.fromkeys(c.words for c in mine):
            same = [c for c in mine if c.words == words]
            algos = {c.section.split(" on ")[0] for c in same}
            envs = [(c.section.replace(" on ", ", ") if len(algos) > 1
                     else c.section.split(" on ")[-1])
                    + ("" if c.ours in ("confirmed", "refuted") else f", {_VERDICT_WORDS[c.ours]}")
                    for c in same]
            items.append(f"“{words}” ({'; '.join(envs)})")
        subject = "They" if out else lead
        out.append(f"{subject} {verb} " + and_list(items) + _replica_clause(mine) + ".")
    if not out and open_:  # neither supported nor contradicted: only the undecided to say
        out.append(f"Of {len(claims)} checks of the original's conclusions, {open_} stay "
                   f"undecided at these seeds ({refs.ref('claims-detail')} says what each "
                   f"would need).")
    if depends:
        said = and_list(f"“{c.words}” ({c.section.split(' on ')[-1]})" for c in depends)
        out.append(f"{said} {'depends' if len(depends) == 1 else 'depend'} on another factor "
                   f"the rows differ in: true at some of its levels, not at others "
                   f"({refs.ref('claims-detail')} gives the verdict at each).")
    return out


def _replica_clause(mine: list[ClaimFact]) -> str:
    """'; on the original's own code, “...” (Acrobot-v1) comes out the same and the rest are
    undecided' ('' when the replica checks none of them)."""
    checked = [c for c in mine if c.replica is not None]
    if not checked:
        return ""
    same = [c for c in checked if c.reading in ("true of both codes", "true of neither")]
    undecided = sum(c.reading == "undecided" for c in checked)
    turned = len(checked) - len(same) - undecided
    if not same and not turned:
        return "; on the original's own code (the replica) none of them is decided either way"
    said = ([and_list(f"“{c.words}” ({c.section.split(' on ')[-1]})" for c in same)
             + f" {'comes' if len(same) == 1 else 'come'} out the same"] if same else [])
    said += [f"{turned} {'turns' if turned == 1 else 'turn'} the other way"] if turned else []
    said += [f"{undecided} {'is' if undecided == 1 else 'are'} undecided"] if undecided else []
    return "; on the original's own code (the replica) " + and_list(said)


def _unexplained_finding(rows: tuple[Unexplained, ...]) -> str | None:
    """'Three published values are explained by no defect we know: T1.3 and T1.4, ... short,
    and T3.3, ...'."""
    if not rows:
        return None
    short = [r for r in rows if r.side == "below"]
    over = [r for r in rows if r.side == "above"]
    parts = []
    if short:
        gaps = sorted(r.gap for r in short)
        parts.append(f"{and_list(r.row for r in short)}, which even all defects at once leave "
                     f"{_span(gaps)} short")
    if over:
        gaps = sorted(r.gap for r in over)
        parts.append(f"{and_list(r.row for r in over)}, which the original's code overshoots by "
                     f"at least {_span(gaps)}")
    n = len(rows)
    return (f"{number_word(n)} published value{'' if n == 1 else 's'} "
            f"{'is' if n == 1 else 'are'} explained by no defect we know: "
            + ", and ".join(parts) + ".")


def _span(values: list[float]) -> str:
    """'34.1–39.8k' or '12.4k'."""
    lo, hi = fmt_regret(values[0]), fmt_regret(values[-1])
    return lo if lo == hi else f"{lo[:-1]}–{hi}"


def _stuck_findings(s: StuckFacts, refs: Numbering) -> list[str]:
    """Which seeds never learn and how often; then what the diagnosis says about why."""
    if not (s.wide or s.rows):
        runs, seeds, _ = s.dqn
        return ([f"Every seed learns: none of the table rows or wider runs has a seed that "
                 f"never reaches the goal ({seeds:,} Dueling DQN seeds among them)."]
                if runs else [])
    figs = dict.fromkeys(label.split(",")[0] for label, _, _ in s.wide)
    where = [and_list(f"{k} of {n} {label.split(', ', 1)[-1]}" for label, k, n in s.wide
                      if label.startswith(fig + ",")) + f" in {fig}'s wider runs" for fig in figs]
    for n in sorted({m for _, k, m in s.rows if k == 1}):
        ones = [r for r, k, m in s.rows if k == 1 and m == n]
        where.append(f"1 of {n} in {'each of ' if len(ones) > 1 else ''}{and_list(ones)}")
    where += [f"{k} of {n} in {row}" for row, k, n in s.rows if k != 1]
    runs, seeds, dqn = s.dqn
    dqn_text = (f"; no Dueling DQN seed of {seeds:,} does" if runs and not dqn else
                f"; {dqn} of {seeds:,} Dueling DQN seeds do" if runs else "")
    first = ("Some seeds never learn (every episode at the worst return): "
             + and_list(where) + dqn_text + ".")
    text = ""
    if s.first_success is not None and s.collapse is not None:
        if s.collapse > s.first_success:
            text += (f"What they lack is an early success, not a policy that collapsed too "
                     f"soon: seeds that learn first reach the goal by episode "
                     f"{s.first_success:.0f} (median), a stuck seed's policy collapses only "
                     f"at episode {s.collapse:.0f} (median)")
            if s.spread_still_fail:
                text += ", and with an entropy bonus that keeps it spread out it still fails"
        else:
            text += (f"A stuck seed's policy collapses (median episode {s.collapse:.0f}) "
                     f"before the learners' first success (median episode "
                     f"{s.first_success:.0f})")
    if s.best_change is not None:
        change, k, n, learners, base, p_holm = s.best_change
        chance = ("" if not math.isfinite(p_holm) else
                  f"; Holm's p {p_holm:.2g}: "
                  + ("beyond chance" if p_holm < ALPHA else "not beyond chance"))
        text += (f"{'; o' if text else 'O'}f the changes tried, {change} leaves fewest "
                 f"stuck ({k} of {n}{chance}), at {learners / base:.1f}× the learners' regret")
    return [first] + ([text + f" ({refs.ref('entropy')}, {refs.ref('fail-rates')})."]
                      if text else [])
