"""The original report's inferences (its sections 1.3 and 2.3) wired to the runs: which
check of :mod:`rlstudy.report.claims` reads which runs, of the study or of a variant (the
replica of the original's code), section by section in the original's order.

One check per claim, on every seed the study has for its configuration: a figure's claims
read the widest run of the figure's configuration (Figure 4's 10 seeds for Figure 3, the
20-seed runs for Figures 5–6; their first 5 seeds are the table rows'), else the figure's
5-seed rows. A claim across rows is one regression over the rows it covers. A "best row"
claim is checked on seeds that did not pick it (runs named ``<row>-fresh``, or the seeds a
wider run adds to its row).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any, Literal

import numpy as np
import pandas as pd

from rlstudy.envfacts import SOLVED_THRESHOLD as GYM_SOLVED
from rlstudy.report import plan
from rlstudy.report.claim_specs import claim_text, spec
from rlstudy.report.claims import (
    Claim,
    about_claim,
    band_claim,
    contrast_claim,
    converged_at,
    missing_claim,
    smoother_with_more_seeds,
    solved_claim,
    sooner_claim,
    time_claim,
    untestable_claim,
    values_claim,
    wall_time_claim,
    with_holm,
)
from rlstudy.report.original import SECTIONS, SEED_SOLVED, STATED, STATED_WALL_TIME
from rlstudy.report.store import RunStore, figure_pair, many_seed_runs, never_learned, table_runs
from rlstudy.report.tables import return_range, table_rows
from rlstudy.report.text import fmt_bar, fmt_episodes, fmt_lr, fmt_p, fmt_regret, fmt_return
from rlstudy.stats import cell_contrast, contrast_weights, fisher_p, is_number

__all__ = ["check_claims", "construction_notes", "fresh_params", "WALL_TIME_WHY"]

WALL_TIME_WHY = (f"{plan.UNTIMED}, and no isolated timings of these runs are committed "
                 "(tools/time_isolated.py)")

#: (env, table) -> the rows whose fresh seeds the "best row" claim needs, as params files
#: to train (the best row and its rival, picked on seeds 0-4 of our corrected runs).
FRESH_SUFFIX = "-fresh"


def _num(x: Any) -> float:
    """A number from a table cell, nan for None."""
    return float(x) if is_number(x) else math.nan


def _row_name(table: int, row: int) -> str:
    return f"T{table}.{row}"


def fresh_params(run_id: str) -> str:
    """The params file of a table row's fresh seeds: params/<run id>-fresh.yaml."""
    return f"params/{run_id}{FRESH_SUFFIX}.yaml"


