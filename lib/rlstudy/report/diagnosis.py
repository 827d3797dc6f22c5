"""Why seeds never learn: facts about each seed's course (first success, the collapse of its
policy's entropy), the fail rate of each REINFORCE variant on Acrobot-v1 with an exact
interval and Fisher's test against its unchanged configuration, a uniform random policy's
success rate as the yardstick; then the figure and the sentences, which compute nothing.

A seed "never learns" by the report's rule (:func:`rlstudy.report.store.never_learned`);
a *success* is an episode that reaches the goal (:func:`rlstudy.envfacts.successes`); the
policy *collapses* at the first episode whose mean entropy falls below
:data:`COLLAPSE` of the uniform policy's (log of the number of actions).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import pandas as pd

from rlstudy import envfacts, layout
from rlstudy.metrics import first_solved_episode
from rlstudy.report import plan
from rlstudy.report.store import RunStore, never_learned
from rlstudy.report.text import fmt_bar, fmt_p, fmt_regret, fmt_share_of, interval_text
from rlstudy.stats import Interval, exact_interval, fisher_p, holm, t_interval, welch_interval

__all__ = ["BaselineLight", "baseline_light", "baseline_in_light", "COLLAPSE", "FIGURE_RUNS",
           "DIAGNOSED", "VARIANTS", "YARDSTICK_RUN", "LUCK_EPISODES",
           "diagnoses", "diagnosis_runs", "study_extras", "SeedCourse", "Diagnosis", "FailRate",
           "Yardstick", "seed_courses", "diagnose", "fail_rate", "fail_rates", "yardstick",
           "dqn_stuck", "exact_interval", "entropy_plot", "entropy_caption",
           "diagnosis_sentences", "fail_rate_rows"]

#: the policy has collapsed once its mean entropy is below this fraction of log(actions)
COLLAPSE = 0.5

#: Figure 6's 20-seed runs, whose stuck seeds the diagnosis follows (label, run id)
FIGURE_RUNS = (("Figure 6, without baseline", "reinforce/acrobot/fig6-nobaseline-h32-lr5e-3"),
               ("Figure 6, with baseline", "reinforce/acrobot/fig6-baseline-h32-lr1e-2-clr1e-2"))

_NO_B, _WITH_B = FIGURE_RUNS[0][1], FIGURE_RUNS[1][1]
#: One change each to a Figure 6 configuration: (what changed, run id, its unchanged run)
VARIANTS = (
    ("policy step size 1e-3 (was 5e-3)", "ablations/never-learn/acrobot-nobaseline-lr1e-3", _NO_B),
    ("entropy bonus 0.01", "ablations/never-learn/acrobot-nobaseline-entropy0.01", _NO_B),
    ("entropy bonus 0.1", "ablations/never-learn/acrobot-nobaseline-entropy0.1", _NO_B),
    ("returns not standardised", "ablations/never-learn/acrobot-nobaseline-raw", _NO_B),
    ("policy step size 1e-3 (was 1e-2)", "ablations/never-learn/acrobot-baseline-lr1e-3", _WITH_B),
    ("entropy bonus 0.01", "ablations/never-learn/acrobot-baseline-entropy0.01", _WITH_B),
    ("G − V not standardised (TD(0) critic)", "ablations/reinforce-choices/acrobot-td0-raw",
     _WITH_B),
    ("G − V not standardised (MC critic)", "ablations/reinforce-choices/acrobot-mc-raw", _WITH_B),
    ("the critic frozen (the original's)", "ablations/critic/acrobot-frozen", _WITH_B),
    ("no critic at this step size", "ablations/critic/acrobot-none", _WITH_B),
    ("the same start state every episode", "ablations/reset-seed/acrobot-baseline", _WITH_B),
)

#: the runs whose seeds the entropy figure follows: Figure 6's and the entropy bonus's
DIAGNOSED = (*FIGURE_RUNS, ("Figure 6 without baseline, entropy bonus 0.01",
                            "ablations/never-learn/acrobot-nobaseline-entropy0.01"))

#: the uniform random policy's run
YARDSTICK_RUN = "uniform/acrobot/random"
#: the early episodes in which a seed without luck gets no success to learn from
LUCK_EPISODES = 100


@dataclass(frozen=True)
class SeedCourse:
    """One seed of one run: whether it learns, its first success (episode, 0-based; None:
    never), the episode its policy collapses (None: never) and its last 20 episodes' mean
    entropy (nats)."""

    run: str
    seed: int
    learned: bool
    first_success: int | None
    collapse: int | None
    final_entropy: float


@dataclass(frozen=True)
class Diagnosis:
    """One run's seeds: their courses and entropy[S, E] (nats), sorted by seed."""

    run: str
    label: str
    env: str
    courses: tuple[SeedCourse, ...]
    entropy: np.ndarray

    @property
    def uniform_entropy(self) -> float:
        """log(actions): the entropy of a uniform policy."""
        return math.log(envfacts.N_ACTIONS[self.env])


