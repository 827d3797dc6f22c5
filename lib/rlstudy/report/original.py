"""The original report as data: its citation, its Tables 1-8 and Figures 2-6, the episodes
each row ran, its sections, its solved criterion, its equations and the defects of its code
(each with what we do instead). No numbers of ours here.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["CITATION", "Defect", "DEFECTS", "DEFECT_NAMES", "TableSpec", "FigureSpec",
           "SEED_TABLES", "SEED_FIGURES", "seed_episodes", "SEED_SOLVED", "SECTIONS", "EQUATIONS",
           "ALGORITHMS", "Inference", "INFERENCES",
           "Stated", "STATED", "STATED_WALL_TIME"]

#: The study's two algorithms (config name, the report's words), in the report's order.
ALGORITHMS = (("dqn", "Dueling DQN"), ("reinforce", "REINFORCE"))

#: The original report, as its title page gives it.
CITATION = ("S. B. Gadipudi and S. S. Ramanujam, \u201cCS6700: Reinforcement Learning, "
            "Programming Assignment 2\u201d (Dueling DQN and Monte-Carlo REINFORCE on CartPole-v1 "
            "and Acrobot-v1), course report, April 6, 2024")


@dataclass(frozen=True)
class Defect:
    """One defect of the original's code: what its listing does, what we do instead, and
    the config option that switches it back on (for the replica and the ablations)."""

    number: int
    name: str
    original: str
    ours: str
    option: str  # the config field = value that turns it on (appendix only)
    quote: str = ""  # the offending line of the original's listing, quoted short
    listing: str = ""  # where it stands: 'Listing 2'


DEFECTS: tuple[Defect, ...] = (
    Defect(1, "batch-wide aggregation",
           "the dueling head subtracts the mean (type 1) or max (type 2) of the advantages over "
           "the whole batch, so a state's Q-values depend on the other states sampled with it",
           "the mean or max is taken per state, over its actions",
           "aggregation_scope: batch",
           "self.q = self.value + self.advantage - self.advantage.mean()", "Listing 2"),
    Defect(2, "target sync by episode",
           "its text copies the target network every 20 steps, its code at every update of "
           "every 20th episode and never in between",
           "the target is copied every 20 gradient steps",
           "target_sync: seed_episodes",
           "if episode % 20 == 0: … target_param.data.copy_(param.data)", "Listing 3"),
    Defect(3, "time limit as termination",
           "the old gym API's one done flag ends the 500-step time limit like a failure, so the "
           "last step of a cut episode is scored as if nothing could follow it",
           "a cut episode's last step still adds the estimated value of what would follow; "
           "only a real termination adds nothing",
           "time_limit_as_termination: true",
           "next_state, reward, done, _ = env.step(action)", "Listing 4"),
    Defect(4, "an untrained, mis-scaled baseline",
           "the critic's loss is computed on a new tensor made from its outputs, so no gradient "
           "reaches the critic and it never learns; and its raw value is subtracted from "
           "standardised returns",
           "the critic learns by TD(0) as the text says, and the baseline is subtracted before "
           "standardising, detached in the actor's loss",
           "critic_trained: false, baseline_scale: raw",
           "value_list = torch.tensor(value_list, requires_grad = True) … "
           "-log_prob * (Gt - value)", "Listing 8"),
    Defect(5, "the same start state every episode",
           "the environment is reset with the same seed at every episode",
           "each environment is seeded once, at its first reset",
           "reset_seed_every_episode: true",
           "for episode in range(num_episodes): state = env.reset(seed = seed)",
           "Listing 9"),
    Defect(6, "weights built before seeding",
           "the REINFORCE networks are built before the seed is set, so their initial weights "
           "are not reproducible",
           "every network is built after seeding, from its seed alone",
           "(not an option: it only changes which initial weights a seed gets)",
           "self.policy = ReinforcePolicyT1(...) … torch.manual_seed(self.seed)", "Listing 6"),
    Defect(7, "totals over runs of different lengths",
           "Tables 5–8 compare total regret of 500- and 1000-episode rows",
           "regret per episode is shown beside the total, and rows of different lengths are "
           "compared over their common episodes",
           "(the report's, not a run's)"),
)

#: Defect number -> its short name, e.g. 2 -> "target sync by episode".
DEFECT_NAMES: dict[int, str] = {d.number: d.name for d in DEFECTS}


@dataclass(frozen=True)
class TableSpec:
    """One of the original's hyper-parameter tables."""

    algorithm: str
    env: str
    variant: str  # "type 1" / "type 2" / "without baseline" / "with baseline"
    caption: str  # the seed's caption
    n_rows: int  # rows in the seed's table


