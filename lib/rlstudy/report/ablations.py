"""What each defect of the original's code (and each choice its text leaves open) costs,
from the runs under params/ablations/ beside the runs they change.

An :class:`Ablation` names, per env, the run with our (correct) default first and the
variants after it, by run id. The analysis gives every defect's effect on regret for one
forest plot, and per ablation a table of at most 7 columns (regret with its 95% interval,
the effect against the run it changes with Welch's interval, P(lower) and p, the final
and greedy-evaluation returns), a figure (95% interval bands) and a sentence per env,
generated from the numbers, saying whether the defect changes the original's conclusion.
Verdicts follow the report's one rule (:mod:`rlstudy.report.verdicts`). No torch here.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from rlstudy.metrics import evaluation_means
from rlstudy.report.figures import SMOOTH, VERDICT_COLORS
from rlstudy.report.original import SEED_SOLVED, seed_episodes
from rlstudy.report.store import RunStore
from rlstudy.report.tables import REPLICA, return_range
from rlstudy.report.text import (
    fmt_count,
    fmt_p,
    fmt_pct,
    fmt_prob,
    fmt_regret,
    fmt_return,
    interval_text,
)
from rlstudy.report.verdicts import Comparison, Verdict, at_least, compare_means
from rlstudy.stats import (
    Interval,
    final_returns,
    holm,
    is_number,
    t_interval,
    variance_ratio_interval,
)

__all__ = ["FINAL_WINDOW", "Variant", "Group", "Ablation", "ABLATIONS", "ablation_runs",
           "reference", "ablation_effects", "ablation_table", "ablation_figure", "effects_forest",
           "direction", "ablation_sentences"]


FINAL_WINDOW = 100  # episodes of "final performance"


@dataclass(frozen=True)
class Variant:
    """One run of an ablation: its label, its run id and what it is compared with."""

    label: str
    run: str  # run id, e.g. "dqn/cartpole/type1-softmax-t1-lr1e-4"
    against: str | None = ""  # label of the run it is compared with; "": the group's
    defect: int | None = None  # the original's defect it switches on alone (None: not one)

    @property
    def single(self) -> bool:
        """One change against its reference; False for the replica's run (all at once)."""
        return not self.run.startswith(f"{REPLICA}/")


@dataclass(frozen=True)
class Group:
    """One comparison (one env's, or one table row's): ``variants[0]`` is our default, the
    rest change it."""

    env: str
    variants: tuple[Variant, ...]
    published_row: str | None = None  # run id of the original's table row this config is
    name: str | None = None  # what the report calls it (default: the env)

    @property
    def title(self) -> str:
        """Its name in the report: the env, or (several groups per env) 'CartPole-v1, T1.3'."""
        return self.name or self.env


@dataclass(frozen=True)
class Ablation:
    """One defect (or open choice) of the original's code, compared on one or more groups."""

    key: str  # folder under params/ablations/
    title: str
    what: str  # what the seed did, and what we compare
    question: str  # the original's conclusion at stake: "type", "variance", "solved" or "gap"
    groups: tuple[Group, ...]


def _g(env: str, *variants: tuple[str, str] | Variant, published_row: str | None = None,
       name: str | None = None) -> Group:
    return Group(env, tuple(v if isinstance(v, Variant) else Variant(*v) for v in variants),
                 published_row, name)


def _one_at_a_time(env: str, row: str, name: str | None, singles: Iterable[Variant]) -> Group:
    """Table row ``row`` (run id) corrected, with each of ``singles`` (one defect switched on)
    and the replica's run of it (every defect at once) beside it."""
    return Group(env, (Variant("corrected", row), *singles,
                       Variant("all defects (the replica)", f"{REPLICA}/{row}", "")), row, name)


_A = "ablations"
_DQN_CP, _DQN_AC = "dqn/cartpole", "dqn/acrobot"


_RF_CP = "reinforce/cartpole/fig5-baseline-h32-lr1e-2-clr5e-3"


_RF_AC = "reinforce/acrobot/fig6-baseline-h32-lr1e-2-clr1e-2"