class _Wiring:
    """Builds one section's claims from a store (the study or one variant's runs)."""

    def __init__(self, store: RunStore, series: str | None, section: str, algo: str, env: str,
                 tables: tuple[int, ...], figures: tuple[int, ...]) -> None:
        self.store, self.series, self.section = store, series, section
        self.algo, self.env, self.tables, self.figures = algo, env, tables, figures
        self.fig = figures[0]
        self.prefix = f"{algo}-{env.split('-')[0].lower()}/"
        self.pair = figure_pair(store, self.fig, series)
        self.wide = self._widest()
        self.rows = pd.concat([table_rows(store, t, series) for t in tables])
        self.threshold = SEED_SOLVED[env]
        self.notes: list[Claim] = []  # true by construction: shown as notes, not verdicts
        self.words: dict[str, str] = {}  # slug -> the claim's words, from its spec
        self.labels = ("type 1", "type 2") if algo == "dqn" else ("without baseline",
                                                                  "with baseline")
        self.out: list[Claim] = []

    def _widest(self) -> tuple[str, str] | None:
        """(variant 0, variant 1) run ids with the most seeds of the figure's configuration:
        Figure 4's runs for Figure 3, the wider fig<N>- runs, else the figure's own rows."""
        if self.algo == "dqn" and self.fig == 3:
            four = figure_pair(self.store, 4, self.series)
            if four is not None:
                return four[0].name, four[1].name
        many = many_seed_runs(self.store, self.fig, self.series)
        m0, m1 = many[many["variant_key"] == 0], many[many["variant_key"] == 1]
        if not m0.empty and not m1.empty:
            return str(m0.index[0]), str(m1.index[0])
        return (str(self.pair[0].name), str(self.pair[1].name)) if self.pair is not None \
            else None

    def text(self, slug: str, **facts: Any) -> str:
        """Claim ``slug``'s sentence in this section, from its spec (:mod:`claim_specs`)."""
        base = {"fig": self.fig, "tables": ", ".join(map(str, self.tables)),
                "table_b": self.tables[-1], "seeds": "", "env": self.env,
                "bar": f"{self.threshold:g}",
                "kinds": "types" if self.algo == "dqn" else "variants"}
        words = spec(slug, self.section).words.format(**{**base, **facts})
        self.words[slug] = f"{words[:1].upper()}{words[1:]}"
        return claim_text(spec(slug, self.section), **{**base, **facts})

    def add(self, slug: str, text: str, build: Callable[[str], Claim], needs: bool,
            missing: str) -> None:
        """Append the claim ``build`` makes (given its id), or one awaiting its runs."""
        cid = self.prefix + slug
        c = build(cid) if needs else missing_claim(cid, self.section, text, missing)
        c.words = self.words.get(slug, "")
        self.out.append(c)

    def ids(self) -> tuple[str, str]:
        """The widest runs' ids (a claim that reads them is built only when they exist)."""
        assert self.wide is not None
        return self.wide

    def m(self, k: int) -> np.ndarray:
        return self.store.matrix(self.ids()[k])

    def r(self, k: int) -> np.ndarray:
        """Per-seed regret of the widest run k over the two runs' common episodes."""
        assert self.wide is not None
        return self.store.seed_regrets(self.wide[k], self.common())

    def learned(self, run_id: str) -> np.ndarray:
        return ~never_learned(self.store, run_id)

    def learned_pair(self) -> tuple[np.ndarray, np.ndarray]:
        assert self.wide is not None
        return self.learned(self.wide[0]), self.learned(self.wide[1])

    def common(self) -> int:
        assert self.wide is not None
        return int(min(self.store.runs.loc[r, "episodes_run"] for r in self.wide))

    def published_pair(self) -> str:
        """'T1.1 160.2k vs T2.1 167.4k': the original's regrets of the figure's two rows."""
        if self.pair is None:
            return "–"
        p = [(int(x["table"]), int(x["row"]), x["published_regret"]) for x in self.pair
             if is_number(x["table"])]
        if len(p) < 2 or not all(is_number(v) for *_, v in p):
            return "–"
        return " vs ".join(f"{_row_name(t, r)} {fmt_regret(v)}" for t, r, v in p)

    def regret_claim(self, cid: str, text: str, a: int, b: int, original: str) -> Claim:
        """Claim 'widest run a has lower regret than widest run b'."""
        assert self.wide is not None
        la, lb = self.learned_pair()
        return values_claim(cid, self.section, text, self.r(a), self.r(b),
                            ((la, lb)[a], (la, lb)[b]), (self.labels[a], self.labels[b]),
                            (self.wide[a], self.wide[b]), original=original)


def _log_regrets(w: _Wiring, rows: pd.DataFrame
                 ) -> tuple[np.ndarray, list[str], list[str], dict[str, tuple[int, int]]]:
    """(log per-seed regret [N] over each table's common episodes of the seeds that learn,
    cell name [N], run ids, {row: (stuck, seeds)} of the rows with a seed that never learns)
    of table rows (table, row, run_id, episodes_run): the mixture rule, so that a stuck
    seed's regret does not stand in a regression of learners."""
    ys, cells, stuck = [], [], {}
    shortest = rows.groupby("table")["episodes_run"].transform("min").astype(int)
    for (_, r), e in zip(rows.iterrows(), shortest):
        v = w.store.seed_regrets(r["run_id"], int(e))
        learned = w.learned(r["run_id"])
        name = _row_name(int(r["table"]), int(r["row"]))
        if not learned.all():
            stuck[name] = (int((~learned).sum()), int(learned.size))
        ys.append(np.log(np.maximum(v[learned], 1e-9)))
        cells += [name] * int(learned.sum())
    return np.concatenate(ys), cells, list(rows["run_id"]), stuck


