"""Beyond the seed: what each of its defects (and open choices) cost, from the runs under
params/ablations/ beside the runs they change.

An :class:`Ablation` names, per env, the run with our (correct) default first and the
variants after it, by run id (the params path without ``params/`` and ``.yaml``). The
analysis gives one table (regret with its interval, the effect against the default with
its interval, P(improvement), Welch p, IQM of final returns, evaluation return) and one
figure per ablation, and a sentence per env, generated from the numbers, saying whether
the defect changes the seed's conclusion. No torch here.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from rlstudy.metrics import evaluation_means
from rlstudy.report.claims import Comparison, band_difference, compare_means, evidence_text
from rlstudy.report.original import SEED_SOLVED
from rlstudy.report.store import RunStore
from rlstudy.report.text import interval_text
from rlstudy.stats import Interval, final_returns, iqm_ci, mean_ci


__all__ = ["FINAL_WINDOW", "Variant", "Group", "Ablation", "ABLATIONS", "ablation_runs",
           "ablation_table", "ablation_figure", "direction", "ablation_sentences"]


FINAL_WINDOW = 100  # episodes of "final performance"


@dataclass(frozen=True)
class Variant:
    """One run of an ablation: its label, its run id and what it is compared with."""

    label: str
    run: str  # run id, e.g. "dqn/cartpole/type1-softmax-t1-lr1e-4"
    against: str | None = ""  # label of the run it is compared with; "": the group's


@dataclass(frozen=True)
class Group:
    """One env's comparison: ``variants[0]`` is our default, the rest change it."""

    env: str
    variants: tuple[Variant, ...]
    published_row: str | None = None  # run id of the seed's table row this config is


@dataclass(frozen=True)
class Ablation:
    """One defect (or open choice) of the seed, compared on both envs."""

    key: str  # folder under params/ablations/
    title: str
    what: str  # what the seed did, and what we compare
    question: str  # the seed's conclusion at stake: "type", "variance", "solved" or "gap"
    groups: tuple[Group, ...]


def _g(env: str, *variants: tuple[str, str] | Variant, published_row: str | None = None
       ) -> Group:
    return Group(env, tuple(v if isinstance(v, Variant) else Variant(*v) for v in variants),
                 published_row)


_A = "ablations"
_DQN_CP, _DQN_AC = "dqn/cartpole", "dqn/acrobot"


_RF_CP = "reinforce/cartpole/fig5-baseline-h32-lr1e-2-clr5e-3"


_RF_AC = "reinforce/acrobot/fig6-baseline-h32-lr1e-2-clr1e-2"


_ROW_CP = "reinforce/cartpole/baseline-h32-lr1e-2-clr5e-3"  # Table 6 row 5: seeds 0-4 of _RF_CP


_ROW_AC = "reinforce/acrobot/baseline-h32-lr1e-2-clr1e-2"  # Table 8 row 4: seeds 0-4 of _RF_AC