_ROW_CP = "reinforce/cartpole/baseline-h32-lr1e-2-clr5e-3"  # Table 6 row 5: seeds 0-4 of _RF_CP


_ROW_AC = "reinforce/acrobot/baseline-h32-lr1e-2-clr1e-2"  # Table 8 row 4: seeds 0-4 of _RF_AC


# The rows the replica misses, and the single-defect runs made on them: (defect, label, file).
_DQN_CP_ROW3 = f"{_DQN_CP}/type1-egreedy-e0.01-lr1e-3"  # Table 1 row 3
_DQN_CP_ROW = f"{_DQN_CP}/type1-egreedy-e0.1-lr1e-3"  # Table 1 row 4
_DQN_AC_ROW = f"{_DQN_AC}/type1-egreedy-e0.1-lr1e-3"  # Table 3 row 3
_RF_AC_ROW = "reinforce/acrobot/baseline-h24-lr1e-3-clr1e-2"  # Table 8 row 1
_DQN_SINGLE = ((1, "batch-wide aggregation", "batch"),
               (2, "target sync by episode", "seed-episodes"),
               (3, "time limit as termination", "time-limit"),
               (5, "same start state every episode", "same-start"))
_RF_SINGLE = ((3, "time limit as termination", "time-limit"),
              (4, "critic never trained", "frozen-critic"),
              (4, "raw baseline on standardised returns", "raw-baseline"),
              (5, "same start state every episode", "same-start"))


