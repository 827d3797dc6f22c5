"""The original report's layout as data: its Tables 1-8 and Figures 2-6, the episodes each
row ran, its sections, its solved criterion and its equations. No numbers of ours here.
"""

from __future__ import annotations

from dataclasses import dataclass


__all__ = ["TableSpec", "FigureSpec", "SEED_TABLES", "SEED_FIGURES", "seed_episodes",
           "SEED_SOLVED", "SECTIONS", "EQUATIONS"]


@dataclass(frozen=True)
class TableSpec:
    """One of the seed's hyper-parameter tables."""

    algorithm: str
    env: str
    variant: str  # "type 1" / "type 2" / "without baseline" / "with baseline"
    caption: str  # the seed's caption
    n_rows: int  # rows in the seed's table


@dataclass(frozen=True)
class FigureSpec:
    """One of the seed's learning-curve figures."""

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
