"""The original's claims as data: one spec per claim, in one place. A spec names the claim
(its slug; its id is ``<algorithm>-<env>/<slug>`` in each section it is checked in), the
original's words and where it says them, what each code's check reads, the quantity, the
test, the margin and the direction the words give. The checks (:mod:`rlstudy.report.checks`)
build each claim's text from its spec and claims.csv writes these fields beside the results:
no claim is found by matching its words. Adding a claim is one entry here and its builder in
``checks``. No torch here.

Templates take the section's facts: ``{fig}`` (its figure), ``{tables}`` ("1, 2"),
``{table_b}`` (its second table), ``{seeds}`` (", 10 seeds" where the check reads a wider run
than the figure's rows), ``{env}``, ``{bar}`` (the original's solved bar), ``{about}``
(a value the original reads off a figure), ``{label}`` (a variant), ``{relation}``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

__all__ = ["ClaimSpec", "SPECS", "spec", "claim_text", "spec_of_id"]

_DQN = ("Dueling DQN on CartPole-v1", "Dueling DQN on Acrobot-v1")
_RF = ("REINFORCE on CartPole-v1", "REINFORCE on Acrobot-v1")
_REGRESSION = "regression of log regret over the rows (cell means, HC2), TOST ±10%"


@dataclass(frozen=True)
class ClaimSpec:
    """One claim of the original. ``words`` and ``where`` are templates (module docstring);
    ``direction``: what the words claim, which sets the outcome that supports them."""

    slug: str
    sections: tuple[str, ...]
    words: str
    where: str  # '' for a claim the original makes in its text without a table or figure
    reads: str  # the runs each code's check reads (the same seeds on both codes)
    quantity: str
    test: str
    margin: str
    direction: str


SPECS: tuple[ClaimSpec, ...] = (
    ClaimSpec("softmax-general", _DQN,
              "In general softmax has lower regret than epsilon-greedy", "Tables {tables}",
              "the tables' softmax and epsilon-greedy rows at matched learning rates",
              "softmax / epsilon-greedy regret, ratio of geometric means", _REGRESSION, "±10%",
              "lower"),
    ClaimSpec("spread-same", _DQN, "Both types vary about equally across seeds",
              "Figure {fig}{seeds}", "the figure's widest runs",
              "ratio of the ±1 std band widths", "seed bootstrap, TOST", "±25%", "about the same"),
    ClaimSpec("type1-sooner", _DQN[:1], "Type 1 converges sooner than type 2", "Figure {fig}",
              "the figure's widest runs", "first episode of a 100-episode mean at the bar",
              "log-rank (censored at the run's length)", "–", "sooner"),
    ClaimSpec("about-250", _DQN[:1],
              "Both types converge to an episodic return of about {about}", "Figure 2",
              "the figure's widest runs", "mean return over the last 100 episodes",
              "t-test, TOST", "±25%", "about"),
    ClaimSpec("solved", _DQN[:1] + _RF,
              "Both {kinds} solve {env}: a last-100 mean return above {bar}",
              "Figure {fig}{seeds}", "the figure's widest runs",
              "mean return over the last 100 episodes (the fraction of seeds at the bar on a "
              "mixture)", "t-test (Wilson on a mixture)", "the original's bar", "at least"),
    ClaimSpec("converge-600", _DQN[1:], "Both types converge after about {about} episodes",
              "Figure {fig}{seeds}", "the figure's widest runs",
              "episode where the 100-episode mean reaches its final level", "t-test, TOST",
              "±25%", "about"),
    ClaimSpec("type1-lower", _DQN, "Type 1 has slightly lower regret than type 2",
              "Figure {fig}'s configuration{seeds}", "the figure's widest runs",
              "difference of mean regret", "Welch t-test, TOST (permutation on a mixture)",
              "±10%", "slightly lower"),
    ClaimSpec("type1-rows", _DQN, "Type 1 has slightly lower regret than type 2 row for row",
              "Tables {tables}", "the rows shared by the two tables",
              "type 1 / type 2 regret, ratio of geometric means", _REGRESSION, "±10%",
              "slightly lower"),
    ClaimSpec("wall-time", _DQN, "Both types take about the same wall time", "",
              "isolated timings of the figure's widest runs' first episodes",
              "ratio of wall time per environment step", "paired t-test of log times, TOST",
              "±25%", "about the same"),
    ClaimSpec("short-rows", _RF,
              "The 32-neuron rows, run for fewer episodes, have the lowest regret per episode",
              "Tables {tables}", "the tables' rows, the shortest against the longer",
              "short / longer rows' regret, ratio of geometric means", _REGRESSION, "±10%",
              "lower"),
    ClaimSpec("best-row", _RF[:1],
              "The lowest-regret with-baseline row has a critic learning rate {relation} the "
              "policy's", "Table {table_b}",
              "fresh seeds of the best row and its rival, not those that picked them",
              "difference of mean regret", "Welch t-test, TOST (permutation on a mixture)",
              "±10%", "critic rate lower than the policy's"),
    ClaimSpec("best-row", _RF[1:],
              "The lowest-regret with-baseline row has a critic learning rate {relation} the "
              "policy's", "Table {table_b}",
              "fresh seeds of the best row and its rival, not those that picked them",
              "difference of mean regret", "Welch t-test, TOST (permutation on a mixture)",
              "±10%", "critic rate equal to the policy's"),
    ClaimSpec("baseline-spread", _RF,
              "The baseline variant's learning curves vary much less across seeds",
              "Figure {fig}{seeds}", "the figure's widest runs",
              "ratio of the ±1 std band widths", "seed bootstrap, against 0.75",
              "at least 25% narrower", "much lower"),
    ClaimSpec("baseline-sooner", _RF, "The baseline variant converges faster",
              "Figure {fig}{seeds}", "the figure's widest runs",
              "first episode of a 100-episode mean at the bar",
              "log-rank (censored at the run's length)", "–", "sooner"),
    ClaimSpec("reach-200", _RF[1:], "{label} reaches a return of −100 by about episode {about}",
              "Figure 6{seeds}", "the figure's widest run with the baseline",
              "median first episode of a 20-episode mean at −100 (Kaplan–Meier)",
              "Kaplan–Meier interval", "±25%", "about"),
    ClaimSpec("reach-400", _RF[1:], "{label} reaches a return of −100 by about episode {about}",
              "Figure 6{seeds}", "the figure's widest run without the baseline",
              "median first episode of a 20-episode mean at −100 (Kaplan–Meier)",
              "Kaplan–Meier interval", "±25%", "about"),
    ClaimSpec("baseline-lower", _RF, "The baseline variant has lower regret",
              "Figure {fig}{seeds}", "the figure's widest runs", "difference of mean regret",
              "Welch t-test, TOST (permutation on a mixture)", "±10%", "lower"),
    ClaimSpec("baseline-matched", _RF,
              "The baseline variant has lower regret, at the same policy step size",
              "Figure {fig}'s setting, ablation",
              "the ablation's runs without the baseline at the baseline's step size",
              "difference of mean regret", "Welch t-test, TOST (permutation on a mixture)",
              "±10%", "lower"),
    ClaimSpec("about-500", _RF[:1],
              "Both variants converge to an episodic return of almost {about}",
              "Figure {fig}{seeds}", "the figure's widest runs",
              "mean return over the last 100 episodes", "t-test (Wilson on a mixture), one-sided",
              "at least gymnasium's solved bar, 475", "at least"),
    ClaimSpec("wall-time", _RF, "The baseline variant takes longer to train (it also trains "
              "a critic)", "",
              "isolated timings of the figure's widest runs' first episodes",
              "ratio of wall time per environment step", "paired t-test of log times, TOST",
              "±10%", "longer"),
    ClaimSpec("smoother", (_DQN[1],) + _RF,
              "Averaging over more seeds gives a smoother learning curve", "{smoother}",
              "the figure's 5-seed runs against its wider runs",
              "roughness of the mean curve against random seed subsets", "none (a note)", "–",
              "true by construction"),
)


def _prefix(section: str) -> str:
    """'Dueling DQN on CartPole-v1' -> 'dqn-cartpole/'."""
    algo = "dqn" if section.startswith("Dueling DQN") else "reinforce"
    return f"{algo}-{section.rsplit(' on ', 1)[1].split('-')[0].lower()}/"


def spec(slug: str, section: str) -> ClaimSpec:
    """The spec of claim ``slug`` as checked in ``section`` (KeyError when there is none)."""
    for s in SPECS:
        if s.slug == slug and section in s.sections:
            return s
    raise KeyError(f"no claim spec '{slug}' for {section}")


def spec_of_id(claim_id: str, section: str) -> ClaimSpec:
    """The spec of a claim id ('dqn-cartpole/type1-lower') in its section."""
    return spec(claim_id.split("/", 1)[1], section)


def claim_text(s: ClaimSpec, **facts: Any) -> str:
    """The claim's sentence: its words, then where the original says it in parentheses."""
    words = s.words.format(**facts)
    where = s.where.format(**facts)
    return f"{words[:1].upper()}{words[1:]}" + (f" ({where})." if where else ".")


def claim_id(s: ClaimSpec, section: str) -> str:
    """The claim's id in one section: '<algorithm>-<env>/<slug>'."""
    return _prefix(section) + s.slug