ABLATIONS: tuple[Ablation, ...] = (
    Ablation("aggregation-scope", "The dueling head's aggregation: per state or over the batch",
             "The original's head subtracts the mean (type 1) or max (type 2) of the advantages "
             "over the whole batch, so a state's Q-values depend on the other states sampled "
             "with it (defect 1). Ours reduces over the actions of each state. Configurations: "
             "Tables 1–2 row 1 on CartPole-v1 (softmax τ = 1, lr 1e-4; Figure 2), Tables 3–4 row 3 "
             "on Acrobot-v1 (ε-greedy ε = 0.1, lr 1e-3).", "type", (
                 _g("CartPole-v1", ("type 1, per state", f"{_DQN_CP}/type1-softmax-t1-lr1e-4"),
                    Variant("type 2, per state", f"{_DQN_CP}/type2-softmax-t1-lr1e-4", None),
                    Variant("type 1, batch-wide", f"{_A}/aggregation-scope/cartpole-type1-batch",
                            "", 1),
                    Variant("type 2, batch-wide", f"{_A}/aggregation-scope/cartpole-type2-batch",
                            "type 2, per state", 1)),
                 _g("Acrobot-v1", ("type 1, per state", f"{_DQN_AC}/type1-egreedy-e0.1-lr1e-3"),
                    Variant("type 2, per state", f"{_DQN_AC}/type2-egreedy-e0.1-lr1e-3", None),
                    Variant("type 1, batch-wide", f"{_A}/aggregation-scope/acrobot-type1-batch",
                            "", 1),
                    Variant("type 2, batch-wide", f"{_A}/aggregation-scope/acrobot-type2-batch",
                            "type 2, per state", 1)))),
    Ablation("target-sync",
             "Target network sync: every 20 steps or the original's every 20th episode",
             "The original's text copies the target every 20 steps; its listing copies it at every "
             "update of every 20th episode (defect 2). Type 1 runs with each, in Table 1 row 1's "
             "configuration on CartPole-v1 and Table 3 row 3's on Acrobot-v1.", "solved", (
                 _g("CartPole-v1",
                    ("every 20 gradient steps", f"{_DQN_CP}/type1-softmax-t1-lr1e-4"),
                    Variant("every update of every 20th episode",
                            f"{_A}/target-sync/cartpole-type1-seed-episodes", "", 2)),
                 _g("Acrobot-v1",
                    ("every 20 gradient steps", f"{_DQN_AC}/type1-egreedy-e0.1-lr1e-3"),
                    Variant("every update of every 20th episode",
                            f"{_A}/target-sync/acrobot-type1-seed-episodes", "", 2)))),
    Ablation("critic",
             "The REINFORCE baseline: a trained critic, the original's frozen one, or none",
             "The original's critic loss is computed on a new tensor made from the critic's "
             "outputs, so no gradient reaches the critic: it is used as a baseline but never "
             "trained (the first half of defect 4). We compare a trained critic, a frozen "
             "(randomly initialised) one and no baseline at the same policy step size.",
             "variance", (
                 _g("CartPole-v1", ("trained critic", _RF_CP),
                    Variant("frozen critic (half of defect 4)", f"{_A}/critic/cartpole-frozen",
                            "", 4),
                    ("no baseline", f"{_A}/critic/cartpole-none"), published_row=_ROW_CP),
                 _g("Acrobot-v1", ("trained critic", _RF_AC),
                    Variant("frozen critic (half of defect 4)", f"{_A}/critic/acrobot-frozen",
                            "", 4),
                    ("no baseline", f"{_A}/critic/acrobot-none"), published_row=_ROW_AC))),
    Ablation("reset-seed",
             "Seeding the environment once, or resetting it with the same seed every episode",
             "The original resets the environment with the same seed at every episode, so every "
             "episode starts from the same state (defect 5). REINFORCE with baseline, Figures "
             "5–6's configurations.", "gap", (
                 _g("CartPole-v1", ("seeded once", _RF_CP),
                    Variant("same seed every episode", f"{_A}/reset-seed/cartpole-baseline", "", 5),
                    published_row=_ROW_CP),
                 _g("Acrobot-v1", ("seeded once", _RF_AC),
                    Variant("same seed every episode", f"{_A}/reset-seed/acrobot-baseline", "", 5),
                    published_row=_ROW_AC))),
    Ablation("dqn-defects", "One defect at a time on the Dueling DQN rows the replica misses",
             "Table 1 rows 3 and 4 (CartPole-v1, ε-greedy from ε = 0.01 and 0.1) and Table 3 row 3 "
             "(Acrobot-v1, ε-greedy from ε = 0.1), run by the replica, miss the published regret. "
             "Each variant switches on one defect of the original's code alone; the replica (all "
             "of them at once) stands beside them.",
             "gap", (
                 _one_at_a_time("CartPole-v1", _DQN_CP_ROW3, "CartPole-v1, T1.3", (
                     Variant(label, f"{_A}/dqn-defects/cartpole-type1-egreedy-e0.01-{file}", "", d)
                     for d, label, file in _DQN_SINGLE)),
                 _one_at_a_time("CartPole-v1", _DQN_CP_ROW, "CartPole-v1, T1.4", (
                     Variant(label, f"{_A}/dqn-defects/cartpole-type1-egreedy-{file}", "", d)
                     for d, label, file in _DQN_SINGLE)),
                 _one_at_a_time("Acrobot-v1", _DQN_AC_ROW, "Acrobot-v1, T3.3", (
                     Variant("batch-wide aggregation",
                             f"{_A}/aggregation-scope/acrobot-type1-batch", "", 1),
                     Variant("target sync by episode",
                             f"{_A}/target-sync/acrobot-type1-seed-episodes", "", 2),
                     *(Variant(label, f"{_A}/dqn-defects/acrobot-type1-egreedy-{file}", "", d)
                       for d, label, file in _DQN_SINGLE if d in (3, 5)))))),
    Ablation("reinforce-defects", "One defect at a time on the REINFORCE row the replica misses",
             "Table 8 row 1 (Acrobot-v1, with baseline, 1,000 episodes) run by the replica misses "
             "the published regret. Each variant switches on one defect of the original's code "
             "alone (defect 4 in its two halves); the replica stands beside them.", "gap", (
                 _one_at_a_time("Acrobot-v1", _RF_AC_ROW, None, (
                     Variant(label, f"{_A}/reinforce-defects/acrobot-baseline-h24-{file}", "", d)
                     for d, label, file in _RF_SINGLE)),)),
    Ablation("reinforce-choices",
             "What the original left open: the critic's target and normalisation",
             "The original's text does not fix whether G − V is standardised per episode nor what "
             "the critic regresses on. Our default: TD(0) critic (as its text says), "
             "standardised G − V. REINFORCE with baseline, Figures 5–6's configurations.", "gap", (
                 _g("CartPole-v1", ("TD(0) critic, standardised", _RF_CP),
                    ("TD(0) critic, raw", f"{_A}/reinforce-choices/cartpole-td0-raw"),
                    ("Monte-Carlo critic, standardised",
                     f"{_A}/reinforce-choices/cartpole-mc-normalized"),
                    ("Monte-Carlo critic, raw", f"{_A}/reinforce-choices/cartpole-mc-raw"),
                    published_row=_ROW_CP),
                 _g("Acrobot-v1", ("TD(0) critic, standardised", _RF_AC),
                    ("TD(0) critic, raw", f"{_A}/reinforce-choices/acrobot-td0-raw"),
                    ("Monte-Carlo critic, standardised",
                     f"{_A}/reinforce-choices/acrobot-mc-normalized"),
                    ("Monte-Carlo critic, raw", f"{_A}/reinforce-choices/acrobot-mc-raw"),
                    published_row=_ROW_AC))),
)


