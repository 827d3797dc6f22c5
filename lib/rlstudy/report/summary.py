"""The report's first page: a few generated sentences and one small table of what was found
(rows against the published values, by interval; the claims' verdicts; the replica; seeds
that never learn; the largest single-defect effect; wall time), all from the data.
"""

from __future__ import annotations

import math

import pandas as pd

from rlstudy.report.ablations import ablation_effects
from rlstudy.report.claims import Claim
from rlstudy.report.explain import changed_claims
from rlstudy.report.original import DEFECT_NAMES, SECTIONS
from rlstudy.report.provenance import busy_s
from rlstudy.report.store import RunStore, part_of, study_runs
from rlstudy.report.tables import never_learned_regrets, reproduction
from rlstudy.report.text import fmt_count, fmt_minutes, fmt_pct, fmt_regret

__all__ = ["summary_table", "summary_sentences", "part_times", "discussion", "limitations"]


def _counts(rep: pd.DataFrame, column: str) -> tuple[int, int, int]:
    return tuple(int((rep[column] == k).sum()) for k in ("below", "within", "above"))  # type: ignore[return-value]


def summary_table(store: RunStore, claims: list[Claim]) -> pd.DataFrame:
    """One line per part of the study (and a total): table rows with ours below / within /
    above the published value, rows whose published value lies in the replica's interval,
    the claims confirmed / refuted / inconclusive, the row furthest from the published value
    and the minutes of training of the study's runs (the replica's and ablations' apart)."""
    rep = reproduction(store)
    rows = []
    for title, algo, env, tables, _ in SECTIONS + [("All", None, None, (), ())]:
        part = rep if algo is None or rep.empty else rep[rep["table"].isin(tables)]
        mine = [c for c in claims if algo is None or c.section == title]
        b, w, a = _counts(part, "ours_position") if not part.empty else (0, 0, 0)
        replicated = int((part["replica_position"] == "within").sum()) if not part.empty else 0
        run = int(part["replica_ci"].map(lambda c: c is not None).sum()) if not part.empty else 0
        rows.append({"Part": title, "Rows": len(part),
                     "Ours: below / within / above published": f"{b} / {w} / {a}",
                     "Replica holds the published value": f"{replicated} of {run}",
                     "Claims: confirmed / refuted / inconclusive":
                         " / ".join(str(sum(c.verdict == v for c in mine))
                                    for v in ("confirmed", "refuted", "inconclusive")),
                     "Largest gap (ours / published)": _largest_gap(part),
                     "Training (min)": _training_min(store, algo, env)})
    return pd.DataFrame(rows)


def _training_min(store: RunStore, algorithm: str | None, env: str | None) -> str:
    """Minutes of training summed over the study's runs of one algorithm and env (all: None)."""
    r = store.runs.loc[study_runs(store)]
    r = r[r["results_from"].isna()]  # seeds taken from a wider run: timed there
    if algorithm is not None:
        r = r[(r["algorithm"] == algorithm) & (r["env"] == env)]
    return fmt_minutes(r["wall_time_s"].fillna(0).astype(float).sum()) if len(r) else "–"


def _largest_gap(part: pd.DataFrame) -> str:
    """'T1.2: 0.33×': the row whose regret is furthest from the published value, by ratio."""
    if part.empty:
        return "–"
    ratio = (part["ours_mean"] / part["published"]).astype(float)
    ratio = ratio[ratio.map(lambda r: math.isfinite(r) and r > 0)]
    if ratio.empty:
        return "–"
    k = ratio.map(lambda r: abs(math.log(r))).idxmax()
    return f"{part.loc[k, 'name']}: {ratio[k]:.2f}×"


def part_times(store: RunStore) -> list[tuple[str, int, float]]:
    """(part, runs trained, training seconds summed) for the study, the replica and the
    ablations; a run that takes its seeds from a wider run is not counted (timed there)."""
    parts: dict[str, list[dict]] = {"study": [], "replica": [], "ablations": []}
    for run_id, meta in store.meta.items():
        if not meta.get("results_from"):  # seeds taken from a wider run: timed there
            parts.setdefault(part_of(store, run_id), []).append(meta)
    return [(f"the {k}", len(v), sum(float(m.get("wall_time_s") or 0.0) for m in v))
            for k, v in parts.items() if v]