ABLATIONS: tuple[Ablation, ...] = (
    Ablation("aggregation-scope", "The dueling head's aggregation: per state or over the batch",
             "The seed's head subtracts the mean (type 1) or max (type 2) of the advantages over "
             "the whole batch, so a state's Q-values depend on the other states sampled with it "
             "(defect 1). Ours reduces over the actions of each state.", "type", (
                 _g("CartPole-v1", ("type 1, per state", f"{_DQN_CP}/type1-softmax-t1-lr1e-4"),
                    Variant("type 2, per state", f"{_DQN_CP}/type2-softmax-t1-lr1e-4", None),
                    ("type 1, batch-wide", f"{_A}/aggregation-scope/cartpole-type1-batch"),
                    Variant("type 2, batch-wide", f"{_A}/aggregation-scope/cartpole-type2-batch",
                            "type 2, per state")),
                 _g("Acrobot-v1", ("type 1, per state", f"{_DQN_AC}/type1-egreedy-e0.1-lr1e-3"),
                    Variant("type 2, per state", f"{_DQN_AC}/type2-egreedy-e0.1-lr1e-3", None),
                    ("type 1, batch-wide", f"{_A}/aggregation-scope/acrobot-type1-batch"),
                    Variant("type 2, batch-wide", f"{_A}/aggregation-scope/acrobot-type2-batch",
                            "type 2, per state")))),
    Ablation("target-sync", "Target network sync: every 20 steps or the seed's every 20th episode",
             "The seed's text copies the target every 20 steps; its listing copies it at every "
             "update of every 20th episode (defect 2). Type 1 runs with each.", "solved", (
                 _g("CartPole-v1", ("every 20 gradient steps", f"{_DQN_CP}/type1-softmax-t1-lr1e-4"),
                    ("every update of every 20th episode",
                     f"{_A}/target-sync/cartpole-type1-seed-episodes")),
                 _g("Acrobot-v1", ("every 20 gradient steps", f"{_DQN_AC}/type1-egreedy-e0.1-lr1e-3"),
                    ("every update of every 20th episode",
                     f"{_A}/target-sync/acrobot-type1-seed-episodes")))),
    Ablation("critic", "The REINFORCE baseline: a trained critic, the seed's frozen one, or none",
             "The seed's critic is a fresh leaf tensor each episode, so it is used as a baseline "
             "but never trained (defect 4). We compare a trained critic, a frozen (randomly "
             "initialised) one and no baseline at the same policy step size.",
             "variance", (
                 _g("CartPole-v1", ("trained critic", _RF_CP),
                    ("frozen critic (the seed's)", f"{_A}/critic/cartpole-frozen"),
                    ("no baseline", f"{_A}/critic/cartpole-none")),
                 _g("Acrobot-v1", ("trained critic", _RF_AC),
                    ("frozen critic (the seed's)", f"{_A}/critic/acrobot-frozen"),
                    ("no baseline", f"{_A}/critic/acrobot-none")))),
    Ablation("reset-seed", "Seeding the env once, or resetting it with the same seed every episode",
             "The seed calls env.reset(seed=seed) at every episode, so every episode starts from "
             "the same state (defect 5). REINFORCE with baseline, Figures 5-6's configurations.", "gap", (
                 _g("CartPole-v1", ("seeded once", _RF_CP),
                    ("same seed every episode", f"{_A}/reset-seed/cartpole-baseline"),
                    published_row=_ROW_CP),
                 _g("Acrobot-v1", ("seeded once", _RF_AC),
                    ("same seed every episode", f"{_A}/reset-seed/acrobot-baseline"),
                    published_row=_ROW_AC))),
    Ablation("reinforce-choices", "What the seed left open: the critic's target and normalisation",
             "The seed's text does not fix whether G − V is standardised per episode nor what "
             "the critic regresses on. Our default: TD(0) critic (as its text says), "
             "standardised G − V. REINFORCE with baseline, Figures 5-6's configurations.", "gap", (
                 _g("CartPole-v1", ("TD(0) critic, standardised", _RF_CP),
                    ("TD(0) critic, raw", f"{_A}/reinforce-choices/cartpole-td0-raw"),
                    ("Monte-Carlo critic, standardised", f"{_A}/reinforce-choices/cartpole-mc-normalized"),
                    ("Monte-Carlo critic, raw", f"{_A}/reinforce-choices/cartpole-mc-raw"),
                    published_row=_ROW_CP),
                 _g("Acrobot-v1", ("TD(0) critic, standardised", _RF_AC),
                    ("TD(0) critic, raw", f"{_A}/reinforce-choices/acrobot-td0-raw"),
                    ("Monte-Carlo critic, standardised", f"{_A}/reinforce-choices/acrobot-mc-normalized"),
                    ("Monte-Carlo critic, raw", f"{_A}/reinforce-choices/acrobot-mc-raw"),
                    published_row=_ROW_AC))),
)


def ablation_runs() -> set[str]:
    """Every run id an ablation reads (its variants and the seed's rows it quotes)."""
    runs = {v.run for a in ABLATIONS for g in a.groups for v in g.variants}
    return runs | {g.published_row for a in ABLATIONS for g in a.groups if g.published_row}


def _have(store: RunStore, run: str) -> bool:
    """Whether ``store`` (a report.RunStore) holds a finished run ``run``."""
    return run in store.returns


def _final(store: RunStore, run: str) -> np.ndarray:
    """[S, W]: each seed's last FINAL_WINDOW returns."""
    return final_returns(store.matrix(run), FINAL_WINDOW)


def _eval(store: RunStore, run: str) -> Interval | None:
    """Mean evaluation return over seeds with its interval, None without evaluation.csv."""
    ev = store.evaluation.get(run)
    if ev is None or ev.empty:
        return None
    return mean_ci(evaluation_means(ev).to_numpy())


def _reference(g: Group, v: Variant) -> Variant | None:
    """The variant ``v`` is compared with (None for the default and other references)."""
    if v is g.variants[0] or v.against is None:
        return None
    label = v.against or g.variants[0].label
    return next(r for r in g.variants if r.label == label)