def ablation_runs() -> set[str]:
    """Every run id an ablation reads (its variants and the original's rows it quotes)."""
    runs = {v.run for a in ABLATIONS for g in a.groups for v in g.variants}
    return runs | {g.published_row for a in ABLATIONS for g in a.groups if g.published_row}


def _have(store: RunStore, run: str) -> bool:
    """Whether ``store`` holds a finished run ``run``."""
    return run in store.returns


def _final(store: RunStore, run: str) -> np.ndarray:
    """[S, W]: each seed's last FINAL_WINDOW returns."""
    return final_returns(store.matrix(run), FINAL_WINDOW)


def _eval(store: RunStore, run: str) -> Interval | None:
    """Mean greedy-evaluation return over seeds with its t interval, None without it."""
    ev = store.evaluation.get(run)
    if ev is None or ev.empty:
        return None
    return t_interval(evaluation_means(ev).to_numpy())


def reference(g: Group, v: Variant) -> Variant | None:
    """The variant ``v`` is compared with (None for the default and other references)."""
    if v is g.variants[0] or v.against is None:
        return None
    label = v.against or g.variants[0].label
    return next(r for r in g.variants if r.label == label)


def _compare(store: RunStore, v: Variant, ref: Variant) -> Comparison:
    """v's regret against ref's, over their common episodes."""
    e = min(store.matrix(v.run).shape[1], store.matrix(ref.run).shape[1])
    return compare_means(store.seed_regrets(v.run, e), store.seed_regrets(ref.run, e))


def direction(c: Comparison) -> str:
    """'better' / 'worse' (a decided difference, lower regret better) or 'inconclusive'."""
    return {"confirmed": "better", "refuted": "worse", "inconclusive": "inconclusive"}[c.verdict]


def ablation_effects(store: RunStore) -> pd.DataFrame:
    """Every compared variant of every ablation whose runs are finished: the ablation, env,
    whether it is one change (not the replica's all at once), the defect it switches on (or
    None), the variant's label and run, the run it changes, a plot label, the effect on regret
    (variant − the run it changes, Welch's 95% interval) as a fraction of that run's mean
    regret, the direction (better / worse / inconclusive), the p-value, and the direction
    after Holm's adjustment over every comparison with a p-value (``holm_direction``); a pair
    of runs two ablations share appears once."""
    rows, seen = [], set()
    for ab in ABLATIONS:
        for g in ab.groups:
            for v in g.variants:
                ref = reference(g, v)
                if (ref is None or (v.run, ref.run) in seen
                        or not (_have(store, v.run) and _have(store, ref.run))):
                    continue
                seen.add((v.run, ref.run))
                c = _compare(store, v, ref)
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
    adjusted = holm(list(out["p"]))
    out["holm_direction"] = [d if q < 0.05 else "inconclusive"
                             for d, q in zip(out["direction"], adjusted)]
    return out


