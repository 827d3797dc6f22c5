"""The ablations as data: which runs each compares, per env, and with what (the runs live
under params/ablations/ beside the runs they change). :mod:`rlstudy.report.ablations`
analyses them; the numbering of the report's tables and figures follows this list.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from rlstudy.report.tables import REPLICA

__all__ = ["Variant", "Group", "Ablation", "ABLATIONS", "MATCHED_BASELINE", "ablation_runs",
           "reference"]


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


#: env -> (with-baseline run, the same run without a baseline at the same policy step size):
#: the critic ablation's pair that the claim "the baseline has lower regret, at the same
#: step size" reads (checks.check_claims' ``matched``)
MATCHED_BASELINE: dict[str, tuple[str, str]] = {
    "CartPole-v1": (_RF_CP, f"{_A}/critic/cartpole-none"),
    "Acrobot-v1": (_RF_AC, f"{_A}/critic/acrobot-none")}


def ablation_runs() -> set[str]:
    """Every run id an ablation reads (its variants and the original's rows it quotes)."""
    runs = {v.run for a in ABLATIONS for g in a.groups for v in g.variants}
    return runs | {g.published_row for a in ABLATIONS for g in a.groups if g.published_row}


def reference(g: Group, v: Variant) -> Variant | None:
    """The variant ``v`` is compared with (None for the default and other references)."""
    if v is g.variants[0] or v.against is None:
        return None
    label = v.against or g.variants[0].label
    return next(r for r in g.variants if r.label == label)
