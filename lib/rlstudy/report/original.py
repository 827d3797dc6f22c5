"""The original report as data: its citation, its Tables 1-8 and Figures 2-6, the episodes
each row ran, its sections, its solved criterion, its equations and the defects of its code
(each with what we do instead). No numbers of ours here.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["CITATION", "Defect", "DEFECTS", "DEFECT_NAMES", "TableSpec", "FigureSpec",
           "SEED_TABLES", "SEED_FIGURES", "seed_episodes", "SEED_SOLVED", "SECTIONS", "EQUATIONS",
           "ALGORITHMS"]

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


DEFECTS: tuple[Defect, ...] = (
    Defect(1, "batch-wide aggregation",
           "the dueling head subtracts the mean (type 1) or max (type 2) of the advantages over "
           "the whole batch, so a state's Q-values depend on the other states sampled with it",
           "the mean or max is taken per state, over its actions",
           "aggregation_scope: batch"),
    Defect(2, "target sync by episode",
           "its text copies the target network every 20 steps, its code at every update of "
           "every 20th episode and never in between",
           "the target is copied every 20 gradient steps",
           "target_sync: seed_episodes"),
    Defect(3, "time limit as termination",
           "the old gym API's one done flag ends the 500-step time limit like a failure, so the "
           "last step of a cut episode does not bootstrap",
           "a cut episode bootstraps; only a real termination stops it",
           "time_limit_as_termination: true"),
    Defect(4, "an untrained, mis-scaled baseline",
           "the critic's loss is computed on a new tensor made from its outputs, so no gradient "
           "reaches the critic and it never learns; and its raw value is subtracted from "
           "standardised returns",
           "the critic learns by TD(0) as the text says, and the baseline is subtracted before "
           "standardising, detached in the actor's loss",
           "critic_trained: false, baseline_scale: raw"),
    Defect(5, "the same start state every episode",
           "the environment is reset with the same seed at every episode",
           "each environment is seeded once, at its first reset",
           "reset_seed_every_episode: true"),
    Defect(6, "weights built before seeding",
           "the REINFORCE networks are built before the seed is set, so their initial weights "
           "are not reproducible",
           "every network is built after seeding, from its seed alone",
           "(not an option: it only changes which initial weights a seed gets)"),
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