def effects_forest(store: RunStore, number: int) -> tuple[Any, str]:
    """Figure ``number``: every defect's effect on regret with its 95% interval."""
    import matplotlib.pyplot as plt

    from rlstudy.plots import plot_forest

    eff = ablation_effects(store)
    if eff.empty:
        return None, f"Figure {number}: no ablation has finished runs yet."
    colors = {"better": VERDICT_COLORS["confirmed"], "worse": VERDICT_COLORS["refuted"],
              "inconclusive": VERDICT_COLORS["inconclusive"]}
    clip = 2.0
    n = len(eff)
    tested = int(eff["p"].map(is_number).sum())  # a comparison with a p-value
    decided = int((eff["direction"] != "inconclusive").sum())
    kept = int((eff["holm_direction"] != "inconclusive").sum())
    fig, ax = plt.subplots(figsize=(7.5, 0.2 * n + 1.0))
    plot_forest(list(eff["label"]), [e.estimate for e in eff["effect"]],
                [e.low for e in eff["effect"]], [e.high for e in eff["effect"]],
                [colors[d] for d in eff["direction"]], ax=ax, limits=(-1.0, clip), fontsize=7,
                xlabel="change in regret ÷ the unchanged run's mean regret")
    fig.tight_layout()
    return fig, (f"Figure {number}: what each defect or open choice does to regret (and the "
                 f"replica's all defects at once): the change against the run it alters (dot) "
                 f"with Welch's 95% interval (bar), as a fraction of that run's mean regret, "
                 f"cut at −1 and +{clip:g} (a triangle marks a cut bar); red: decided worse, "
                 f"green: decided better, grey: inconclusive. {fmt_count(tested, 'comparison')} "
                 f"with a p-value, {decided} decided, each at the 5% level and not adjusted "
                 f"for the others (about {round(0.05 * tested)} could look decided by chance "
                 f"alone); {kept} stay decided after Holm's adjustment over the {tested}.")


def ablation_table(store: RunStore, ablation: Ablation) -> pd.DataFrame:
    """One row per (env, variant), 7 columns: env, variant (and seeds), regret mean ± std
    with its 95% interval, the effect against the run it is compared with (Welch's
    interval), P(lower) and p, and the last-100 training and greedy-evaluation returns."""
    rows = []
    for g in ablation.groups:
        for v in g.variants:
            if not _have(store, v.run):
                rows.append({"Environment": g.title, "Variant": v.label,
                             "Regret [95% CI]": "not run yet"})
                continue
            r = store.seed_regrets(v.run)
            row = {"Environment": g.title, "Variant": f"{v.label}\n{r.size} seeds",
                   "Regret [95% CI]": interval_text(t_interval(r), fmt_regret)}
            ref = reference(g, v)
            if ref is None:
                row["Effect [95% CI]"] = "reference"
            elif not _have(store, ref.run):
                row["Effect [95% CI]"] = "its reference is not run yet"
            else:
                c = _compare(store, v, ref)
                row["Effect [95% CI]"] = (f"{interval_text(c.diff, fmt_regret)}\n"
                                          f"vs {ref.label}: {direction(c)}")
                row["P(impr.) / p"] = f"{fmt_prob(c.poi)} / {fmt_p(c.p_value)}"
            ev = _eval(store, v.run)
            row["Return: last 100 / greedy"] = (
                f"{fmt_return(_final(store, v.run).mean())} / "
                f"{fmt_return(ev.estimate) if ev else '–'}")
            rows.append(row)
    columns = ["Environment", "Variant", "Regret [95% CI]", "Effect [95% CI]", "P(impr.) / p",
               "Return: last 100 / greedy"]
    return pd.DataFrame(rows, columns=columns).fillna("–")


