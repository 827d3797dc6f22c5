"""What every training loop shares: its result (:class:`Trained`), the named random streams and
the progress bar.

A loop is ``train(cfg, device, progress) -> Trained`` (named by its registry entry,
:mod:`rlstudy.algorithms`): it trains every seed of ``cfg`` at once, and seed k's numbers
depend on (config, seed k) only.
"""

from __future__ import annotations

from typing import Any, NamedTuple

__all__ = ["Trained", "BASE_COLUMNS", "ACTION_STREAM", "REPLAY_STREAM", "EVAL_STREAM",
           "EpisodeProgress"]

#: Named random streams (a seed's Generator per stream, see rlstudy.exploration).
ACTION_STREAM, REPLAY_STREAM, EVAL_STREAM = 1, 2, 3

#: The columns every loop's records start with (one record per seed and episode).
BASE_COLUMNS = ("seed", "episode", "return", "length", "terminated")


class Trained(NamedTuple):
    """A loop's output: records[i] = (seed, episode, return, length, terminated, *extra)."""

    records: list[tuple[Any, ...]]
    seed_steps: int
    final: dict[int, Any]  # seed -> its trained one-seed network (acts in evaluation)
    extra_columns: tuple[str, ...] = ()


class EpisodeProgress:
    """A progress bar over episodes (every seed's), with the seed count in its label.

    ``progress``: False (none), True (a tqdm.auto bar) or a tqdm-like factory
    ``(total=, desc=) -> bar``. :meth:`done` takes each seed's finished episodes[S] and moves
    the bar to the slowest seed's count.
    """

    def __init__(self, progress: Any, episodes: int, n_seeds: int, name: str, env: str) -> None:
        desc = f"{name} {env}, {n_seeds} seed{'s' if n_seeds != 1 else ''}"
        self.bar: Any = None
        if progress is True:
            from tqdm.auto import tqdm

            self.bar = tqdm(total=episodes, desc=desc, unit="episode")
        elif callable(progress):
            self.bar = progress(total=episodes, desc=desc)
        self.shown = 0

    def done(self, episodes_done: Any) -> None:
        """Show min(episodes_done) episodes finished by every seed."""
        reached = int(min(episodes_done, default=0))
        if self.bar is not None and reached > self.shown:
            self.bar.update(reached - self.shown)
            self.shown = reached

    def close(self) -> None:
        """Close the bar, if any."""
        if self.bar is not None:
            self.bar.close()