def _matched_rows(rows: pd.DataFrame, factor: str, sides: tuple[str, str], matched_on: str
                  ) -> tuple[pd.DataFrame, pd.DataFrame]:
    """(rows at a level of ``matched_on`` where both ``sides`` of ``factor`` have a row in the
    same table, the others): a claim "in general" over rows that also differ in another
    factor is compared at matched levels of it, not across them."""
    if rows.empty:
        return rows, rows
    keep = rows.groupby(["table", matched_on])[factor].transform(
        lambda col: set(sides) <= set(col)).astype(bool)
    return rows[keep], rows[~keep]


def _contrast(w: _Wiring, cid: str, text: str, rows: pd.DataFrame,
              side: Callable[[pd.Series], int | None], stratum: Callable[[pd.Series], Any],
              labels: tuple[str, str], split: Callable[[pd.Series], Any] | None,
              split_name: str, original: str, matched_note: str = "") -> Claim:
    """Claim 'side 0 rows lower than side 1 rows' as one cell-means regression of log
    regret over ``rows``; ``split``: a factor whose levels get a contrast of their own
    (the sides' rows at each level), to say if the effect flips; ``matched_note``: how the
    rows were matched (said in the claim's detail)."""
    y, cells, runs, stuck = _log_regrets(w, rows)

    counts = {name: cells.count(name) for name in set(cells)}
    thin = [name for name in (_row_name(int(r["table"]), int(r["row"]))
                              for _, r in rows.iterrows()) if counts.get(name, 0) < 2]

    def groups(keep: Callable[[pd.Series], bool]) -> dict[Any, tuple[list[str], list[str]]]:
        g: dict[Any, tuple[list[str], list[str]]] = {}
        for _, r in rows.iterrows():
            s = side(r)
            if s is None or (s == 0 and not keep(r)) or \
                    _row_name(int(r["table"]), int(r["row"])) in thin:  # < 2 learners: no mean
                continue
            g.setdefault(stratum(r), ([], []))[s].append(_row_name(int(r["table"]),
                                                                    int(r["row"])))
        return g

    c = cell_contrast(y, cells, contrast_weights(groups(lambda r: True)))
    seeds = [sum(int(r["n_seeds"]) - stuck.get(_row_name(int(r["table"]), int(r["row"])),
                                               (0, 0))[0]
                 for _, r in rows.iterrows() if side(r) == k) for k in (0, 1)]
    res = plan.ratio_contrast(c, (seeds[0], seeds[1]), "regression of log regret (HC2), "
                                                       "TOST ±10%")
    detail = ""
    if split is not None:
        levels = sorted({split(r) for _, r in rows.iterrows() if side(r) == 0})
        def at(level: Any) -> Callable[[pd.Series], bool]:
            return lambda r: split(r) == level

        per = [(lv, cell_contrast(y, cells, contrast_weights(groups(at(lv))))) for lv in levels]
        signs = {np.sign(k.estimate) for _, k in per if k.p < plan.ALPHA / len(per)}
        parts = ", ".join(f"{split_name} {lv}: {math.exp(k.estimate):.2f}× (p {fmt_p(k.p)})"
                          for lv, k in per)
        detail = f"per {split_name}: {parts}" if len(per) > 1 else ""
        if len(signs) > 1:  # decided both ways (Bonferroni over the levels): it depends
            weakest = max((k.p for _, k in per if k.p < plan.ALPHA / len(per)))
            res = plan.mark(res, outcome="depends", p=min(1.0, weakest * len(per)),
                            reason=f"depends on the {split_name}")
            verdicts = ", ".join(
                f"{split_name} {lv}: {labels[0]} "
                f"{'lower' if k.estimate < 0 else 'higher'} ({math.exp(k.estimate):.2f}×, p "
                f"{fmt_p(k.p)})" if k.p < plan.ALPHA / len(per) else
                f"{split_name} {lv}: undecided ({math.exp(k.estimate):.2f}×, p {fmt_p(k.p)})"
                for lv, k in per)
            detail = (f"depends on the {split_name}: {verdicts} (each level's p against "
                      f"{plan.ALPHA / len(per):.3g}, Bonferroni over the {len(per)} levels)")
    every = [sum(int(r["n_seeds"]) for _, r in rows.iterrows() if side(r) == k) for k in (0, 1)]
    mixture = ("" if not stuck else
               "the seeds that never learn left out of the regression (the mixture rule): "
               + ", ".join(f"{k} of {n} in {row}" for row, (k, n) in stuck.items())
               + f"; seeds that learn: {labels[0]} {seeds[0]} of {every[0]}, {labels[1]} "
               f"{seeds[1]} of {every[1]}, Fisher p "
               f"{fmt_p(fisher_p(seeds[0], every[0], seeds[1], every[1]))}"
               + (f"; left out, fewer than 2 seeds that learn: {', '.join(thin)}" if thin
                  else ""))
    detail = "; ".join(x for x in (matched_note, mixture, detail) if x)
    return contrast_claim(cid, w.section, text, res, labels, runs, detail, original)


