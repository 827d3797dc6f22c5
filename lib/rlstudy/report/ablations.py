"""What each defect of the original's code (and each choice its text leaves open) costs,
from the runs under params/ablations/ beside the runs they change.

An :class:`Ablation` names, per env, the run with our (correct) default first and the
variants after it, by run id. The analysis gives every defect's effect on regret for one
forest plot, and per ablation a table of at most 7 columns (regret with its 95% interval,
the effect against the run it changes with Welch's interval, P(lower) and p, the final
and greedy-evaluation returns), a figure (95% interval bands) and a sentence per env,
generated from the numbers, saying whether the defect changes the original's conclusion.
Verdicts follow the report's one rule (:mod:`rlstudy.report.plan`: Welch's test, or a
permutation test where a seed never learns, TOST at ±10% for a negligible change, Holm over
every comparison; spreads by Brown–Forsythe; "solved" as the claims decide it). No torch here.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import pandas as pd

from rlstudy.report import plan
from rlstudy.report.ablation_plan import (
    ABLATIONS,
    Ablation,
    Group,
    Variant,
    ablation_runs,
    reference,
)
from rlstudy.report.figures import MAX_BANDS, SMOOTH, VERDICT_COLORS
from rlstudy.report.numbering import REPORT, Numbering
from rlstudy.report.original import SEED_SOLVED, seed_episodes
from rlstudy.report.plan import Outcome, Result
from rlstudy.report.solved import greedy_means
from rlstudy.report.store import RunStore, never_learned
from rlstudy.report.tables import return_range
from rlstudy.report.text import (
    fmt_count,
    fmt_p,
    fmt_pct,
    fmt_prob,
    fmt_regret,
    fmt_return,
    interval_text,
)
from rlstudy.stats import (
    Interval,
    final_returns,
    is_number,
    probability_of_improvement,
    t_interval,
)

__all__ = ["FINAL_WINDOW", "Variant", "Group", "Ablation", "ABLATIONS", "ablation_runs",
           "reference", "ablation_effects", "ablation_table", "ablation_figure", "effects_forest",
           "Effect", "comparisons", "DIRECTIONS", "CHANGED", "direction", "RunNumbers",
           "run_numbers", "run_solved", "Spreads", "spreads", "Gap", "gap", "ablation_sentences"]


FINAL_WINDOW = 100  # episodes of "final performance"


def _have(store: RunStore, run: str) -> bool:
    """Whether ``store`` holds a finished run ``run``."""
    return run in store.returns


@dataclass(frozen=True)
class RunNumbers:
    """One ablation run's numbers: its seeds, per-seed regret and regret per episode (t
    intervals of the mean), the mean of its last :data:`FINAL_WINDOW` returns, and its
    greedy-evaluation mean with its t interval (None without an evaluation)."""

    seeds: int
    regret: Interval
    per_episode: Interval
    final: float
    greedy: Interval | None


def run_numbers(store: RunStore, run: str) -> RunNumbers:
    """The :class:`RunNumbers` of a finished run. Computed once per store and run."""
    def derive(s: RunStore) -> RunNumbers:
        m, r, g = s.matrix(run), s.seed_regrets(run), greedy_means(s, run)
        return RunNumbers(int(r.size), t_interval(r), t_interval(r / m.shape[1]),
                          float(final_returns(m, FINAL_WINDOW).mean()),
                          t_interval(g) if g is not None else None)

    return store.derived(f"ablation_run:{run}", derive)


def run_solved(store: RunStore, run: str) -> Outcome:
    """Is a finished run solved? The claims' rule (:func:`~rlstudy.report.plan.above`) on
    its per-seed means of the last :data:`FINAL_WINDOW` returns against the original's bar
    for its env (a mixture's test where a seed never learns). Computed once per store and
    run."""
    def derive(s: RunStore) -> Outcome:
        env = str(s.config(run)["env"])
        return plan.above(final_returns(s.matrix(run), FINAL_WINDOW).mean(axis=1),
                          SEED_SOLVED[env], bool(never_learned(s, run).any()),
                          return_range(env)).outcome

    return store.derived(f"ablation_solved:{run}", derive)


@dataclass(frozen=True)
class Effect:
    """A variant's regret (a) against the run it changes (b), over their common episodes:
    the analysis plan's :func:`~rlstudy.report.plan.lower` (confirmed: the variant's regret
    is lower) and the chance that a random seed of the variant does better."""

    result: Result
    poi: float

    @property
    def diff(self) -> Interval:
        """a − b with Welch's 95% interval."""
        return Interval(self.result.estimate, self.result.low, self.result.high)

    @property
    def mean_b(self) -> float:
        return float(self.result.numbers["mean b"])

    @property
    def p_value(self) -> float:
        return self.result.p