def ablation_figure(store: RunStore, ablation: Ablation, number: int) -> tuple[Any, str]:
    """Figure ``number``: one panel per env, every variant's mean return with its 95% band
    (a moving average), or None when no run is finished; and its caption."""
    import matplotlib.pyplot as plt

    from rlstudy.plots import plot_learning_curves

    groups = [g for g in ablation.groups if any(_have(store, v.run) for v in g.variants)]
    caption = (f"Figure {number}: {ablation.title}. Lines: mean over seeds of a "
               f"{SMOOTH}-episode moving average; bands: its 95% interval (cut at the possible "
               f"returns); dotted: the original's solved bar.")
    if not groups:
        return None, caption + " No run is finished yet."
    fig, axes = plt.subplots(1, len(groups), figsize=(7.5, 3.2), squeeze=False)
    legend: dict[str, Any] = {}  # one legend for the panels: a variant has one colour in all
    for ax, g in zip(axes[0], groups):
        curves = {v.label: store.returns[v.run] for v in g.variants if _have(store, v.run)}
        plot_learning_curves(curves, ax=ax, title=g.title, smooth=SMOOTH,
                             optimal=SEED_SOLVED[g.env], band="ci", limits=return_range(g.env))
        for handle, label in zip(*ax.get_legend_handles_labels()):
            legend.setdefault(label, handle)
        if ax.get_legend() is not None:
            ax.get_legend().remove()
    fig.tight_layout()
    fig.legend(list(legend.values()), list(legend), loc="upper center", ncol=2,
               bbox_to_anchor=(0.5, 0.0), frameon=False, fontsize=7.5)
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
    ours, seeds = _compare(store, t1, t2), _compare(store, b1, b2)
    word = {"better": "type 1 lower", "worse": "type 2 lower", "inconclusive": "inconclusive"}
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


def _solved(store: RunStore, run: str, env: str) -> Verdict:
    return at_least(t_interval(_final(store, run).mean(axis=1)), SEED_SOLVED[env])


def _solved_sentence(store: RunStore, g: Group) -> str:
    """Is the env still solved (the original's bar) with the defect?"""
    ref, var = g.variants[0], g.variants[1]
    word = {"confirmed": "solved", "refuted": "not solved", "inconclusive": "inconclusive"}
    a, b = word[_solved(store, var.run, g.env)], word[_solved(store, ref.run, g.env)]
    c = _compare(store, var, ref)
    return (f"regret {fmt_pct(c.diff.estimate / (abs(c.mean_b) or 1))} with the defect "
            f"({direction(c)}); {a} with it, {b} without: the defect "
            f"{'does not change' if a == b else 'changes'} whether the environment counts as "
            f"solved.")


def _variance_sentence(store: RunStore, g: Group) -> str:
    """Does the baseline lower the spread across seeds with each critic?"""
    trained, frozen, none = g.variants
    parts, states = [], []
    for v, name in ((trained, "trained"), (frozen, "frozen")):
        ci = variance_ratio_interval(store.seed_regrets(v.run), store.seed_regrets(none.run))
        st = ("lower" if ci.high < 1 else "higher" if ci.low > 1 else "inconclusive")
        states.append(st)
        parts.append(f"{name} critic / none {interval_text(ci, '{:.2f}'.format)} ({st})")
    verb = "gives the same answer as" if states[0] == states[1] else "changes the answer of"
    return ("spread of the per-seed regret, " + "; ".join(parts) + ": the original's frozen "
            f"critic {verb} the trained one.")


def _gap_sentence(store: RunStore, g: Group) -> str:
    """Does any variant reach the published regret (per episode)?"""
    row = g.published_row
    if row is None or not _have(store, row):
        return "no published row to compare with."
    published = store.runs.loc[row, "published_regret"]
    if not is_number(published):
        return "no published row to compare with."
    pub = float(published) / seed_episodes(int(store.runs.loc[row, "table"]),
                                           int(store.runs.loc[row, "row"]))
    per_ep = {v.label: t_interval(store.seed_regrets(v.run) / store.matrix(v.run).shape[1])
              for v in g.variants}
    inside = [k for k, ci in per_ep.items() if ci.low <= pub <= ci.high]
    closest = min(per_ep, key=lambda k: abs(per_ep[k].estimate - pub))
    if inside:
        return (f"the published {fmt_return(pub)} per episode lies inside the interval of "
                f"{', '.join(inside)}.")
    return (f"no variant's interval holds the published {fmt_return(pub)} per episode; the "
            f"closest is {closest} ({interval_text(per_ep[closest], fmt_return)}).")


_SENTENCE = {"type": _type_sentence, "solved": _solved_sentence, "variance": _variance_sentence,
             "gap": _gap_sentence}
