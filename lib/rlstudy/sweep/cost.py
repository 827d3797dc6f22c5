"""The cost model: a run's rough seconds, so that the sweep can start the longest first.

Model. With S the run's number of seeds::

    cost = episodes * per_episode[algorithm, env] * (S / 5) ** seeds_exponent[algorithm]
                    * variant_factor[variant, algorithm, env]

``per_episode`` is the seconds per episode of a 5-seed stack (the table rows' seed count). A
variant's factor (1 for the study's own runs and for a combination without timings) stands
for how its config changes episode lengths: the replica's DQN Acrobot episodes average
220-250 steps against the corrected epsilon-greedy rows' ~90 (its agents learn to swing up
later), its DQN CartPole episodes 110-180 against 240-410 (its agents balance for less
long). The seeds exponent is fitted per algorithm: REINFORCE's stack amortises its
per-episode overhead over the seeds (below 1); DQN's rests on Figure 4's two 10-seed runs
alone, the only DQN runs with other than 5 seeds, so it also takes in that softmax learns
Acrobot more slowly than the 5-seed rows' epsilon-greedy (157k steps per seed against 87k)
and the load the machine was under then: a scheduling fit, not a scaling law. Ablations are
study runs to the model (their single defects move their times both ways).

Fit. :func:`fit_cost_model` is a least-squares fit of ``log(wall time / episodes)`` on
indicators of (algorithm, env) and of (variant, algorithm, env) and on ``log(S / 5)`` per
algorithm, over the trained runs (a derived run has no time of its own). :data:`COST_MODEL`
is that fit to the 86 trained runs of the full profile committed in December 2026 (2-core
Xeon, two workers, while another job loaded the machine), rounded to 3 digits: measured /
estimated lies in [0.49, 2.15] (worst: a DQN CartPole ablation), its distance from 1 has
median 14% and worst 115% (the model before, with no variant term and S**0.9 for both
algorithms: median 24%, worst 187%, the replica's DQN Acrobot rows and Figure 4's runs
2.1-2.9x their estimate). ``tests/test_sweep.py`` re-fits the model to the committed runs,
so it cannot drift from them unnoticed.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from rlstudy.config import Config

__all__ = ["REFERENCE_SEEDS", "Timing", "CostModel", "COST_MODEL", "estimate_cost",
           "fit_cost_model"]

#: The seed count at which ``per_episode`` is given (every table row trains 5 seeds).
REFERENCE_SEEDS = 5


@dataclass(frozen=True)
class Timing:
    """One trained run's measured wall time (meta.json's ``wall_time_s``) with its config
    and its variant (None: the study itself)."""

    cfg: Config
    variant: str | None
    wall_s: float


@dataclass(frozen=True)
class CostModel:
    """The model's coefficients (see the module docstring)."""

    per_episode: dict[tuple[str, str], float]  # (algorithm, env) -> s per episode at 5 seeds
    seeds_exponent: dict[str, float]  # algorithm -> exponent of S / 5 (1 when absent)
    variant_factor: dict[tuple[str, str, str], float]  # (variant, algorithm, env) -> factor

    def estimate(self, cfg: Config | None, variant: str | None = None) -> float:
        """Rough seconds of a run (0 for a file that does not load); an (algorithm, env)
        without timings costs as much per episode as the dearest one with."""
        if cfg is None:
            return 0.0
        per_episode = self.per_episode.get((cfg.algorithm, cfg.env),
                                           max(self.per_episode.values(), default=1.0))
        seeds = (len(cfg.seeds) / REFERENCE_SEEDS) ** self.seeds_exponent.get(cfg.algorithm, 1.0)
        factor = 1.0 if variant is None else \
            self.variant_factor.get((variant, cfg.algorithm, cfg.env), 1.0)
        return cfg.episodes * per_episode * seeds * factor


#: Fitted by :func:`fit_cost_model` to the committed full-profile runs (module docstring).
COST_MODEL = CostModel(
    per_episode={("dqn", "CartPole-v1"): 0.915, ("dqn", "Acrobot-v1"): 0.291,
                 ("reinforce", "CartPole-v1"): 0.0271, ("reinforce", "Acrobot-v1"): 0.0836},
    seeds_exponent={"dqn": 2.13, "reinforce": 0.821},
    variant_factor={("replica", "dqn", "CartPole-v1"): 0.618,
                    ("replica", "dqn", "Acrobot-v1"): 2.44,
                    ("replica", "reinforce", "CartPole-v1"): 0.975,
                    ("replica", "reinforce", "Acrobot-v1"): 0.712})


def estimate_cost(cfg: Config | None, variant: str | None = None) -> float:
    """Rough seconds of a run under :data:`COST_MODEL` (0 for a file that does not load)."""
    return COST_MODEL.estimate(cfg, variant)


def fit_cost_model(timings: Iterable[Timing]) -> CostModel:
    """The least-squares fit of the model on ``log(wall_s / episodes)`` (module docstring).

    An algorithm whose runs all train 5 seeds keeps the exponent 1 (the fit is of its
    departure from 1, and the minimum-norm solution leaves an unseen term at 0).
    """
    timings = [t for t in timings if t.wall_s > 0]
    if not timings:
        raise ValueError("no timings to fit")
    kinds = sorted({(t.cfg.algorithm, t.cfg.env) for t in timings})
    algorithms = sorted({t.cfg.algorithm for t in timings})
    variants = sorted({(t.variant, t.cfg.algorithm, t.cfg.env) for t in timings
                       if t.variant is not None})
    x = np.zeros((len(timings), len(kinds) + len(algorithms) + len(variants)))
    y = np.zeros(len(timings))
    for i, t in enumerate(timings):
        log_s = math.log(len(t.cfg.seeds) / REFERENCE_SEEDS)
        x[i, kinds.index((t.cfg.algorithm, t.cfg.env))] = 1.0
        x[i, len(kinds) + algorithms.index(t.cfg.algorithm)] = log_s
        if t.variant is not None:
            x[i, len(kinds) + len(algorithms) +
              variants.index((t.variant, t.cfg.algorithm, t.cfg.env))] = 1.0
        y[i] = math.log(t.wall_s / t.cfg.episodes) - log_s  # the fit is of exponent - 1
    w = np.linalg.lstsq(x, y, rcond=None)[0]
    return CostModel(
        per_episode={k: math.exp(float(w[i])) for i, k in enumerate(kinds)},
        seeds_exponent={a: 1.0 + float(w[len(kinds) + i]) for i, a in enumerate(algorithms)},
        variant_factor={v: math.exp(float(w[len(kinds) + len(algorithms) + i]))
                        for i, v in enumerate(variants)})