def ablation_table(store: RunStore, ablation: Ablation) -> pd.DataFrame:
    """One row per (env, variant): seeds, regret mean ± std and its CI, the effect against
    the run it is compared with (variant − that run) with its CI, P(variant's regret lower)
    with its CI, Welch p, whether the effect is resolved, the IQM of the last 100 returns
    and the evaluation return (each with its CI); a missing run's row says so."""
    rows = []
    whole = "{:,.0f}".format
    for g in ablation.groups:
        for v in g.variants:
            if not _have(store, v.run):
                rows.append({"env": g.env, "variant": v.label, "seeds": 0,
                             "regret mean ± std": f"missing: {v.run}"})
                continue
            r = store.seed_regrets(v.run)
            ci = mean_ci(r)
            row = {"env": g.env, "variant": v.label, "seeds": r.size,
                   "regret mean ± std": f"{r.mean():,.0f} ± {r.std(ddof=1) if r.size > 1 else 0:,.0f}",
                   "95% CI": f"[{ci.low:,.0f}, {ci.high:,.0f}]"}
            ref = _reference(g, v)
            if ref is None:
                row.update({"against": "reference", "effect [95% CI]": "–"})
            elif not _have(store, ref.run):
                row.update({"against": ref.label, "effect [95% CI]": "its run is missing"})
            else:
                c = compare_means(r, store.seed_regrets(ref.run))
                row.update({"against": ref.label,
                            "effect [95% CI]": interval_text(c.diff, whole),
                            "P(lower) [95% CI]": c.poi.format("{:.2f}".format),
                            "Welch p": f"{c.p_value:.2g}",
                            "resolved": "yes" if c.resolved else "no"})
            row["final IQM [95% CI]"] = interval_text(iqm_ci(_final(store, v.run)))
            ev = _eval(store, v.run)
            row["evaluation [95% CI]"] = interval_text(ev) if ev else "–"
            rows.append(row)
    columns = ["env", "variant", "seeds", "regret mean ± std", "95% CI", "against",
               "effect [95% CI]", "P(lower) [95% CI]", "Welch p", "resolved",
               "final IQM [95% CI]", "evaluation [95% CI]"]
    return pd.DataFrame(rows, columns=columns).fillna("–")


def ablation_figure(store: RunStore, ablation: Ablation) -> Any:
    """A matplotlib Figure: one panel per env, every variant's mean return ±1 std over
    seeds (a 10-episode moving average), or None when no run is finished. The dotted
    line is the seed's solved criterion."""
    import matplotlib.pyplot as plt

    from rlstudy.plots import plot_learning_curves

    groups = [g for g in ablation.groups if any(_have(store, v.run) for v in g.variants)]
    if not groups:
        return None
    fig, axes = plt.subplots(1, len(groups), figsize=(7.5 * len(groups) / 1.6, 3.6),
                             squeeze=False)
    for ax, g in zip(axes[0], groups):
        curves = {v.label: store.returns[v.run] for v in g.variants if _have(store, v.run)}
        plot_learning_curves(curves, ax=ax, title=g.env, smooth=10,
                             optimal=SEED_SOLVED[g.env])
        ax.legend(loc="lower right", fontsize=7, frameon=True)
    fig.tight_layout()
    return fig


def direction(c: Comparison) -> str:
    """'better' / 'worse' (a resolved difference, lower regret better) or 'unresolved'."""
    if not c.resolved:
        return "unresolved"
    return "better" if c.diff.high < 0 else "worse"


def ablation_sentences(store: RunStore, ablation: Ablation) -> list[str]:
    """Per env, the effect of the defect with its interval and whether it changes the seed's
    conclusion at stake, in one or two sentences generated from the numbers."""
    out = []
    for g in ablation.groups:
        lost = [v.run for v in g.variants if not _have(store, v.run)]
        if lost:
            out.append(f"{g.env}: cannot be decided yet, missing run(s): {', '.join(lost)}.")
            continue
        out.append(f"{g.env}: " + _SENTENCE[ablation.question](store, g))
    return out


def _effects(store: RunStore, g: Group) -> str:
    """'label changes regret by effect [CI] against ref (resolved); …' for every compared
    variant."""
    parts = []
    for v in g.variants:
        ref = _reference(g, v)
        if ref is None:
            continue
        c = compare_means(store.seed_regrets(v.run), store.seed_regrets(ref.run))
        parts.append(f"{v.label} changes regret by {interval_text(c.diff)} against {ref.label}"
                     f" ({c.evidence})")
    return "; ".join(parts)


def _type_sentence(store: RunStore, g: Group) -> str:
    """Does 'type 1 has lower regret than type 2' hold with each head?"""
    t1, t2, b1, b2 = g.variants
    ours = compare_means(store.seed_regrets(t1.run), store.seed_regrets(t2.run))
    seeds = compare_means(store.seed_regrets(b1.run), store.seed_regrets(b2.run))

    def verdict(c: Comparison) -> str:
        return {"better": "type 1 is lower", "worse": "type 2 is lower",
                "unresolved": f"the types are not resolved apart with "
                              f"{evidence_text(False, c.n_a, c.n_b)[len('not resolved with '):]}"
                }[direction(c)]

    same = verdict(ours) == verdict(seeds)
    return (f"{_effects(store, g)}. Type 1 − type 2 regret is {interval_text(seeds.diff)} "
            f"with the seed's batch-wide head ({verdict(seeds)}) and {interval_text(ours.diff)} "
            f"per state ({verdict(ours)}), so the defect "
            f"{'does not change' if same else 'changes'} the answer to the seed's claim "
            f"'type 1 has lower regret than type 2' here.")