def _compare(store: RunStore, v: Variant, ref: Variant) -> Effect:
    """v's regret against ref's, over their common episodes; a side with a seed that never
    learns makes the comparison a mixture's (a permutation test)."""
    e = min(store.matrix(v.run).shape[1], store.matrix(ref.run).shape[1])
    a, b = store.seed_regrets(v.run, e), store.seed_regrets(ref.run, e)
    mixture = bool(never_learned(store, v.run).any() or never_learned(store, ref.run).any())
    return Effect(plan.lower(a, b, mixture), probability_of_improvement(a, b))


def _pairs(ablation: Ablation, g: Group) -> list[tuple[Variant, Variant]]:
    """(variant, the run it is compared with) of one group: each variant against its
    reference, and for the "type" question type 1 against type 2 with each head."""
    out = [(v, ref) for v in g.variants if (ref := reference(g, v)) is not None]
    if ablation.question == "type":
        t1, t2, b1, b2 = g.variants
        out += [(t1, t2), (b1, b2)]
    return out


def comparisons(store: RunStore) -> Mapping[tuple[str, str], Effect]:
    """(variant's run, the run it is compared with) -> :class:`Effect`, for every pair an
    ablation's table, figure or sentence compares whose runs are finished. Computed once
    per store."""
    def derive(store: RunStore) -> dict[tuple[str, str], Effect]:
        out: dict[tuple[str, str], Effect] = {}
        for ab in ABLATIONS:
            for g in ab.groups:
                for v, ref in _pairs(ab, g):
                    if (v.run, ref.run) not in out and _have(store, v.run) and \
                            _have(store, ref.run):
                        out[(v.run, ref.run)] = _compare(store, v, ref)
        return out

    return store.derived("ablation_comparisons", derive)


#: An outcome of "the variant has lower regret" in the ablations' words.
DIRECTIONS: dict[str, str] = {"confirmed": "better", "refuted": "worse",
                              "equivalent": "negligible", "inconclusive": "inconclusive"}
#: The directions that say a change moves regret (negligible: it does not, decidedly).
CHANGED = ("better", "worse")


def direction(c: Effect | Outcome) -> str:
    """'better' / 'worse' (a decided difference, lower regret better), 'negligible' (within
    ±10%, by TOST) or 'inconclusive'."""
    return DIRECTIONS[c if isinstance(c, str) else c.result.outcome]


def ablation_effects(store: RunStore) -> pd.DataFrame:
    """Every compared variant of every ablation whose runs are finished: the ablation, env,
    whether it is one change (not the replica's all at once), the defect it switches on (or
    None), the variant's label and run, the run it changes, a plot label, the effect on regret
    (variant − the run it changes, Welch's 95% interval) as a fraction of that run's mean
    regret, the direction (better / worse / negligible / inconclusive), the p-value that
    decides it, and the direction
    after Holm's adjustment over every comparison with a p-value (``holm_direction``); a pair
    of runs two ablations share appears once. Computed once per store; a copy."""
    return store.derived("ablation_effects", _ablation_effects).copy()


def _ablation_effects(store: RunStore) -> pd.DataFrame:
    rows, seen, results = [], set(), []
    for ab in ABLATIONS:
        for g in ab.groups:
            for v in g.variants:
                ref = reference(g, v)
                if (ref is None or (v.run, ref.run) in seen
                        or not (_have(store, v.run) and _have(store, ref.run))):
                    continue
                seen.add((v.run, ref.run))
                c = comparisons(store)[(v.run, ref.run)]
                results.append(c.result)
                scale = abs(c.mean_b) or 1.0
                rows.append({"ablation": ab.title, "env": g.env, "single": v.single,
                             "defect": v.defect, "variant": v.label, "run": v.run,
                             "reference": ref.run,
                             "label": f"{g.title}: {v.label} (vs {ref.label})",
                             "effect": Interval(c.diff.estimate / scale, c.diff.low / scale,
                                                c.diff.high / scale),
                             "direction": direction(c), "p": c.p_value})
    out = pd.DataFrame(rows, columns=["ablation", "env", "single", "defect", "variant", "run",
                                      "reference", "label", "effect", "direction", "p"])
    _, heads = plan.adjust(results)
    out["holm_direction"] = [direction(h) for h in heads]
    return out