def _dqn_claims(w: _Wiring) -> None:
    s, fig, (t_a, t_b) = w.section, w.fig, w.tables
    la, lb = w.labels
    miss = f"the runs of Figure {fig}"
    rows = w.rows
    matched, unmatched = _matched_rows(rows, "policy", ("softmax", "epsilon_greedy"),
                                       "learning_rate")
    pub = matched.assign(p=matched["published_regret"].map(_num)) if not matched.empty \
        else matched
    pairs = [(int(sr.p < er.p)) for _, g in pub.groupby(["table", "learning_rate"])
             for _, sr in g[g["policy"] == "softmax"].iterrows()
             for _, er in g[g["policy"] == "epsilon_greedy"].iterrows()] if not pub.empty \
        else []
    text = w.text("softmax-general")
    left_out = ("" if unmatched.empty else
                "; left out, no epsilon-greedy row at its learning rate: " + ", ".join(
                    f"{_row_name(int(r['table']), int(r['row']))} (lr "
                    f"{fmt_lr(r['learning_rate'])})" for _, r in unmatched.iterrows()))
    w.add("softmax-general", text, lambda cid: _contrast(
        w, cid, text, matched, lambda r: {"softmax": 0, "epsilon_greedy": 1}.get(r["policy"]),
        lambda r: (int(r["table"]), float(r["learning_rate"])), ("softmax", "epsilon-greedy"),
        lambda r: fmt_lr(r["learning_rate"]), "learning rate",
        f"softmax lower in {sum(pairs)}/{len(pairs)} pairs at matched learning rates",
        matched_note="compared at matched learning rates" + left_out), bool(pairs),
        f"softmax and epsilon-greedy rows at a common learning rate in Tables {t_a} and {t_b}")
    wide = "" if w.wide is None or w.pair is None or w.wide[0] == w.pair[0].name else \
        f", {int(w.store.runs.loc[w.wide[0], 'n_seeds'])} seeds"
    text = w.text("spread-same", seeds=wide)
    w.add("spread-same", text, lambda cid: band_claim(
        cid, s, text, w.m(0)[:, :w.common()], w.m(1)[:, :w.common()], w.labels, "same",
        w.wide or (), f"said of Figure {fig}"), w.wide is not None, miss)
    limits = return_range(w.env)
    if w.env == "CartPole-v1":
        text = w.text("type1-sooner")
        w.add("type1-sooner", text, lambda cid: sooner_claim(
            cid, s, text, w.m(0), w.m(1), w.labels, w.threshold, 100, w.wide or (),
            f"said of Figure {fig}"), w.wide is not None, miss)
        about = STATED.dqn_cartpole_return
        text = w.text("about-250", about=f"{about:g}")
        w.add("about-250", text, lambda cid: about_claim(
            cid, s, text, {la: w.m(0)[:, -100:].mean(axis=1), lb: w.m(1)[:, -100:].mean(axis=1)},
            about, "return over the last 100 episodes", fmt_return, w.wide or (),
            f"about {about:g}, read from Figure 2", limits), w.wide is not None, miss)
        _solved(w, w.text("solved"), "solved, from Figure 2")
    else:
        around = STATED.dqn_acrobot_converged_by
        text = w.text("converge-600", about=f"{around:g}", seeds=wide)
        w.add("converge-600", text, lambda cid: about_claim(
            cid, s, text, {la: converged_at(w.m(0), 500.0), lb: converged_at(w.m(1), 500.0)},
            around, "episode where the 100-episode mean reaches its final level (within 25; "
            "the earliest possible is episode 99, counted from 0)",
            fmt_episodes, w.wide or (), f"about {around:g} episodes, read from Figure 3"),
            w.wide is not None, miss)
    text = w.text("type1-lower", seeds=wide)
    w.add("type1-lower", text, lambda cid: _slightly(
        w.regret_claim(cid, text, 0, 1, w.published_pair())), w.wide is not None, miss)
    _dqn_row_claims(w)


