"""The report's first page: a few generated sentences and one small table of what was found
(rows against the published values, by interval; the claims' verdicts; the replica; seeds
that never learn; the largest single-defect effect; wall time), all from the data.
"""

from __future__ import annotations

import math

import pandas as pd

from rlstudy.report.ablations import ablation_effects
from rlstudy.report.claims import Claim
from rlstudy.report.explain import checkable_claims
from rlstudy.report.original import ALGORITHMS, DEFECT_NAMES, SECTIONS, SEED_FIGURES
from rlstudy.report.plan import OUTCOMES, READINGS, reading
from rlstudy.report.provenance import busy_s
from rlstudy.report.store import RunStore, many_seed_runs, trained_runs
from rlstudy.report.tables import never_learned_regrets, reproduction
from rlstudy.report.text import and_list, fmt_count, fmt_minutes, fmt_pct, fmt_regret
from rlstudy.stats import is_number

__all__ = ["summary_table", "summary_sentences", "part_times"]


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
                     "Claims: confirmed / refuted / equivalent / inconclusive":
                         " / ".join(str(sum(c.verdict == v for c in mine)) for v in OUTCOMES),
                     "Largest gap (ours / published)": _largest_gap(part),
                     "Training (min)": _training_min(store, algo, env)})
    return pd.DataFrame(rows)


def _training_min(store: RunStore, algorithm: str | None, env: str | None) -> str:
    """Minutes of training summed over the study's runs of one algorithm and env (all: None)."""
    r = trained_runs(store)
    r = r[r["part"] == "study"]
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
    r = trained_runs(store)
    wall = r["wall_time_s"].fillna(0).astype(float).groupby(r["part"], sort=False)
    n, total = wall.size(), wall.sum()
    first = [p for p in ("study", "replica", "ablations") if p in n.index]
    return [(p, int(n[p]), float(total[p])) for p in first + [p for p in n.index
                                                              if p not in first]]


def summary_sentences(store: RunStore, claims: list[Claim],
                      replica_claims: list[Claim] | None = None) -> list[str]:
    """At most 8 sentences, each generated from the numbers: the reproduction per algorithm, the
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
    for algo, name in ALGORITHMS:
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
    """'Of 33 claims of the original, one check each (after Holm's adjustment), our
    corrected runs confirm 8, refute 6, find 3 equivalent and leave 16 undecided (4 of them
    not testable here, 2 awaiting runs); read on both codes: ...'."""
    n = {v: sum(c.verdict == v for c in claims) for v in OUTCOMES}
    untestable = sum(c.reason.startswith("not testable") for c in claims)
    waiting = sum(c.reason.startswith("awaiting") for c in claims)
    why = [f"{untestable} of them not testable from these runs"] if untestable else []
    why += [f"{waiting} awaiting runs"] if waiting else []
    text = (f"Of {len(claims)} claims of the original, one check each (headline verdicts, "
            f"after Holm's adjustment), our corrected runs confirm {n['confirmed']}, refute "
            f"{n['refuted']}, find {n['equivalent']} equivalent and leave "
            f"{n['inconclusive']} undecided" + (f" ({', '.join(why)})" if why else ""))
    if checkable_claims(claims, replica_claims or []):
        by = {c.id: c for c in replica_claims or []}
        read = [reading(c.kind, c.verdict, by[c.id].verdict if c.id in by else None)
                for c in claims]
        counts = [(r, read.count(r)) for r in READINGS if read.count(r)]
        text += "; read on both codes: " + and_list(f"{k} {r}" for r, k in counts)
    return text + "."


def _ablation_sentence(store: RunStore) -> list[str]:
    """The single change of the ablations that moves regret most (none without ablations)."""
    eff = ablation_effects(store)
    eff = eff[eff["single"].astype(bool)]
    if eff.empty:
        return []
    biggest = eff.loc[eff["effect"].map(lambda e: abs(e.estimate)).idxmax()]
    d = biggest["defect"]
    what = (f"defect {int(d)} ({DEFECT_NAMES[int(d)]})" if is_number(d)
            else f"'{biggest['variant']}' (a choice, not a defect)")
    return [f"Of the ablations, switching on {what} alone changes regret most: "
            f"{fmt_pct(biggest['effect'].estimate)} on {biggest['env']}, in "
            f"{_configuration(store, biggest['reference'])} ({biggest['direction']})."]


def _timing_sentence(store: RunStore) -> list[str]:
    """Training summed per part and the wall time while runs trained (none without runs)."""
    times = part_times(store)
    if not times:
        return []
    cpus = sorted({str((m.get("machine") or {}).get("cpus")) for m in store.meta.values()
                   if (m.get("machine") or {}).get("cpus")})
    busy = busy_s(store.meta[i] for i in trained_runs(store).index)
    wall = (f", and {fmt_minutes(busy)} min of wall time, side by side on a "
            f"{'/'.join(cpus) or '?'}-core machine" if busy is not None else "")
    return [f"The {fmt_count(sum(n for _, n, _ in times), 'trained run')} took "
            f"{fmt_minutes(sum(t for _, _, t in times))} min of training, summed "
            f"({', '.join(f'{part} {fmt_minutes(t)}' for part, _, t in times)}){wall}."]


def _never_learned(store: RunStore, dead: pd.DataFrame) -> str:
    """'2 seeds in 2 rows never learn (Table 12: 1 of 5 each in T7.2 and T8.4); without them
    those rows' regret falls from ... to ..., against the published ...; in the wider figure
    runs 5 of 20 do (Figure 6, without baseline) ...'."""
    most = int(dead["never_learned"].max())
    top = dead[dead["never_learned"] == most]
    where = (f"{most} of {int(top['seeds'].iloc[0])} each in {and_list(top['name'])}"
             if len(top) > 1 else f"most in {top['name'].iloc[0]}, {most} of "
             f"{int(top['seeds'].iloc[0])}")
    fails = [never_learned_regrets(store, r) for r in dead["run_id"]]
    falls = and_list(f"from {fmt_regret(f.regret_all)} to {fmt_regret(f.regret_alive)}"
                     if not math.isnan(f.regret_alive) else
                     f"from {fmt_regret(f.regret_all)} (no seed learns)"
                     for f in fails if f is not None)
    wide = [(fig, row["variant"], never_learned_regrets(store, str(r))) for fig in SEED_FIGURES
            for r, row in many_seed_runs(store, fig).iterrows()]
    failed = [(fig, v, f) for fig, v, f in wide if f is not None and f.dead]
    more = ("" if not failed else "; in the wider figure runs " + and_list(
        f"{f.dead} of {f.seeds} do (Figure {fig}, {v})" for fig, v, f in failed))
    return (f"{fmt_count(int(dead['never_learned'].sum()), 'seed')} in "
            f"{fmt_count(len(dead), 'row')} never learn (Table 12: {where}); without them "
            f"{'that row' if len(dead) == 1 else 'those rows'}' regret falls {falls}, against "
            f"the published {and_list(fmt_regret(p) for p in dead['published'])}{more}.")


def _configuration(store: RunStore, run_id: str) -> str:
    """'Table 3 row 3's configuration' (or the run's label) for the run an ablation changes."""
    if run_id in store.runs.index:
        r = store.runs.loc[run_id]
        if is_number(r["table"]):
            return f"Table {int(r['table'])} row {int(r['row'])}'s configuration"
        if is_number(r["figure"]):
            return f"Figure {int(r['figure'])}'s configuration"
    return "its configuration"