def effects_forest(store: RunStore, number: int) -> tuple[Any, str]:
    """Figure ``number``: every defect's effect on regret with its 95% interval."""
    import matplotlib.pyplot as plt

    from rlstudy.plots import plot_forest

    eff = ablation_effects(store)
    if eff.empty:
        return None, f"Figure {number}: no ablation has finished runs yet."
    colors = {"better": VERDICT_COLORS["confirmed"], "worse": VERDICT_COLORS["refuted"],
              "negligible": VERDICT_COLORS["equivalent"],
              "inconclusive": VERDICT_COLORS["inconclusive"]}
    clip = 2.0
    n = len(eff)
    tested = int(eff["p"].map(is_number).sum())  # a comparison with a p-value
    decided = int((eff["direction"] != "inconclusive").sum())  # negligible is decided too
    kept = int((eff["holm_direction"] != "inconclusive").sum())
    fig, ax = plt.subplots(figsize=(7.5, 0.14 * n + 0.9))
    plot_forest(list(eff["label"]), [e.estimate for e in eff["effect"]],
                [e.low for e in eff["effect"]], [e.high for e in eff["effect"]],
                [colors[d] for d in eff["direction"]], ax=ax, limits=(-1.0, clip), fontsize=7,
                xlabel="change in regret ÷ the unchanged run's mean regret")
    fig.tight_layout()
    return fig, (f"Figure {number}: what each defect or open choice does to regret (and the "
                 f"replica's all defects at once): the change against the run it alters (dot) "
                 f"with Welch's 95% interval (bar), as a fraction of that run's mean regret, "
                 f"cut at −1 and +{clip:g} (a triangle marks a cut bar); red: decided worse, "
                 f"green: decided better, blue: negligible (within ±10%), grey: inconclusive, "
                 f"each at the 5% level before adjustment. {fmt_count(tested, 'comparison')} "
                 f"with a p-value, {decided} decided so (about {round(plan.ALPHA * tested)} could "
                 f"look decided by chance alone); {kept} stay decided after Holm's adjustment "
                 f"over the {tested}.")


def _shown_before(ablation: Ablation) -> dict[tuple[str, str], str]:
    """(run id, the run it is compared with) -> key of the earlier ablation (in
    :data:`ABLATIONS`' order) whose table shows that comparison."""
    shown: dict[tuple[str, str], str] = {}
    for ab in ABLATIONS:
        if ab.key == ablation.key:
            break
        for g in ab.groups:
            for v in g.variants:
                ref = reference(g, v)
                if ref is not None:
                    shown.setdefault((v.run, ref.run), ab.key)
    return shown


def ablation_table(store: RunStore, ablation: Ablation, refs: Numbering = REPORT
                   ) -> pd.DataFrame:
    """One row per (env, variant), 7 columns: env, variant (and seeds), regret mean ± std
    with its 95% interval, the effect against the run it is compared with (Welch's
    interval), P(lower) and p, and the last-100 training and greedy-evaluation returns. A
    variant an earlier ablation's table already compares is not repeated: its row names
    that table (``refs``: the report's numbering)."""
    rows = []
    before = _shown_before(ablation)
    for g in ablation.groups:
        for v in g.variants:
            ref = reference(g, v)
            if ref is not None and (v.run, ref.run) in before:
                shown = before[(v.run, ref.run)]
                rows.append({"Environment": g.title, "Variant": v.label,
                             "Regret [95% CI]": f"as in {refs.ref('ablation:' + shown)}"})
                continue
            if not _have(store, v.run):
                rows.append({"Environment": g.title, "Variant": v.label,
                             "Regret [95% CI]": "not run yet"})
                continue
            n = run_numbers(store, v.run)
            row = {"Environment": g.title, "Variant": f"{v.label}\n{n.seeds} seeds",
                   "Regret [95% CI]": interval_text(n.regret, fmt_regret)}
            if ref is None:
                row["Effect [95% CI]"] = "reference"
            elif not _have(store, ref.run):
                row["Effect [95% CI]"] = "its reference is not run yet"
            else:
                c = comparisons(store)[(v.run, ref.run)]
                row["Effect [95% CI]"] = (f"{interval_text(c.diff, fmt_regret)}\n"
                                          f"vs {ref.label}: {direction(c)}")
                row["Chance a seed does better / p"] = f"{fmt_prob(c.poi)} / {fmt_p(c.p_value)}"
            row["Return: last 100 / greedy"] = (
                f"{fmt_return(n.final)} / {fmt_return(n.greedy.estimate) if n.greedy else '–'}")
            rows.append(row)
    columns = ["Environment", "Variant", "Regret [95% CI]", "Effect [95% CI]",
               "Chance a seed does better / p",
               "Return: last 100 / greedy"]
    return pd.DataFrame(rows, columns=columns).fillna("–")