@dataclass(frozen=True)
class FigureSpec:
    """One of the original's learning-curve figures."""

    algorithm: str
    env: str
    caption: str  # the seed's caption, without the seed count
    default_rows: tuple[tuple[int, int], ...] = ()  # (table, row) runs if no run names it


SEED_TABLES: dict[int, TableSpec] = {
    1: TableSpec("dqn", "CartPole-v1", "type 1", "Configurations for Type 1 on CartPole", 4),
    2: TableSpec("dqn", "CartPole-v1", "type 2", "Configurations for Type 2 on CartPole", 4),
    3: TableSpec("dqn", "Acrobot-v1", "type 1", "Configurations for Type 1 on Acrobot", 3),
    4: TableSpec("dqn", "Acrobot-v1", "type 2", "Configurations for Type 2 on Acrobot", 3),
    5: TableSpec("reinforce", "CartPole-v1", "without baseline",
                 "Configurations for the without-baseline variant on CartPole", 2),
    6: TableSpec("reinforce", "CartPole-v1", "with baseline",
                 "Configurations for the with-baseline variant on CartPole", 5),
    7: TableSpec("reinforce", "Acrobot-v1", "without baseline",
                 "Configurations for the without-baseline variant on Acrobot", 2),
    8: TableSpec("reinforce", "Acrobot-v1", "with baseline",
                 "Configurations for the with-baseline variant on Acrobot", 4),
}


SEED_FIGURES: dict[int, FigureSpec] = {
    2: FigureSpec("dqn", "CartPole-v1", "Episodic return against episode for both types on "
                  "CartPole-v1, Dueling DQN", ((1, 1), (2, 1))),
    3: FigureSpec("dqn", "Acrobot-v1", "Episodic return against episode for both types on "
                  "Acrobot-v1, Dueling DQN", ((3, 1), (4, 1))),
    4: FigureSpec("dqn", "Acrobot-v1", "Episodic return against episode for both types on "
                  "Acrobot-v1, Dueling DQN, with more seeds"),
    5: FigureSpec("reinforce", "CartPole-v1", "Episodic return against episode for both "
                  "variants on CartPole-v1, REINFORCE", ((5, 2), (6, 5))),
    6: FigureSpec("reinforce", "Acrobot-v1", "Episodic return against episode for both "
                  "variants on Acrobot-v1, REINFORCE", ((7, 2), (8, 4))),
}


def seed_episodes(table: int, row: int) -> int:
    """Episodes the seed ran for one of its table rows: DQN CartPole 500, DQN Acrobot 1000;
    REINFORCE 500 for the last row of each table, 1000 for the others."""
    spec = SEED_TABLES[table]
    if spec.algorithm == "dqn":
        return 500 if spec.env == "CartPole-v1" else 1000
    return 500 if row == spec.n_rows else 1000


#: The seed's own "solved" criterion on the mean of the last 100 episodes (its CartPole
#: text uses 195, the old CartPole-v0 bar); gymnasium's (475 / -100) is reported beside it.
SEED_SOLVED: dict[str, float] = {"CartPole-v1": 195.0, "Acrobot-v1": -100.0}


# the seed's order: (section title, algorithm, env, tables, figures)
SECTIONS: list[tuple[str, str, str, tuple[int, ...], tuple[int, ...]]] = [
    ("Dueling DQN on CartPole-v1", "dqn", "CartPole-v1", (1, 2), (2,)),
    ("Dueling DQN on Acrobot-v1", "dqn", "Acrobot-v1", (3, 4), (3, 4)),
    ("REINFORCE on CartPole-v1", "reinforce", "CartPole-v1", (5, 6), (5,)),
    ("REINFORCE on Acrobot-v1", "reinforce", "Acrobot-v1", (7, 8), (6,)),
]