@dataclass(frozen=True)
class FailRate:
    """A run's seeds that never learn: ``stuck`` of ``seeds`` with a 95% exact (Clopper-
    Pearson) interval of the fraction; Fisher's two-sided p against ``reference`` (its
    unchanged configuration; None for a reference itself); regret among the seeds that learn
    (95% t interval; None when fewer than two learn); ``p_holm``: Holm's adjustment over
    every variant's test (:func:`fail_rates`)."""

    change: str
    run: str
    stuck: int
    seeds: int
    interval: Interval
    reference: str | None
    p: float | None
    learner_regret: Interval | None
    p_holm: float | None = None


@dataclass(frozen=True)
class Yardstick:
    """A uniform random policy: ``successes`` of ``episodes`` reach the goal (95% exact
    interval), over ``seeds`` seeds."""

    successes: int
    episodes: int
    seeds: int
    interval: Interval


@dataclass(frozen=True)
class BaselineLight:
    """Figure 6's two runs read in the fail rate's light: the seeds that never learn with the
    baseline and without it, and Fisher's two-sided p; among the seeds that learn (``diff``
    None: fewer than two on a side) the regret with minus without (Welch's 95% interval),
    and each learner's first episode whose trailing ``window``-episode mean reaches
    ``threshold`` (-1: never)."""

    stuck_with: int
    seeds_with: int
    stuck_without: int
    seeds_without: int
    p: float
    diff: Interval | None = None
    threshold: float = math.nan
    window: int = 0
    first_with: tuple[int, ...] = ()
    first_without: tuple[int, ...] = ()


def seed_courses(store: RunStore, run: str) -> tuple[SeedCourse, ...]:
    """Every seed of ``run`` (sorted): learned or not, first success, collapse, final entropy."""
    cfg = store.config(run)
    df = store.returns[run].sort_values(["seed", "episode"])
    env = str(cfg["env"])
    learned = ~never_learned(store, run)
    floor = COLLAPSE * math.log(envfacts.N_ACTIONS[env])
    out = []
    for k, (seed, g) in enumerate(df.groupby("seed", sort=True)):
        hit = np.flatnonzero(envfacts.successes(env, g).to_numpy())
        h = g["entropy"].to_numpy(np.float64) if "entropy" in g else np.full(len(g), np.nan)
        low = np.flatnonzero(h < floor)
        out.append(SeedCourse(run, int(seed), bool(learned[k]),
                              int(hit[0]) if hit.size else None,
                              int(low[0]) if low.size else None, float(np.mean(h[-20:]))))
    return tuple(out)


def diagnose(store: RunStore, label: str, run: str) -> Diagnosis | None:
    """The courses and entropy matrix of ``run``; None when it is missing or has no entropy."""
    if run not in store.returns or "entropy" not in store.returns[run]:
        return None
    df = store.returns[run]
    entropy = df.pivot(index="seed", columns="episode", values="entropy").to_numpy(np.float64)
    return Diagnosis(run, label, str(store.config(run)["env"]), seed_courses(store, run),
                     entropy)


def diagnosis_runs() -> set[str]:
    """Every run the diagnosis reads (so that no other section lists them as a user's)."""
    return ({run for _, run in DIAGNOSED} | {run for _, run, _ in VARIANTS}
            | {YARDSTICK_RUN})


def study_extras(store: RunStore) -> set[str]:
    """The runs of ``store`` that are the study's without a table row or a figure
    (:data:`rlstudy.layout.STUDY_EXTRAS`: the yardstick, fresh seeds)."""
    return {run for run in store.returns if layout.study_extra(run)}


def diagnoses(store: RunStore) -> list[Diagnosis]:
    """:func:`diagnose` of every run in :data:`DIAGNOSED` that ``store`` holds with entropy.
    Computed once per store; a new list."""
    return list(store.derived("diagnoses", lambda s: tuple(
        d for label, run in DIAGNOSED if (d := diagnose(s, label, run)) is not None)))