def _slightly(c: Claim) -> Claim:
    """A "slightly lower" claim (the original's words): decided as a directional one, but a
    difference shown negligible (equivalent, inside ±10%) does not contradict it."""
    c.result = plan.mark(c.result, kind="slightly")
    return c


def _dqn_row_claims(w: _Wiring) -> None:
    """Type 1 against type 2 row for row, wall time and (Acrobot) smoothness."""
    (t_a, t_b), (la, lb), rows = w.tables, w.labels, w.rows
    ra = table_runs(w.store, t_a, w.series).set_index("row")
    rb = table_runs(w.store, t_b, w.series).set_index("row")
    common = sorted(set(ra.index) & set(rb.index))
    won = sum(int(_num(ra.loc[r, "published_regret"]) < _num(rb.loc[r, "published_regret"]))
              for r in common)
    both_rows = rows[rows["row"].isin(common)] if not rows.empty else rows
    text = w.text("type1-rows")
    w.add("type1-rows", text, lambda cid: _slightly(_contrast(
        w, cid, text, both_rows, lambda r: 0 if int(r["table"]) == t_a else 1,
        lambda r: int(r["row"]), (la, lb), lambda r: int(r["row"]), "row",
        f"type 1 lower in {won}/{len(common)} rows")), bool(common),
        f"rows shared by Tables {t_a} and {t_b}")
    _wall_time(w, w.text("wall-time"), "same")
    if w.env == "Acrobot-v1":
        many = figure_pair(w.store, 4, w.series)
        _smoother(w, w.text("smoother", smoother="Figure 4 vs 3"),
                  (many[0].name, many[1].name) if many is not None else None,
                  "the runs of Figures 3 and 4", "Figure 4 slightly smoother")


def _wall_time(w: _Wiring, text: str, claim: Literal["longer", "same"]) -> None:
    """The wall-time claim of a section, from isolated timings when they are committed."""
    original = STATED_WALL_TIME[w.prefix.rstrip("/")]

    def build(cid: str) -> Claim:
        times = w.store.timings_for(cid, w.series, w.wide) if w.wide else None
        if times is None:
            return untestable_claim(cid, w.section, text, WALL_TIME_WHY, w.wide or (), original)
        steps = tuple(float(w.store.runs.loc[r, "seed_steps"] or math.nan) for r in w.ids())
        return wall_time_claim(cid, w.section, text, times, w.labels, w.ids(), claim,
                               (steps[0], steps[1]), original)

    w.add("wall-time", text, build, True, "")


def _smoother(w: _Wiring, text: str, many: tuple[str, str] | None, missing: str,
              original: str) -> None:
    """'More seeds give a smoother curve': the figure's own 5-seed runs against ``many``
    (the same configurations with more seeds). True by construction (the mean of n seeds
    varies as 1/√n of one seed's): a note with its numbers, never a verdict."""
    la, lb = w.labels
    few = w.pair
    if many is None or few is None or many == (few[0].name, few[1].name):
        return
    note = smoother_with_more_seeds(
        w.prefix + "smoother", w.section, text,
        {la: w.store.matrix(few[0].name), lb: w.store.matrix(few[1].name)},
        {la: w.store.matrix(many[0]), lb: w.store.matrix(many[1])}, many, original)
    note.words = w.words.get("smoother", "")
    w.notes.append(note)