EQUATIONS = {
    ("dqn", "mean"): ("Type 1 (mean)", r"Q(s,a) = V(s) + \left(A(s,a) - \frac{1}{|\mathcal{A}|}"
                      r"\sum_{a'}\, A(s,a')\right)"),
    ("dqn", "max"): ("Type 2 (max)", r"Q(s,a) = V(s) + \left(A(s,a) - \max_{a'}\, A(s,a')\right)"),
    ("reinforce", False): ("Without baseline", r"\theta \leftarrow \theta + \alpha\, G_t\, "
                           r"\nabla_\theta \ln \pi(A_t \mid S_t, \theta)"),
    ("reinforce", True): ("With baseline", r"\theta \leftarrow \theta + \alpha\, (G_t - "
                          r"V(S_t; \phi))\, \nabla_\theta \ln \pi(A_t \mid S_t, \theta)"),
}


@dataclass(frozen=True)
class Stated:
    """The values the original states in words (read off its figures), by what they are
    about; a check reads them by name, so a misspelt one fails at once."""

    dqn_cartpole_return: float = 250.0  # "converge to ... approximately 250"
    dqn_acrobot_converged_by: float = 600.0  # "around 600 episodes"
    reinforce_cartpole_return: float = 500.0  # "almost 500"
    with_baseline_reaches_100_by: float = 200.0  # Acrobot: "around 200 episodes"
    without_baseline_reaches_100_by: float = 400.0  # Acrobot: "around 400"


#: The values the original's text states, which the checks test.
STATED = Stated()
#: Its stated wall time per training run, per part ("about 20 minutes for both types").
STATED_WALL_TIME: dict[str, str] = {
    "dqn-cartpole": "about 20 min each", "dqn-acrobot": "30–40 min each",
    "reinforce-cartpole": "2.6 vs 1.2 min", "reinforce-acrobot": "1.2 vs 1 min"}


@dataclass(frozen=True)
class Inference:
    """One sentence of the original's inferences (its sections 1.3 and 2.3, and the tuning
    remarks of its method), paraphrased, with the ids of the checks that test it, or why
    none does."""

    section: str  # as in SECTIONS, e.g. "Dueling DQN on CartPole-v1"
    words: str
    checks: tuple[str, ...] = ()  # claim ids (rlstudy.report.checks)
    untested: str = ""  # why no check covers it (empty when checks do)


_DC, _DA = "Dueling DQN on CartPole-v1", "Dueling DQN on Acrobot-v1"
_RC, _RA = "REINFORCE on CartPole-v1", "REINFORCE on Acrobot-v1"
_MECHANISM = "a stated mechanism: no run isolates it (its consequence is checked above)"
#: why "more seeds give smoother curves" gets a note, not a verdict
BY_CONSTRUCTION = ("true by construction (the mean of n seeds varies as 1/√n of one seed's, "
                   "whatever the algorithm): a note with its numbers beside the claims, not "
                   "a verdict")