def ablation_figure(store: RunStore, ablation: Ablation, number: int) -> tuple[Any, str]:
    """Figure ``number``: one panel per env, every variant's mean return with its 95% band
    (a moving average), or None when no run is finished; and its caption."""
    import matplotlib.pyplot as plt

    from rlstudy.plots import plot_learning_curves

    groups = [g for g in ablation.groups if any(_have(store, v.run) for v in g.variants)]
    caption = (f"Figure {number}: {ablation.title}: mean return over seeds with 95% interval "
               f"bands (lines and bands as said in section 10's introduction).")
    if not groups:
        return None, caption + " No run is finished yet."
    fig, axes = plt.subplots(1, len(groups), figsize=(7.5, 2.6), squeeze=False)
    legend: dict[str, Any] = {}  # one legend for the panels: a variant has one colour in all
    for ax, g in zip(axes[0], groups):
        curves = {v.label: store.matrix(v.run) for v in g.variants if _have(store, v.run)}
        labels = list(curves)
        banded = labels if len(labels) <= MAX_BANDS else [labels[0], labels[-1]]
        plot_learning_curves(curves, ax=ax, title=g.title, smooth=SMOOTH,
                             optimal=SEED_SOLVED[g.env], band="ci", limits=return_range(g.env),
                             banded=banded)
        for handle, label in zip(*ax.get_legend_handles_labels()):
            legend.setdefault(label, handle)
        if ax.get_legend() is not None:
            ax.get_legend().remove()
    fig.tight_layout()
    fig.legend(list(legend.values()), list(legend), loc="upper center", ncol=3,
               bbox_to_anchor=(0.5, 0.0), frameon=False, fontsize=7)
    return fig, caption


def ablation_sentences(store: RunStore, ablation: Ablation) -> list[str]:
    """Per env, one sentence generated from the numbers: does the defect change the
    original's conclusion at stake?"""
    out = []
    for g in ablation.groups:
        lost = [v.run for v in g.variants if not _have(store, v.run)]
        if lost:
            out.append(f"{g.title}: cannot be decided yet, {fmt_count(len(lost), 'run')} not "
                       "finished.")
            continue
        out.append(f"{g.title}: " + _SENTENCE[ablation.question](store, g))
    return out


def _type_sentence(store: RunStore, g: Group) -> str:
    """Does 'type 1 has lower regret than type 2' come out the same with each head?"""
    t1, t2, b1, b2 = g.variants
    ours, seeds = (comparisons(store)[(v.run, r.run)] for v, r in ((t1, t2), (b1, b2)))
    word = {"better": "type 1 lower", "worse": "type 2 lower",
            "negligible": "no difference beyond ±10%", "inconclusive": "inconclusive"}
    a, b = direction(ours), direction(seeds)
    if a == b:
        effect = "the defect does not change the answer"
    elif "inconclusive" in (a, b):
        effect = (f"only the {'per-state' if b == 'inconclusive' else 'batch-wide'} head "
                  f"decides it, so the defect may change the answer (more seeds would tell)")
    else:
        effect = "the defect reverses the answer"
    return (f"type 1 − type 2 is {interval_text(seeds.diff, fmt_regret)} with the batch-wide "
            f"head ({word[b]}) and {interval_text(ours.diff, fmt_regret)} per "
            f"state ({word[a]}): {effect}.")