def _solved(w: _Wiring, text: str, original: str) -> None:
    """'Both variants solve the env', on the widest runs' last-100 mean returns."""
    def build(cid: str) -> Claim:
        assert w.wide is not None
        finals = {lab: w.store.matrix(r)[:, -100:].mean(axis=1)
                  for lab, r in zip(w.labels, w.wide)}
        learned = {lab: w.learned(r) for lab, r in zip(w.labels, w.wide)}
        return solved_claim(cid, w.section, text, finals, learned, w.threshold, fmt_return,
                            w.wide, original, return_range(w.env))
    w.add("solved", text, build, w.wide is not None, f"the runs of Figure {w.fig}")


def _fresh(w: _Wiring, run_id: str, episodes: int
           ) -> tuple[np.ndarray, np.ndarray, str] | None:
    """(regret over the first ``episodes``, learned, the run they come from) of a row's fresh
    seeds: its -fresh run, or the seeds its wider source run adds (for a variant's row, which
    trains its own seeds, the variant's run of the file its params file names); None while
    neither is there."""
    runs = w.store.runs
    if run_id + FRESH_SUFFIX in runs.index:
        rid = run_id + FRESH_SUFFIX
        return w.store.seed_regrets(rid, episodes), w.learned(rid), rid
    src = runs.loc[run_id, "results_from"]
    named = w.store.config(run_id).get("results_from")  # a variant's row trains its own seeds
    if not isinstance(src, str) and isinstance(named, str):
        src = Path(named).stem
    wider = [i for i in runs.index if isinstance(src, str) and i.endswith("/" + src)
             and w.store.series(i) == w.store.series(run_id)]
    if not wider:
        return None
    mine = set(w.store.returns[run_id]["seed"].unique())
    seeds = np.sort(w.store.returns[wider[0]]["seed"].unique())
    keep = np.array([s not in mine for s in seeds])
    if not keep.any():
        return None
    return (w.store.seed_regrets(wider[0], episodes)[keep], w.learned(wider[0])[keep],
            wider[0])


def _best_row(w: _Wiring, cid: str, text: str, rows: pd.DataFrame,
              relation: Literal["lower", "equal"], original: str) -> Claim:
    """Claim about the lowest-regret row (by its seeds 0-4, over the table's common
    episodes): its critic rate is lower than / equal to its policy rate. Checked on fresh
    seeds: the best row against the best row on the other side of the relation."""
    e = int(rows["episodes_run"].min())
    rows = rows.assign(common=[float(np.mean(w.store.seed_regrets(r, e))) for r in rows["run_id"]])
    ranked = rows.sort_values("common")

    def holds(r: pd.Series) -> bool:
        lr, clr = float(r["learning_rate"]), float(r["critic_learning_rate"])
        return clr < lr if relation == "lower" else math.isclose(clr, lr)

    best = ranked.iloc[0]
    others = ranked[[holds(r) != holds(best) for _, r in ranked.iterrows()]]
    if others.empty:
        return missing_claim(cid, w.section, text, "a row on the other side of the relation",
                             original)
    rival = others.iloc[0]
    fb, fr = _fresh(w, best["run_id"], e), _fresh(w, rival["run_id"], e)
    words = "lower than" if relation == "lower" else "equal to"
    if fb is None or fr is None:
        need = [fresh_params(r["run_id"]) for r, f in ((best, fb), (rival, fr)) if f is None]
        c = missing_claim(cid, w.section, text, ", ".join(need), original)
        c.sentence = (f"Rows {int(best['row'])} (best on seeds 0–4) and {int(rival['row'])} "
                      f"(the best whose critic rate is not {words} its policy's) await "
                      f"fresh seeds 5–9: {', '.join(need)}.")
        return c
    names = (f"row {int(best['row'])}", f"row {int(rival['row'])}")
    c = values_claim(cid, w.section, text, fb[0], fr[0], (fb[1], fr[1]), names,
                     (fb[2], fr[2]),
                     original=original)
    flip = {"confirmed": "confirmed" if holds(best) else "refuted",
            "refuted": "refuted" if holds(best) else "confirmed"}
    out = flip.get(c.result.outcome, c.result.outcome)
    c.result = plan.mark(c.result, outcome=out)
    c.verdict = out  # type: ignore[assignment]
    c.sentence = (f"On fresh seeds, over the first {e:,} episodes: " + c.sentence +
                  f" Row {int(best['row'])}: critic {fmt_lr(best['critic_learning_rate'])}, "
                  f"policy {fmt_lr(best['learning_rate'])}.")
    lr_b, lr_r = float(best["learning_rate"]), float(rival["learning_rate"])
    if not math.isclose(lr_b, lr_r):  # a confound the design cannot remove: say so
        c.sentence += (f" Confounded: the two rows also differ in the policy's learning rate "
                       f"({fmt_lr(lr_b)} against {fmt_lr(lr_r)}), which Table "
                       f"{int(best['table'])} never varies apart from the critic's, so the "
                       f"verdict cannot be laid on the critic rate alone.")
    return c