def _solved_status(store: RunStore, run: str, env: str) -> tuple[str, Interval]:
    """('solved' / 'not solved' / 'undecided', the last-100 mean return's interval): decided
    when the interval lies on one side of the seed's criterion, with at least 2 seeds."""
    per_seed = _final(store, run).mean(axis=1)
    ci = mean_ci(per_seed)
    thr = SEED_SOLVED[env]
    if per_seed.size < 2 or not ci.excludes(thr):
        return "undecided", ci
    return ("solved" if ci.estimate >= thr else "not solved"), ci


def _solved_sentence(store: RunStore, g: Group) -> str:
    """Does 'the agent solves the env (the seed's criterion)' hold with and without?"""
    ref, var = g.variants[0], g.variants[1]
    s_ref, ci_ref = _solved_status(store, ref.run, g.env)
    s_var, ci_var = _solved_status(store, var.run, g.env)
    thr = SEED_SOLVED[g.env]
    window = min(FINAL_WINDOW, store.matrix(ref.run).shape[1])
    return (f"{_effects(store, g)}. Mean return over the last {window} episodes: "
            f"{interval_text(ci_var)} with the seed's choice ({s_var}), {interval_text(ci_ref)} "
            f"with ours ({s_ref}; the seed's criterion ≥ {thr:g}), so the defect "
            f"{'does not change' if s_ref == s_var else 'changes'} whether the seed's "
            f"conclusion '{g.env} is solved' holds.")


def _variance_sentence(store: RunStore, g: Group) -> str:
    """Does 'the baseline lowers the variance across seeds' hold with each critic?"""
    trained, frozen, none = g.variants
    m = {v.run: store.matrix(v.run) for v in g.variants}
    parts, states = [], []
    for v, name in ((trained, "trained critic"), (frozen, "frozen critic")):
        ci = band_difference(m[v.run], m[none.run])
        st = ("unresolved" if ci is None or not ci.excludes(0.0)
              else "better" if ci.high < 0 else "worse")
        states.append(st)
        word = {"better": "lower", "worse": "higher", "unresolved": "not resolved apart"}[st]
        parts.append(f"with a {name} the band width minus no baseline's is "
                     f"{interval_text(ci) if ci else 'n/a'} ({word})")
    same = states[0] == states[1]
    return (f"{_effects(store, g)}. Across-seed spread of the return: " + "; ".join(parts)
            + f". So the seed's frozen critic "
            f"{'gives the same answer as' if same else 'changes the answer of'} the trained "
            f"one to 'does the baseline lower the variance across seeds'.")


def _gap_sentence(store: RunStore, g: Group) -> str:
    """Which variant, if any, explains the gap to the seed's published regret (compared
    per episode), and which one the defaults should use."""
    regrets = {v.label: store.seed_regrets(v.run) for v in g.variants}
    default = g.variants[0].label
    best = min(regrets, key=lambda k: regrets[k].mean())
    c = compare_means(regrets[best], regrets[default])
    if best == default:
        pick = f"our default ({default}) has the lowest mean regret and stays"
    elif c.resolved:
        pick = (f"{best} has the lowest mean regret, resolved against our default "
                f"({interval_text(c.diff)}): the defaults should use it")
    else:
        pick = (f"{best} has the lowest mean regret but is not resolved against our default "
                f"({interval_text(c.diff)}, {c.evidence}): the default stays")
    row = g.published_row
    if row is None or not _have(store, row) or not store.runs.loc[row, "published_regret"]:
        return f"{_effects(store, g)}. {pick[0].upper() + pick[1:]}."
    pub = float(store.runs.loc[row, "published_regret"]) / float(store.runs.loc[row, "episodes"])
    per_ep = {v.label: mean_ci(regrets[v.label] / store.matrix(v.run).shape[1])
              for v in g.variants}
    inside = [k for k, ci in per_ep.items() if not ci.excludes(pub)]
    closest = min(per_ep, key=lambda k: abs(per_ep[k].estimate - pub))
    if inside:
        gap = (f"the seed's published {pub:,.1f} per episode lies inside the interval of "
               f"{', '.join(inside)}")
    else:
        gap = (f"no variant's interval holds the seed's published {pub:,.1f} per episode; the "
               f"closest is {closest} ({interval_text(per_ep[closest])} per episode), so "
               f"none of these choices explains the gap alone")
    return f"{_effects(store, g)}. Against the seed (regret per episode): {gap}; {pick}."


_SENTENCE = {"type": _type_sentence, "solved": _solved_sentence, "variance": _variance_sentence,
             "gap": _gap_sentence}
