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

from rlstudy import claims as C
from rlstudy.envs import solved_threshold
from rlstudy.stats import Interval, final_returns, iqm_ci, mean_ci

__all__ = ["Variant", "Group", "Ablation", "ABLATIONS", "ablation_table", "ablation_figure",
           "ablation_sentences", "ablation_runs", "status", "FINAL_WINDOW"]

FINAL_WINDOW = 100  # episodes of "final performance"
_SEED_SOLVED = {"CartPole-v1": 195.0, "Acrobot-v1": -100.0}  # the seed's own criterion


@dataclass(frozen=True)
class Variant:
    label: str
    run: str  # run id, e.g. "dqn/cartpole/type1-softmax-t1-lr1e-3"


@dataclass(frozen=True)
class Group:
    """One env's comparison: ``variants[0]`` is our default, the rest change it."""

    env: str
    variants: tuple[Variant, ...]
    published: float | None = None  # the seed's published regret for this config, if any


@dataclass(frozen=True)
class Ablation:
    key: str  # folder under params/ablations/
    title: str
    what: str  # what the seed did, and what we compare
    question: str  # the seed's conclusion at stake: "type", "variance", "solved" or "gap"
    groups: tuple[Group, ...]


def _g(env: str, *pairs: tuple[str, str], published: float | None = None) -> Group:
    return Group(env, tuple(Variant(label, run) for label, run in pairs), published)


_A = "ablations"
_DQN_CP, _DQN_AC = "dqn/cartpole", "dqn/acrobot"
_RF_CP = "reinforce/cartpole/fig5-baseline-h32-lr1e-2-clr5e-3"
_RF_AC = "reinforce/acrobot/fig6-baseline-h32-lr1e-2-clr1e-2"

ABLATIONS: tuple[Ablation, ...] = (
    Ablation("aggregation-scope", "The dueling head's aggregation: per state or over the batch",
             "The seed's head subtracts the mean (type 1) or max (type 2) of the advantages over "
             "the whole batch, so a state's Q-values depend on the other states sampled with it "
             "(defect 1). Ours reduces over the actions of each state.", "type", (
                 _g("CartPole-v1", ("type 1, per state", f"{_DQN_CP}/type1-softmax-t1-lr1e-4"),
                    ("type 2, per state", f"{_DQN_CP}/type2-softmax-t1-lr1e-4"),
                    ("type 1, batch-wide", f"{_A}/aggregation-scope/cartpole-type1-batch"),
                    ("type 2, batch-wide", f"{_A}/aggregation-scope/cartpole-type2-batch")),
                 _g("Acrobot-v1", ("type 1, per state", f"{_DQN_AC}/type1-egreedy-e0.1-lr1e-3"),
                    ("type 2, per state", f"{_DQN_AC}/type2-egreedy-e0.1-lr1e-3"),
                    ("type 1, batch-wide", f"{_A}/aggregation-scope/acrobot-type1-batch"),
                    ("type 2, batch-wide", f"{_A}/aggregation-scope/acrobot-type2-batch")))),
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
                    published=65617.4),
                 _g("Acrobot-v1", ("seeded once", _RF_AC),
                    ("same seed every episode", f"{_A}/reset-seed/acrobot-baseline"),
                    published=67496.4))),
    Ablation("reinforce-choices", "What the seed left open: the critic's target and normalisation",
             "The seed's text does not fix whether G − V is standardised per episode nor what "
             "the critic regresses on. Our default: TD(0) critic (as its text says), "
             "standardised G − V. REINFORCE with baseline, Figures 5-6's configurations.", "gap", (
                 _g("CartPole-v1", ("TD(0) critic, standardised", _RF_CP),
                    ("TD(0) critic, raw", f"{_A}/reinforce-choices/cartpole-td0-raw"),
                    ("Monte-Carlo critic, standardised", f"{_A}/reinforce-choices/cartpole-mc-normalized"),
                    ("Monte-Carlo critic, raw", f"{_A}/reinforce-choices/cartpole-mc-raw"),
                    published=65617.4),
                 _g("Acrobot-v1", ("TD(0) critic, standardised", _RF_AC),
                    ("TD(0) critic, raw", f"{_A}/reinforce-choices/acrobot-td0-raw"),
                    ("Monte-Carlo critic, standardised", f"{_A}/reinforce-choices/acrobot-mc-normalized"),
                    ("Monte-Carlo critic, raw", f"{_A}/reinforce-choices/acrobot-mc-raw"),
                    published=67496.4))),
)


def ablation_runs() -> set[str]:
    """Every run id an ablation reads."""
    return {v.run for a in ABLATIONS for g in a.groups for v in g.variants}