def fail_rate(store: RunStore, change: str, run: str, reference: str | None) -> FailRate | None:
    """``run``'s seeds that never learn, against ``reference``'s (None when either is missing)."""
    if run not in store.returns or (reference is not None and reference not in store.returns):
        return None
    stuck = never_learned(store, run)
    k, n = int(stuck.sum()), int(stuck.size)
    p = None
    if reference is not None:
        ref = never_learned(store, reference)
        p = fisher_p(k, n, int(ref.sum()), int(ref.size))
    learners = store.seed_regrets(run)[~stuck]
    regret = t_interval(learners) if learners.size >= 2 else None
    return FailRate(change, run, k, n, exact_interval(k, n), reference, p, regret)


def fail_rates(store: RunStore) -> tuple[FailRate, ...]:
    """Figure 6's two runs, then each variant present against its unchanged run, with Holm's
    adjustment over the variants' tests. Computed once per store."""
    return store.derived("fail_rates", _fail_rates)


def _fail_rates(store: RunStore) -> tuple[FailRate, ...]:
    out = [fail_rate(store, f"{label} (unchanged)", run, None) for label, run in FIGURE_RUNS]
    out += [fail_rate(store, change, run, ref) for change, run, ref in VARIANTS]
    found = [r for r in out if r is not None]
    adjusted = holm([math.nan if r.p is None else r.p for r in found])
    return tuple(replace(r, p_holm=None if r.p is None else float(q))
                 for r, q in zip(found, adjusted))


def yardstick(store: RunStore, run: str = YARDSTICK_RUN) -> Yardstick | None:
    """The uniform random policy's success rate; None when its run is missing."""
    if run not in store.returns:
        return None
    df = store.returns[run]
    hits = envfacts.successes(str(store.config(run)["env"]), df)
    k, n = int(hits.sum()), int(len(df))
    return Yardstick(k, n, int(df["seed"].nunique()), exact_interval(k, n))


def dqn_stuck(store: RunStore) -> tuple[int, int, int]:
    """(DQN runs, their seeds, seeds that never learn) over every DQN run in ``store``.
    Computed once per store."""
    def derive(store: RunStore) -> tuple[int, int, int]:
        runs = [r for r in store.returns if store.config(r).get("algorithm") == "dqn"]
        stuck = [never_learned(store, r) for r in runs]
        return len(runs), int(sum(s.size for s in stuck)), int(sum(s.sum() for s in stuck))

    return store.derived("dqn_stuck", derive)


# --------------------------------------------------------------------------- words and figure


def _median(values: list[int]) -> str:
    return f"{int(np.median(values))}" if values else "–"