def summary_sentences(store: RunStore, claims: list[Claim],
                      replica_claims: list[Claim] | None = None) -> list[str]:
    """5-8 sentences, each generated from the numbers: the reproduction per algorithm, the
    replica, the claims, the seeds that never learn, the largest defect, the wall time."""
    rep = reproduction(store)
    out: list[str] = []
    if rep.empty:
        return ["No table row has a finished run yet: every section below says what is missing."]
    b, w, a = _counts(rep, "ours_position")
    seeds = sorted(set(int(s) for s in rep["seeds"]))
    out.append(f"We re-ran {len(rep)} table rows of the original report with corrected code "
               f"({' or '.join(map(str, seeds))} seeds each): our regret is below the published "
               f"value on {b} rows, holds it within its 95% interval on {w} and is above it "
               f"on {a}.")
    for algo, name in (("dqn", "Dueling DQN"), ("reinforce", "REINFORCE")):
        part = rep[rep["algorithm"] == algo]
        if part.empty:
            continue
        ratio = (part["ours_mean"] / part["published"]).astype(float)
        ratio = ratio[ratio.map(math.isfinite)]
        pb, pw, pa = _counts(part, "ours_position")
        if not ratio.empty:
            out.append(f"{name}: our regret is {ratio.min():.2f}–{ratio.max():.2f}× the "
                       f"published value over its {len(part)} rows ({pb} below, {pw} within, "
                       f"{pa} above).")
    run = rep[rep["replica_ci"].map(lambda c: c is not None)]
    if not run.empty:
        held = int((run["replica_position"] == "within").sum())
        out.append(f"Run as the original's code ran, all its defects at once, the replica holds "
                   f"the published value within its interval on {held} of {len(run)} rows.")
    if claims:
        out.append(_claims_sentence(claims, replica_claims))
    dead = rep[rep["never_learned"] > 0]
    if not dead.empty:
        out.append(_never_learned(store, dead))
    out += _ablation_sentence(store) + _timing_sentence(store)
    return out


def _claims_sentence(claims: list[Claim], replica_claims: list[Claim] | None) -> str:
    """'Of 37 checks ... we confirm 8, refute 6 and cannot decide 23 ..., and under the
    original's own code (the replica) 7 verdicts differ.'"""
    n = {v: sum(c.verdict == v for c in claims) for v in ("confirmed", "refuted", "inconclusive")}
    holm = sum((c.holm or c.verdict) != "inconclusive" for c in claims)
    text = (f"Of {len(claims)} checks of the original's claims we confirm "
            f"{n['confirmed']}, refute {n['refuted']} and cannot decide {n['inconclusive']} "
            f"with these seeds ({holm} stay decided after Holm's adjustment)")
    if replica_claims:
        changed = len(changed_claims(claims, replica_claims))
        text += (f", and under the original's own code (the replica) "
                 f"{fmt_count(changed, 'verdict')} {'differs' if changed == 1 else 'differ'}")
    return text + "."


def _ablation_sentence(store: RunStore) -> list[str]:
    """The single change of the ablations that moves regret most (none without ablations)."""
    eff = ablation_effects(store)
    eff = eff[eff["single"].astype(bool)]
    if eff.empty:
        return []
    biggest = eff.loc[eff["effect"].map(lambda e: abs(e.estimate)).idxmax()]
    d = biggest["defect"]
    what = (f"defect {int(d)} ({DEFECT_NAMES[int(d)]})" if d is not None and d == d
            else f"'{biggest['variant']}' (a choice, not a defect)")
    return [f"Of the ablations, switching on {what} alone changes regret most: "
            f"{fmt_pct(biggest['effect'].estimate)} on {biggest['env']}, in "
            f"{_configuration(store, biggest['reference'])} ({biggest['direction']})."]


def _timing_sentence(store: RunStore) -> list[str]:
    """Training summed per part and the wall time while runs trained (none without runs)."""
    times = [f"{part.removeprefix('the ')} {fmt_minutes(total)}"
             for part, _, total in part_times(store)]
    if not times:
        return []
    cpus = sorted({str((m.get("machine") or {}).get("cpus")) for m in store.meta.values()
                   if (m.get("machine") or {}).get("cpus")})
    trained = [m for m in store.meta.values() if not m.get("results_from")]
    total = sum(float(m.get("wall_time_s") or 0.0) for m in trained)
    return [f"The {fmt_count(len(trained), 'trained run')} took {fmt_minutes(total)} min of "
            f"training, summed ({', '.join(times)}), and {fmt_minutes(busy_s(trained))} min of "
            f"wall time, side by side on a {'/'.join(cpus) or '?'}-core machine."]


def _never_learned(store: RunStore, dead: pd.DataFrame) -> str:
    """'2 seeds in 2 rows never learn (1 of 5 each in T7.2 and T8.4); without them those
    rows' regret falls from ... to ..., against the published ... (Table 12).'"""
    most = int(dead["never_learned"].max())
    top = dead[dead["never_learned"] == most]
    names = " and ".join(", ".join(top["name"]).rsplit(", ", 1))
    where = (f"{most} of {int(top['seeds'].iloc[0])} each in {names}" if len(top) > 1
             else f"most in {names}, {most} of {int(top['seeds'].iloc[0])}")
    moves = [never_learned_regrets(store, r)[2:] for r in dead["run_id"]]
    falls = " and ".join(", ".join(f"from {a} to {b}" for a, b in moves).rsplit(", ", 1))
    published = " and ".join(", ".join(fmt_regret(p) for p in dead["published"]).rsplit(", ", 1))
    return (f"{fmt_count(int(dead['never_learned'].sum()), 'seed')} in "
            f"{fmt_count(len(dead), 'row')} never learn ({where}); without them "
            f"{'that row' if len(dead) == 1 else 'those rows'}' regret falls {falls}, against "
            f"the published {published} (section 8, Table 12).")