def _reinforce_table_claims(w: _Wiring) -> None:
    """The claims about Tables 5-8's rows: the short rows, the best row's critic rate."""
    t_a, t_b = w.tables
    text = w.text("short-rows")
    rows = w.rows
    w.add("short-rows", text, lambda cid: _contrast(
        w, cid, text, rows,
        lambda r: 0 if int(r["episodes_run"]) == int(rows[rows["table"] == r["table"]]
                                                     ["episodes_run"].min()) else 1,
        lambda r: int(r["table"]), ("short rows", "longer rows"), None, "",
        "the 500-episode rows converge fast"),
        not rows.empty and rows.groupby("table")["episodes_run"].nunique().max() > 1,
        "tables with rows of different lengths")
    relation: Literal["lower", "equal"] = "lower" if w.env == "CartPole-v1" else "equal"
    rb = table_rows(w.store, t_b, w.series)
    best_pub = rb.loc[rb["published_regret"].idxmin()] if not rb.empty else None
    text = w.text("best-row", relation="lower than" if relation == "lower" else "equal to")
    w.add("best-row", text, lambda cid: _best_row(
        w, cid, text, rb, relation,
        f"row {int(best_pub['row'])}: critic {fmt_lr(best_pub['critic_learning_rate'])}, policy "
        f"{fmt_lr(best_pub['learning_rate'])}" if best_pub is not None else "–"),
        not rb.empty, f"the runs of Table {t_b}")


def _reach(w: _Wiring, text: str, k: int, label: str, target: float
           ) -> Callable[[str], Claim]:
    """The builder of 'variant k reaches -100 by about episode ``target``' (Figure 6)."""
    def build(cid: str) -> Claim:
        return time_claim(cid, w.section, text, w.m(k), label, -100.0, 20, target,
                          (w.ids()[k],), f"about episode {target:.0f}, read from Figure 6")
    return build


def _almost(w: _Wiring, cid: str, text: str, almost: float) -> Claim:
    """'Both variants converge to almost ``almost``': one-sided, each variant's last-100
    mean return against the bar a reader would accept for "almost" the best return,
    gymnasium's solved bar (475 on CartPole-v1), not a band around it (half of a ±25% band
    about 500 lies above the best possible return)."""
    bar = GYM_SOLVED[w.env]
    c = solved_claim(cid, w.section, text, {lab: w.store.matrix(r)[:, -100:].mean(axis=1)
                                            for lab, r in zip(w.labels, w.ids())},
                     {lab: w.learned(r) for lab, r in zip(w.labels, w.ids())}, bar,
                     fmt_return, w.ids(), f"almost {almost:g}, read from Figure 5",
                     return_range(w.env))
    c.sentence = (f"“Almost {almost:g}” read as at least gymnasium's solved bar, "
                  f"{fmt_bar(bar)}, one-sided: " + c.sentence)
    return c