def diagnosis_sentences(diagnoses: list[Diagnosis], rates: tuple[FailRate, ...],
                        stick: Yardstick | None, dqn: tuple[int, int, int]) -> list[str]:
    """What the data show, in plain sentences (computed from the facts alone)."""
    out: list[str] = []
    if stick is not None:
        iv = stick.interval
        out.append(f"Acting at random reaches Acrobot-v1's goal within 500 steps in "
                   f"{iv.estimate:.1%} of episodes ({stick.successes:,} of {stick.episodes:,}; "
                   f"95% interval {iv.low:.1%}–{iv.high:.1%}): a policy that has not yet "
                   f"learnt succeeds by luck only now and then. At that rate a seed plays its "
                   f"first {LUCK_EPISODES} episodes without one success with probability "
                   f"{(1 - iv.estimate) ** LUCK_EPISODES:.0%}.")
    for d in diagnoses:
        learners = [c for c in d.courses if c.learned]
        stuck = [c for c in d.courses if not c.learned]
        if not stuck:
            out.append(f"{d.label}: every one of its {len(d.courses)} seeds learns.")
            continue
        if all(c.collapse is None for c in stuck):
            out.append(f"{d.label}: the {len(stuck)} seeds that never learn keep a spread-out "
                       f"policy (last 20 episodes' entropy "
                       f"{np.mean([c.final_entropy for c in stuck]):.2f} nats) and still never "
                       "learn: a collapse is not what stops them.")
            continue
        firsts = [c.first_success for c in learners if c.first_success is not None]
        collapses = [c.collapse for c in stuck if c.collapse is not None]
        never_hit = sum(c.first_success is None for c in stuck)
        out.append(
            f"{d.label}: {len(stuck)} of {len(d.courses)} seeds never learn, "
            f"and {never_hit} of them never reach the goal once. The seeds that learn reach "
            f"it first at episode {_median(firsts)} (median; latest {max(firsts, default=0)}); "
            f"the stuck seeds' policies collapse (entropy below {COLLAPSE:.0%} of a uniform "
            f"policy's {d.uniform_entropy:.2f} nats) at episode {_median(collapses)} (median; "
            f"earliest {min(collapses, default=0)}) and end near "
            f"{np.mean([c.final_entropy for c in stuck]):.2f} nats: with no success to "
            f"learn from, the update drives the policy to a near-deterministic one that "
            f"never swings up.")
    tried = [r for r in rates if r.p_holm is not None]
    helped = [r for r in tried if r.p_holm is not None and r.p_holm < plan.ALPHA]
    if tried:
        out.append(f"Of the {len(tried)} changes tried on 20 seeds, "
                   + (", ".join(f"{r.change} ({r.stuck} of {r.seeds} stuck; Fisher's p = "
                                f"{r.p:.2g}, {r.p_holm:.2g} after Holm's adjustment)"
                                for r in helped) if helped else "none")
                   + (" changes the share of stuck seeds beyond chance" if len(helped) == 1
                      else " change the share of stuck seeds beyond chance")
                   + " (Fisher's exact test against the unchanged run, Holm over the "
                     f"{len(tried)} tests).")
    runs, seeds, stuck_dqn = dqn
    if runs:
        out.append(f"No Dueling DQN seed is stuck by the same rule ({seeds:,} seeds in {runs} "
                   "runs)." if stuck_dqn == 0 else
                   f"{stuck_dqn} of {seeds:,} Dueling DQN seeds ({runs} runs) never learn by "
                   "the same rule.")
    return out


def baseline_light(store: RunStore, threshold: float = -100.0) -> BaselineLight | None:
    """Figure 6's two runs (:data:`FIGURE_RUNS`) in the fail rate's light, for
    :func:`baseline_in_light`; None without both runs. Computed once per store and
    ``threshold``."""
    def derive(store: RunStore) -> BaselineLight | None:
        (_, without), (_, with_b) = FIGURE_RUNS
        if without not in store.returns or with_b not in store.returns:
            return None
        sa, sb = never_learned(store, without), never_learned(store, with_b)
        p = fisher_p(int(sb.sum()), int(sb.size), int(sa.sum()), int(sa.size))
        ra, rb = store.seed_regrets(without)[~sa], store.seed_regrets(with_b)[~sb]
        if ra.size < 2 or rb.size < 2:
            return BaselineLight(int(sb.sum()), int(sb.size), int(sa.sum()), int(sa.size), p)
        ma, mb = store.matrix(without)[~sa], store.matrix(with_b)[~sb]
        w = min(100, ma.shape[1], mb.shape[1])
        return BaselineLight(int(sb.sum()), int(sb.size), int(sa.sum()), int(sa.size), p,
                             welch_interval(rb, ra), threshold, w,
                             tuple(int(t) for t in first_solved_episode(mb, threshold, w)),
                             tuple(int(t) for t in first_solved_episode(ma, threshold, w)))

    return store.derived(f"baseline_light:{threshold!r}", derive)


def _first_text(first: tuple[int, ...]) -> str:
    """'episode 39 (median of the 17 of 17 that get there)' from first episodes (-1: never)."""
    t = np.asarray(first)
    hit = t[t >= 0]
    return (f"episode {int(np.median(hit))} (median of the {hit.size} of {t.size} that get "
            f"there)" if hit.size else f"none of the {t.size} gets there")