def _solved_sentence(store: RunStore, g: Group) -> str:
    """Is the env still solved (the original's bar) with the defect?"""
    ref, var = g.variants[0], g.variants[1]
    word = {"confirmed": "solved", "refuted": "not solved", "equivalent": "inconclusive",
            "inconclusive": "inconclusive"}
    a, b = (word[run_solved(store, v.run)] for v in (var, ref))
    c = comparisons(store)[(var.run, ref.run)]
    return (f"regret {fmt_pct(c.diff.estimate / (abs(c.mean_b) or 1))} with the defect "
            f"({direction(c)}); {a} with it, {b} without: the defect "
            f"{'does not change' if a == b else 'changes'} whether the environment counts as "
            f"solved.")


def _group_key(kind: str, g: Group) -> str:
    """The cache key of a group's fact: its kind and the whole group (runs, labels, the
    published row), so that two groups differing in anything never share a fact."""
    return f"ablation_{kind}:{g!r}"


@dataclass(frozen=True)
class Spreads:
    """A "variance" group's spreads of per-seed regret (trained critic, frozen critic, no
    baseline): the analysis plan's :func:`~rlstudy.report.plan.spread` (Brown–Forsythe,
    claim: lower) of each critic against no baseline."""

    trained: Result
    frozen: Result


def spreads(store: RunStore, g: Group) -> Spreads:
    """The :class:`Spreads` of a "variance" group whose runs are finished. Computed once per
    store and group."""
    trained, frozen, none = g.variants
    return store.derived(_group_key("spreads", g), lambda s: Spreads(*(
        plan.spread(s.seed_regrets(v.run), s.seed_regrets(none.run), "lower")
        for v in (trained, frozen))))


def _variance_sentence(store: RunStore, g: Group) -> str:
    """Does the baseline lower the spread across seeds with each critic?"""
    parts, states = [], []
    f = spreads(store, g)
    for r, name in ((f.trained, "trained"), (f.frozen, "frozen")):
        st = {"confirmed": "lower", "refuted": "higher"}.get(r.outcome, "inconclusive")
        states.append(st)
        parts.append(f"{name} critic / none {r.estimate:.2f} (p {fmt_p(r.p)}: {st})")
    said = ("answers as the trained one does" if states[0] == states[1]
            else "answers otherwise than the trained one")
    return ("spread of the per-seed regret (mean absolute deviation from the median, "
            "Brown–Forsythe), " + "; ".join(parts) + ": asked whether a baseline lowers the "
            f"spread, the original's frozen critic {said}.")


@dataclass(frozen=True)
class Gap:
    """A "gap" group against the original's table row: the published regret per episode
    (the row's regret over the original's episodes), the variants (by label) whose t
    interval of regret per episode holds it, and the closest variant by its mean with that
    interval."""

    published: float
    inside: tuple[str, ...]
    closest: str
    closest_ci: Interval


def gap(store: RunStore, g: Group) -> Gap | None:
    """The :class:`Gap` of a "gap" group whose runs are finished; None without a published
    row to compare with. Computed once per store and group."""
    def derive(s: RunStore) -> Gap | None:
        row = g.published_row
        if row is None or not _have(s, row) or not is_number(s.runs.loc[row, "published_regret"]):
            return None
        pub = float(s.runs.loc[row, "published_regret"]) / seed_episodes(
            int(s.runs.loc[row, "table"]), int(s.runs.loc[row, "row"]))
        per_ep = {v.label: run_numbers(s, v.run).per_episode for v in g.variants}
        closest = min(per_ep, key=lambda k: abs(per_ep[k].estimate - pub))
        return Gap(pub, tuple(k for k, ci in per_ep.items() if ci.low <= pub <= ci.high),
                   closest, per_ep[closest])

    return store.derived(_group_key("gap", g), derive)


def _gap_sentence(store: RunStore, g: Group) -> str:
    """Does any variant reach the published regret (per episode)?"""
    f = gap(store, g)
    if f is None:
        return "no published row to compare with."
    if f.inside:
        return (f"the published {fmt_return(f.published)} per episode lies inside the interval "
                f"of {', '.join(f.inside)}.")
    return (f"no variant's interval holds the published {fmt_return(f.published)} per "
            f"episode; the closest is {f.closest} ({interval_text(f.closest_ci, fmt_return)}).")


_SENTENCE = {"type": _type_sentence, "solved": _solved_sentence, "variance": _variance_sentence,
             "gap": _gap_sentence}