def _configuration(store: RunStore, run_id: str) -> str:
    """'Table 3 row 3's configuration' (or the run's label) for the run an ablation changes."""
    if run_id in store.runs.index:
        r = store.runs.loc[run_id]
        if r["table"] == r["table"] and r["table"] is not None:
            return f"Table {int(r['table'])} row {int(r['row'])}'s configuration"
        if r["figure"] == r["figure"] and r["figure"] is not None:
            return f"Figure {int(r['figure'])}'s configuration"
    return "its configuration"


def discussion(store: RunStore, claims: list[Claim],
               replica_claims: list[Claim] | None = None) -> list[str]:
    """What the numbers say, per algorithm and for the claims, generated: where the published
    values sit against our corrected code and the replica, which single defects change
    regret decidedly on their own, and how many conclusions change with the code."""
    rep = reproduction(store)
    if rep.empty:
        return []
    eff = ablation_effects(store)
    eff = eff[eff["single"].astype(bool) & (eff["direction"] != "inconclusive")]
    algo_of = {r: store.runs.loc[r, "algorithm"] for r in eff["reference"]
               if r in store.runs.index}
    out = []
    for algo, name in (("dqn", "Dueling DQN"), ("reinforce", "REINFORCE")):
        part = rep[rep["algorithm"] == algo]
        if part.empty:
            continue
        b, w, a = _counts(part, "ours_position")
        held = int((part["replica_position"] == "within").sum())
        mine = eff[eff["reference"].map(lambda r: algo_of.get(r) == algo).astype(bool)]
        moved = []
        for d in sorted({int(d) for d in mine["defect"] if d is not None and d == d}):
            e = [x.estimate for x, k in zip(mine["effect"], mine["defect"]) if k == d]
            span = fmt_pct(e[0]) if len(e) == 1 else f"{fmt_pct(min(e))} to {fmt_pct(max(e))}"
            moved.append(f"defect {d} ({DEFECT_NAMES[d]}, {span})")
        alone = (f"on its own only {' and '.join(moved)} "
                 f"{'changes' if len(moved) == 1 else 'change'} regret decidedly"
                 if moved else "no single defect changes regret decidedly on its own")
        if 2 * held <= len(part):
            whose = "its code as listed does not account for most of its published numbers"
        elif 2 * w > len(part):
            whose = "its numbers agree with both codes, so here its defects change little"
        else:
            whose = ("its published numbers are those of its own code, defects included, and "
                     "correcting the code changes them")
        out.append(f"{name}: the replica holds the published value on {held} of {len(part)} "
                   f"rows and our corrected code on {w or 'none'} ({b} below, {a} above): "
                   f"{whose}; {alone} (Figure 9).")
    if replica_claims:
        changed = len(changed_claims(claims, replica_claims))
        out.append(f"{changed} of the {len(claims)} checks of the original's claims get another "
                   f"verdict under its own code (Table 14): those conclusions depend on its "
                   f"defects, not only on the methods it compares.")
    return out


def limitations(store: RunStore, claims: list[Claim]) -> list[str]:
    """What the numbers above cannot say, with the numbers that bound it."""
    rep = reproduction(store)
    seeds = sorted(set(int(s) for s in rep["seeds"])) if not rep.empty else []
    undecided = sum(c.verdict == "inconclusive" for c in claims)
    out = [f"Seeds: each table row has {' or '.join(map(str, seeds)) or 'no'} seeds, as in the "
           f"original; {undecided} of {len(claims)} claims stay inconclusive at that count, and "
           f"the intervals of Tables 1–8 are wide where seeds disagree (a seed that never "
           f"learns widens its row's interval most).",
           "Each published value is the mean of one 5-seed run of the original's code, whose "
           "REINFORCE networks were built before seeding (defect 6) and whose seeds are not "
           "given: they cannot be re-run, so a published value is compared with our interval, "
           "not seed by seed.",
           "The replica follows the original's listings; where they are cut off (the line that "
           "standardises the returns: we divide by the per-episode standard deviation, as the "
           "rest of the line implies) or leave a choice open, it does what the listing does.",
           f"One machine and one precision: every run trained on "
           f"{', '.join(sorted({str(m.get('device')) for m in store.meta.values()})) or 'cpu'} "
           f"in float32; the wall-time claims compare runs of this machine, not the "
           f"original's.",
           "Regret counts exploration: a softmax policy with τ = 1 keeps exploring, so its "
           "training return stays below its greedy evaluation (Table 11). The reverse can "
           "happen to REINFORCE: its greedy evaluation takes the policy's most likely action, "
           "which a policy trained by sampling need not make good (on Acrobot-v1 it often "
           "scores below the last training episodes, Table 11)."]
    return out