def baseline_in_light(store: RunStore, threshold: float = -100.0) -> list[str]:
    """The original's "the baseline has lower regret / converges faster" on Acrobot-v1 read in
    the fail rate's light (:func:`baseline_light`): the share of seeds that never learn on
    each side (Fisher's exact test), then, among the seeds that learn, the regret (Welch's
    interval of the difference) and the first episode whose trailing 100-episode mean
    reaches ``threshold`` (medians). One sentence each; none without both runs."""
    b = baseline_light(store, threshold)
    if b is None:
        return []
    out = [f"Read in this light, the original's \u201cthe baseline has lower regret and "
           f"converges faster\u201d (Figure 6, Acrobot-v1) asks two things; first, does the "
           f"baseline leave fewer seeds stuck: {b.stuck_with} of {b.seeds_with} with it, "
           f"{b.stuck_without} of {b.seeds_without} without (Fisher's p {fmt_p(b.p)}), "
           + ("a difference beyond chance." if b.p < plan.ALPHA else "no difference shown.")]
    if b.diff is not None:
        side = ("lower" if b.diff.high < 0 else "higher" if b.diff.low > 0 else "neither lower "
                "nor higher, as far as these seeds show")
        out.append(f"Second, among the seeds that learn, the baseline's regret is {side} (with "
                   f"minus without: {interval_text(b.diff, fmt_regret)}, Welch); their first "
                   f"{b.window}-episode mean of {fmt_bar(b.threshold)} or better: "
                   f"{_first_text(b.first_with)} with the baseline, "
                   f"{_first_text(b.first_without)} without.")
    return out


def fail_rate_rows(rates: tuple[FailRate, ...]) -> pd.DataFrame:
    """One table row per variant: change, never learn (k of n, interval), p, learners' regret."""
    rows = []
    for r in rates:
        iv = r.interval
        reg = r.learner_regret
        rows.append({"Change (Figure 6 configuration)": r.change,
                     "Seeds that never learn": fmt_share_of(r.stuck, r.seeds, iv),
                     "p vs unchanged (Holm)": "–" if r.p is None else
                     f"{r.p:.2g} ({r.p_holm:.2g})",
                     "Regret of the seeds that learn": "–" if reg is None else
                     f"{reg.estimate:,.0f} [{reg.low:,.0f}, {reg.high:,.0f}]"})
    return pd.DataFrame(rows, columns=["Change (Figure 6 configuration)",
                                       "Seeds that never learn", "p vs unchanged (Holm)",
                                       "Regret of the seeds that learn"])


def entropy_plot(diagnoses: list[Diagnosis], height: float = 3.2) -> Any:
    """Entropy against episode, one panel per run: every seed thin, the learners' and the
    stuck seeds' means thick, in two colour-blind-safe hues; the learners' first successes
    as ticks on the axis. None when there is nothing to draw."""
    if not diagnoses:
        return None
    import matplotlib.pyplot as plt

    from rlstudy.plots import PALETTE

    learn_c, stuck_c = PALETTE[0], PALETTE[1]
    fig, axes = plt.subplots(1, len(diagnoses), figsize=(3.6 * len(diagnoses) + 0.4, height),
                             sharey=True, squeeze=False)
    for ax, d in zip(axes[0], diagnoses):
        learned = np.array([c.learned for c in d.courses])
        x = np.arange(d.entropy.shape[1]) + 1
        for mask, color, name in ((learned, learn_c, "seeds that learn"),
                                  (~learned, stuck_c, "seeds that never learn")):
            if not mask.any():
                continue
            ax.plot(x, d.entropy[mask].T, color=color, alpha=0.18, lw=0.6)
            ax.plot(x, d.entropy[mask].mean(axis=0), color=color, lw=2.0,
                    label=f"{name} ({int(mask.sum())})")
        firsts = [c.first_success + 1 for c in d.courses if c.learned and
                  c.first_success is not None]
        ax.plot(firsts, np.zeros(len(firsts)), "|", color=learn_c, ms=10,
                label="first success (seeds that learn)")
        ax.axhline(d.uniform_entropy, color="0.4", ls=":", lw=1)
        ax.set_title(d.label, fontsize=9)
        ax.set_xlabel("Episode")
    axes[0][0].set_ylabel("Policy entropy (nats)")
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=3, fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0.12, 1, 1))
    return fig


def entropy_caption(number: int, diagnoses: list[Diagnosis]) -> str:
    """The figure's caption (and alt text)."""
    n = ", ".join(f"{len(d.courses)}" for d in diagnoses)
    runs = "; ".join(d.label for d in diagnoses)
    return (f"Figure {number}: REINFORCE on Acrobot-v1, the policy's mean entropy over each "
            f"episode's states against episode ({runs}; {n} seeds). Thin "
            f"lines: each seed; thick: the mean of the seeds that learn and of those that "
            f"never learn; ticks on the axis: each learning seed's first success; dotted: a "
            f"uniform policy's entropy (log 3 nats).")