def _reinforce_claims(w: _Wiring, matched: tuple[str, str] | None) -> None:
    s, fig = w.section, w.fig
    la, lb = w.labels
    miss = f"the runs of Figure {fig}"
    n = "" if w.wide is None else f", {int(w.store.runs.loc[w.wide[0], 'n_seeds'])} seeds"
    _reinforce_table_claims(w)
    text = w.text("baseline-spread", seeds=n)
    w.add("baseline-spread", text, lambda cid: band_claim(
        cid, s, text, w.m(1)[:, :w.common()], w.m(0)[:, :w.common()], (lb, la), "much lower",
        (w.ids()[1], w.ids()[0]), f"said of Figure {fig}: much lower"), w.wide is not None,
        miss)
    text = w.text("baseline-sooner", seeds=n)
    w.add("baseline-sooner", text, lambda cid: sooner_claim(
        cid, s, text, w.m(1), w.m(0), (lb, la), w.threshold, 100, (w.ids()[1], w.ids()[0]),
        f"said of Figure {fig}"), w.wide is not None, miss)
    if w.env == "Acrobot-v1":
        for k, label, target in ((1, lb, STATED.with_baseline_reaches_100_by),
                                 (0, la, STATED.without_baseline_reaches_100_by)):
            text = w.text(f"reach-{target:.0f}", label=label, about=f"{target:.0f}", seeds=n)
            w.add(f"reach-{target:.0f}", text, _reach(w, text, k, label, target),
                  w.wide is not None, miss)
    text = w.text("baseline-lower", seeds=n)
    w.add("baseline-lower", text, lambda cid: w.regret_claim(cid, text, 1, 0,
                                                             w.published_pair()),
          w.wide is not None, miss)
    if matched is not None:
        with_b, without = matched
        text = w.text("baseline-matched")
        e = int(min(w.store.runs.loc[with_b, "episodes_run"],
                    w.store.runs.loc[without, "episodes_run"]))
        w.add("baseline-matched", text, lambda cid: values_claim(
            cid, s, text, w.store.seed_regrets(with_b, e), w.store.seed_regrets(without, e),
            (w.learned(with_b), w.learned(without)), (lb, la), (with_b, without),
            original="not run in the original"), True, "")
    _solved(w, w.text("solved", seeds=n), f"solved, from Figure {fig}")
    if w.env == "CartPole-v1":
        almost = STATED.reinforce_cartpole_return
        text = w.text("about-500", about=f"{almost:g}", seeds=n)
        w.add("about-500", text, lambda cid: _almost(w, cid, text, almost), w.wide is not None,
              miss)
    _smoother(w, w.text("smoother", smoother=f"Figure {fig}b vs {fig}"), w.wide,
              f"the wider runs of Figure {fig}", "said of Figure " + str(fig))
    _wall_time(w, w.text("wall-time"), "longer")


def check_claims(store: RunStore, series: str | None = None,
                 matched: Mapping[str, tuple[str, str]] | None = None) -> list[Claim]:
    """Every inference of the original report, one check each, on the study's runs
    (``series`` None) or on a variant's (e.g. 'replica'), with Holm's adjustment over the
    list. ``matched``: env -> (with-baseline run, without-baseline run) at the same policy
    step size (the ablation), for the baseline claim at a matched step size. Statements true
    by construction are not among them (:func:`construction_notes`)."""
    return with_holm(_wired(store, series, matched)[0])


def construction_notes(store: RunStore, series: str | None = None) -> list[Claim]:
    """The original's statements that are true by construction ("averaging more seeds gives
    a smoother curve": the mean of n seeds varies as 1/√n of one seed's), with what the
    runs measure, as notes: no verdict, no p-value, not counted."""
    return _wired(store, series, None)[1]


def _wired(store: RunStore, series: str | None,
           matched: Mapping[str, tuple[str, str]] | None) -> tuple[list[Claim], list[Claim]]:
    out: list[Claim] = []
    notes: list[Claim] = []
    for title, algo, env, tables, figures in SECTIONS:
        w = _Wiring(store, series, title, algo, env, tables, figures)
        if algo == "dqn":
            _dqn_claims(w)
        else:
            pair = (matched or {}).get(env)
            ok = pair is not None and all(r in store.runs.index for r in pair)
            _reinforce_claims(w, pair if ok else None)
        out += w.out
        notes += w.notes
    return out, notes