#: Every inference of the original and what covers it, in the original's order.
INFERENCES: tuple[Inference, ...] = (
    Inference(_DC, "Target copied every 20 steps beat Polyak averaging (its method).",
              untested="no Polyak-averaging run: the original gives no rate to run it at"),
    Inference(_DC, "A batch size of 64 worked best (its method).",
              untested="no run at another batch size: the original names none it tried"),
    Inference(_DC, "In general softmax does better than ε-greedy, with some exceptions.",
              ("dqn-cartpole/softmax-general",)),
    Inference(_DC, "Both types' learning curves vary nearly the same.",
              ("dqn-cartpole/spread-same",)),
    Inference(_DC, "Type 1 converges sooner than type 2.", ("dqn-cartpole/type1-sooner",)),
    Inference(_DC, "Both types converge to about 250 and so solve CartPole (above 195).",
              ("dqn-cartpole/about-250", "dqn-cartpole/solved")),
    Inference(_DC, "Type 1 does slightly better than type 2 (Figure 2, Tables 1 and 2).",
              ("dqn-cartpole/type1-lower", "dqn-cartpole/type1-rows")),
    Inference(_DC, "Because subtracting the mean advantage removes a common bias.",
              untested=_MECHANISM),
    Inference(_DC, "A training run takes about 20 minutes for either type.",
              ("dqn-cartpole/wall-time",)),
    Inference(_DC, "More seeds give smoother learning curves.",
              untested=BY_CONSTRUCTION),
    Inference(_DA, "In general softmax does better than ε-greedy, with some exceptions.",
              ("dqn-acrobot/softmax-general",)),
    Inference(_DA, "The variances of the learning curves are similar.",
              ("dqn-acrobot/spread-same",)),
    Inference(_DA, "Type 1 does slightly better than type 2 (Tables 3 and 4).",
              ("dqn-acrobot/type1-lower", "dqn-acrobot/type1-rows")),
    Inference(_DA, "As expected: type 1 removes bias, type 2 may over- or underestimate.",
              untested=_MECHANISM),
    Inference(_DA, "Both types take around 600 episodes to converge.",
              ("dqn-acrobot/converge-600",)),
    Inference(_DA, "A training run takes 30–40 minutes for either type.",
              ("dqn-acrobot/wall-time",)),
    Inference(_DA, "Averaging 10 seeds instead of 5 slightly smooths the curve (Figure 4).",
              untested=BY_CONSTRUCTION),
    Inference(_RC, "The 32-neuron rows converge so fast that 500 episodes suffice.",
              ("reinforce-cartpole/short-rows",)),
    Inference(_RC, "The lowest-regret row's critic rate is below its policy rate.",
              ("reinforce-cartpole/best-row",)),
    Inference(_RC, "The baseline variant's curves vary much less (Figure 5).",
              ("reinforce-cartpole/baseline-spread",)),
    Inference(_RC, "Because a baseline lowers the variance of the policy gradient.",
              untested=_MECHANISM),
    Inference(_RC, "The baseline variant converges faster and has lower regret.",
              ("reinforce-cartpole/baseline-sooner", "reinforce-cartpole/baseline-lower",
               "reinforce-cartpole/baseline-matched")),
    Inference(_RC, "Both converge to almost 500 and so solve CartPole (above 195).",
              ("reinforce-cartpole/about-500", "reinforce-cartpole/solved")),
    Inference(_RC, "A run takes 1.2 min without baseline, 2.6 min with it.",
              ("reinforce-cartpole/wall-time",)),
    Inference(_RC, "Because the baseline variant has more parameters (a critic).",
              untested=_MECHANISM),
    Inference(_RC, "More seeds give smoother learning curves.", untested=BY_CONSTRUCTION),
    Inference(_RA, "The 32-neuron rows converge so fast that 500 episodes suffice.",
              ("reinforce-acrobot/short-rows",)),
    Inference(_RA, "The lowest-regret row's critic rate equals its policy rate.",
              ("reinforce-acrobot/best-row",)),
    Inference(_RA, "The baseline variant's curves vary much less (Figure 6).",
              ("reinforce-acrobot/baseline-spread",)),
    Inference(_RA, "The baseline converges much faster and has lower regret: −100 by episode "
              "200, against 400 without.",
              ("reinforce-acrobot/baseline-sooner", "reinforce-acrobot/baseline-lower",
               "reinforce-acrobot/baseline-matched", "reinforce-acrobot/reach-200",
               "reinforce-acrobot/reach-400")),
    Inference(_RA, "Both converge to around −100 in 500 episodes and so solve Acrobot.",
              ("reinforce-acrobot/solved",)),
    Inference(_RA, "A run takes 1 min without baseline, 1.2 min with it; more parameters.",
              ("reinforce-acrobot/wall-time",)),
    Inference(_RA, "More seeds give smoother learning curves.", untested=BY_CONSTRUCTION),
)