def _have(store: Any, run: str) -> bool:
    return run in store.returns


def _regrets(store: Any, run: str) -> np.ndarray:
    return np.asarray(store.runs.loc[run, "seed_regrets"], np.float64)


def _final(store: Any, run: str) -> np.ndarray:
    """[S, W]: each seed's last FINAL_WINDOW returns."""
    return final_returns(store.matrix(run), FINAL_WINDOW)


def _eval(store: Any, run: str) -> Interval | None:
    ev = store.evaluation.get(run)
    if ev is None or ev.empty:
        return None
    return mean_ci(ev.groupby("seed")["return"].mean().to_numpy())


def ablation_table(store: Any, ablation: Ablation) -> pd.DataFrame:
    """One row per (env, variant): seeds, regret mean ± std and its CI, the effect against
    the env's default (variant − default) with its CI, P(variant's regret lower), Welch p,
    whether the effect is resolved, the IQM of the last 100 returns and the evaluation
    return (each with its CI); a missing run's row says so."""
    rows = []
    whole = "{:,.0f}".format
    for g in ablation.groups:
        ref = g.variants[0]
        for v in g.variants:
            if not _have(store, v.run):
                rows.append({"env": g.env, "variant": v.label, "seeds": 0,
                             "regret mean ± std": f"missing: {v.run}"})
                continue
            r = _regrets(store, v.run)
            ci = mean_ci(r)
            row = {"env": g.env, "variant": v.label, "seeds": r.size,
                   "regret mean ± std": f"{r.mean():,.0f} ± {r.std(ddof=1) if r.size > 1 else 0:,.0f}",
                   "95% CI": f"[{ci.low:,.0f}, {ci.high:,.0f}]"}
            if v is not ref and _have(store, ref.run):
                c = C.compare_means(r, _regrets(store, ref.run))
                row.update({"effect [95% CI]": C.interval_text(c.diff, whole),
                            "P(lower)": f"{c.poi.estimate:.2f}", "Welch p": f"{c.p_value:.2g}",
                            "resolved": "yes" if c.resolved else "no"})
            else:
                row.update({"effect [95% CI]": "default", "P(lower)": "–", "Welch p": "–",
                            "resolved": "–"})
            row["final IQM [95% CI]"] = C.interval_text(iqm_ci(_final(store, v.run)))
            ev = _eval(store, v.run)
            row["evaluation [95% CI]"] = C.interval_text(ev) if ev else "–"
            rows.append(row)
    return pd.DataFrame(rows).fillna("–")


def ablation_figure(store: Any, ablation: Ablation) -> Any:
    """A matplotlib Figure: one panel per env, every variant's mean return ±1 std over
    seeds (a 10-episode moving average), or None when no run is finished."""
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
                             optimal=solved_threshold(g.env))
        ax.legend(loc="lower right", fontsize=7, frameon=True)
    fig.tight_layout()
    return fig


def status(ci: Interval, better_below: bool = True) -> str:
    """'better' / 'worse' / 'unresolved' for a difference whose interval excludes 0 or not
    (``better_below``: a negative difference is the better one, as for regret)."""
    if not ci.excludes(0.0):
        return "unresolved"
    return "better" if (ci.high < 0) == better_below else "worse"


def _missing(store: Any, g: Group) -> list[str]:
    return [v.run for v in g.variants if not _have(store, v.run)]


def ablation_sentences(store: Any, ablation: Ablation) -> list[str]:
    """Per env, the effect of the defect with its interval and whether it changes the seed's
    conclusion at stake, in one or two sentences generated from the numbers."""
    out = []
    for g in ablation.groups:
        lost = _missing(store, g)
        if lost:
            out.append(f"{g.env}: cannot be decided yet, missing run(s): {', '.join(lost)}.")
            continue
        out.append(f"{g.env}: " + _SENTENCE[ablation.question](store, g))
    return out


def _effects(store: Any, g: Group) -> str:
    """'label: effect [CI] (resolved); …' of every variant against the default."""
    ref = _regrets(store, g.variants[0].run)
    parts = []
    for v in g.variants[1:]:
        c = C.compare_means(_regrets(store, v.run), ref)
        parts.append(f"{v.label} changes regret by {C.interval_text(c.diff)} ({c.evidence})")
    return "; ".join(parts)


