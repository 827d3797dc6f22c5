"""Pure metrics over returns: arrays shaped (seeds, episodes) or the tidy returns frame."""

from __future__ import annotations

import numpy as np
import pandas as pd

__all__ = ["returns_matrix", "regret", "regret_per_episode", "mean_std",
           "first_solved_episode", "rolling_mean", "evaluation_means", "NEVER_LEARNED_WINDOW",
           "NEVER_LEARNED_RISE", "never_learned"]


def returns_matrix(returns: pd.DataFrame) -> tuple[np.ndarray, np.ndarray]:
    """Tidy returns (seed, episode, return) -> (seeds[S], matrix[S, E]) sorted by seed, episode."""
    wide = returns.pivot(index="seed", columns="episode", values="return").sort_index()
    if wide.isna().any().any():
        raise ValueError("returns are ragged: every seed needs the same episodes")
    return wide.index.to_numpy(), wide.to_numpy(dtype=np.float64)


def regret(returns: pd.DataFrame, optimal: float) -> pd.Series:
    """Per-seed regret: sum over episodes of (optimal - return). A Series indexed by seed."""
    out = (optimal - returns["return"]).groupby(returns["seed"]).sum()
    out.name = "regret"
    return out.astype(float)


def regret_per_episode(returns: pd.DataFrame, optimal: float) -> pd.Series:
    """Per-seed regret divided by that seed's number of episodes (comparable across budgets)."""
    n = returns.groupby("seed")["episode"].count()
    out = regret(returns, optimal) / n
    out.name = "regret_per_episode"
    return out


def evaluation_means(evaluation: pd.DataFrame) -> pd.Series:
    """Per-seed mean return over the evaluation episodes (evaluation.csv rows: seed,
    eval_episode, return, length). A Series indexed by seed."""
    return evaluation.groupby("seed")["return"].mean()


def mean_std(values: pd.Series | np.ndarray) -> tuple[float, float]:
    """(mean, sample std with ddof=1; 0.0 for one value) over seeds."""
    v = np.asarray(values, np.float64)
    return float(v.mean()), float(v.std(ddof=1)) if v.size > 1 else 0.0


def rolling_mean(matrix: np.ndarray, window: int = 100) -> np.ndarray:
    """Trailing mean over the last ``window`` episodes (fewer at the start): [S, E] -> [S, E]."""
    c = np.cumsum(np.asarray(matrix, np.float64), axis=-1)
    c = np.concatenate([np.zeros(c.shape[:-1] + (1,)), c], axis=-1)
    idx = np.arange(1, c.shape[-1])
    lo = np.maximum(idx - window, 0)
    return (c[..., idx] - c[..., lo]) / (idx - lo)


def first_solved_episode(matrix: np.ndarray, threshold: float, window: int = 100) -> np.ndarray:
    """Per seed, the first episode (0-based) at which the mean of the last ``window`` full
    episodes reaches ``threshold``; -1 if never. matrix[S, E] -> [S] int."""
    m = np.atleast_2d(np.asarray(matrix, np.float64))
    out = np.full(m.shape[0], -1, np.int64)
    if m.shape[1] < window:
        return out
    c = np.cumsum(np.concatenate([np.zeros((m.shape[0], 1)), m], axis=1), axis=1)
    means = (c[:, window:] - c[:, :-window]) / window  # mean of episodes [e-window+1, e]
    hit = means >= threshold
    any_hit = hit.any(axis=1)
    out[any_hit] = hit[any_hit].argmax(axis=1) + window - 1
    return out


#: "never learns": no trailing window of this many episodes ...
NEVER_LEARNED_WINDOW = 20
#: ... has a mean return this fraction of the return range above the worst return
NEVER_LEARNED_RISE = 0.05


def never_learned(matrix: np.ndarray, worst: float, best: float,
                  window: int = NEVER_LEARNED_WINDOW, rise: float = NEVER_LEARNED_RISE
                  ) -> np.ndarray:
    """The study's never-learn rule, per seed: True when no trailing ``window``-episode mean
    return ever rises more than ``rise`` of the return range (``best - worst``) above
    ``worst``: matrix[S, E] -> [S] bool (a shorter run uses all its episodes as the window)."""
    m = np.atleast_2d(np.asarray(matrix, np.float64))
    w = max(1, min(window, m.shape[1]))
    c = np.cumsum(np.concatenate([np.zeros((m.shape[0], 1)), m], axis=1), axis=1)
    top = ((c[:, w:] - c[:, :-w]) / w).max(axis=1)
    return top <= worst + rise * (best - worst)