def _type_sentence(store: Any, g: Group) -> str:
    """Does 'type 1 has lower regret than type 2' hold with each head?"""
    (t1, t2, b1, b2) = g.variants
    ours = C.compare_means(_regrets(store, t1.run), _regrets(store, t2.run))
    seeds = C.compare_means(_regrets(store, b1.run), _regrets(store, b2.run))

    def verdict(c: C.Comparison) -> str:
        return {"better": "type 1 is lower", "worse": "type 2 is lower",
                "unresolved": "the types are not resolved apart"}[status(c.diff)]

    same = verdict(ours) == verdict(seeds)
    return (f"{_effects(store, g)}. Type 1 − type 2 regret is {C.interval_text(seeds.diff)} "
            f"with the seed's batch-wide head ({verdict(seeds)}) and {C.interval_text(ours.diff)} "
            f"per state ({verdict(ours)}), so the defect "
            f"{'does not change' if same else 'changes'} the answer to the seed's claim "
            f"'type 1 has lower regret than type 2' here.")


def _solved_status(store: Any, run: str, env: str) -> tuple[str, Interval]:
    ci = mean_ci(_final(store, run).mean(axis=1))
    thr = _SEED_SOLVED[env]
    state = "solved" if ci.low >= thr else "not solved" if ci.high < thr else "undecided"
    return state, ci


def _solved_sentence(store: Any, g: Group) -> str:
    """Does 'the agent solves the env (the seed's criterion)' hold with and without?"""
    ref, var = g.variants[0], g.variants[1]
    s_ref, ci_ref = _solved_status(store, ref.run, g.env)
    s_var, ci_var = _solved_status(store, var.run, g.env)
    thr = _SEED_SOLVED[g.env]
    window = min(FINAL_WINDOW, store.matrix(ref.run).shape[1])
    return (f"{_effects(store, g)}. Mean return over the last {window} episodes: "
            f"{C.interval_text(ci_var)} with the seed's choice ({s_var}), {C.interval_text(ci_ref)} "
            f"with ours ({s_ref}; the seed's criterion ≥ {thr:g}), so the defect "
            f"{'does not change' if s_ref == s_var else 'changes'} whether the seed's "
            f"conclusion '{g.env} is solved' holds.")


def _variance_sentence(store: Any, g: Group) -> str:
    """Does 'the baseline lowers the variance across seeds' hold with each critic?"""
    trained, frozen, none = g.variants
    m = {v.run: store.matrix(v.run) for v in g.variants}
    parts, states = [], []
    for v in (trained, frozen):
        ci = C.band_difference(m[v.run], m[none.run])
        st = "unresolved" if ci is None else status(ci)
        states.append(st)
        word = {"better": "lower", "worse": "higher", "unresolved": "not resolved apart"}[st]
        parts.append(f"with a {v.label.split(' (')[0]} the band width minus no baseline's is "
                     f"{C.interval_text(ci) if ci else 'n/a'} ({word})")
    same = states[0] == states[1]
    return (f"{_effects(store, g)}. Across-seed spread of the return: " + "; ".join(parts)
            + f". So the seed's frozen critic {'gives the same answer as' if same else 'changes the answer of'}"
            f" the correct one to 'does the baseline lower the variance across seeds'.")


def _gap_sentence(store: Any, g: Group) -> str:
    """Which variant, if any, explains the gap to the seed's published regret, and which
    one the defaults should use."""
    regrets = {v.label: _regrets(store, v.run) for v in g.variants}
    cis = {k: mean_ci(r) for k, r in regrets.items()}
    pub = g.published
    inside = [k for k, ci in cis.items() if pub is not None and not ci.excludes(pub)]
    best = min(regrets, key=lambda k: regrets[k].mean())
    default = g.variants[0].label
    c = C.compare_means(regrets[best], regrets[default])
    closest = min(cis, key=lambda k: abs(cis[k].estimate - (pub or 0.0)))
    if inside:
        gap = (f"the seed's published {pub:,.0f} lies inside the interval of "
               f"{', '.join(inside)}")
    else:
        gap = (f"no variant's interval holds the seed's published {pub:,.0f}; the closest is "
               f"{closest} ({C.interval_text(cis[closest])}), so none of these choices explains "
               f"the gap alone")
    if best == default:
        pick = f"our default ({default}) has the lowest mean regret and stays"
    elif c.resolved:
        pick = (f"{best} has the lowest mean regret, resolved against our default "
                f"({C.interval_text(c.diff)}): the defaults should use it")
    else:
        pick = (f"{best} has the lowest mean regret but is not resolved against our default "
                f"({C.interval_text(c.diff)}, {c.evidence}): the default stays")
    return f"{_effects(store, g)}. Against the seed: {gap}; {pick}."


_SENTENCE = {"type": _type_sentence, "solved": _solved_sentence, "variance": _variance_sentence,
             "gap": _gap_sentence}
