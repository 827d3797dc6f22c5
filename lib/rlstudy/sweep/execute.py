"""Executing a plan: the books of a sweep, whichever executor runs the notebooks.

Order. The most expensive runs first (:func:`~rlstudy.sweep.cost.estimate_cost`), as many
at a time as the executor has slots; a derived run (``results_from``) is made here, from its
source's files (:func:`derive_run`), once its source is done.

Atomicity. A run is done exactly when meta.json is in place (the notebook's ``write_run``
writes it last, by rename) and records the config that was planned. The sweep removes a
run's meta.json before starting it and after any failure, so a run killed mid-way is simply
redone by the next call.

One writer per run folder. A run starts only once its folder's lock is taken
(:func:`~rlstudy.sweep.jobs.lock_run`); the lock is released once the run is judged. A run
whose folder another process holds (the papermill of a killed sweep, say) is skipped and
its folder left alone.

Interruption. Ctrl-C (KeyboardInterrupt), SIGTERM (raised as :class:`Terminated`) or any
other error stops every run still going and leaves them without meta.json.

Progress. A line when a run starts (with the cost model's estimate of its length), one
every :data:`PROGRESS_EVERY_S` while it goes on (minutes so far, of about how many), and one
when it ends: its status, its name (the column as wide as the longest name to run), its
wall time and a summary (the regret line) or why it failed.
"""

from __future__ import annotations

import contextlib
import json
import os
import signal
import sys
import threading
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TextIO

from rlstudy.config import config_to_dict
from rlstudy.layout import relative_path
from rlstudy.sweep.jobs import (
    Ended,
    Executor,
    error_line,
    lock_run,
    log_error,
    papermill_job,
    run_meta,
)
from rlstudy.sweep.plan import Run, up_to_date, why_invalid

__all__ = ["Outcome", "Terminated", "execute", "derive_run"]


class Terminated(KeyboardInterrupt):
    """SIGTERM while :func:`execute` runs: handled as a Ctrl-C is (every run stopped); the
    command line exits 143 for it, 130 for a Ctrl-C."""


@dataclass
class Outcome:
    """How a run ended: done (``ok``), failed, or skipped (its folder was locked)."""

    run: Run
    ok: bool
    wall_s: float
    message: str = ""
    skipped: bool = False

    @property
    def status(self) -> str:
        return "done" if self.ok else "SKIPPED" if self.skipped else "FAILED"


def execute(todo: list[Run], executor: Executor, profile: str, overrides: dict[str, Any],
            root: Path, out: TextIO | None = None) -> list[Outcome]:
    """Run ``todo`` on ``executor`` (most expensive first; a derived run on this machine once
    its source is done); one line per run. The outcomes are in the order of ``todo``."""
    books = _Books(todo, executor, profile, overrides, root, out or sys.stdout)
    opened = False
    try:
        if any(not r.derived for r in todo):
            opened = True
            executor.open()
        with _sigterm_raises():  # after open: Ray installs a SIGTERM handler of its own
            books.run()
    except BaseException:
        books.abandon()
        raise
    finally:
        if opened:
            executor.close()
    return [books.outcomes[r] for r in todo if r in books.outcomes]


@contextlib.contextmanager
def _sigterm_raises() -> Iterator[None]:
    """SIGTERM raises :class:`Terminated` (in the main thread; elsewhere, nothing changes)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def on_term(signum: int, frame: Any) -> None:
        raise Terminated

    old = signal.signal(signal.SIGTERM, on_term)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, old)


class _Books:
    """One :func:`execute` call: the queue, the runs on the executor, the run folders' locks
    and the outcomes."""

    def __init__(self, todo: list[Run], executor: Executor, profile: str,
                 overrides: dict[str, Any], root: Path, out: TextIO) -> None:
        self.queue = sorted(todo, key=lambda r: (-r.cost, r.name))
        self.executor, self.profile, self.overrides, self.root = executor, profile, overrides, root
        self.out = out
        self.width = max((len(r.name) for r in todo), default=0)
        self.active: set[Run] = set()
        self.locks: dict[Run, int] = {}
        self.outcomes: dict[Run, Outcome] = {}
        self.started: dict[Run, float] = {}  # run -> when it started (perf_counter)
        self.shown: dict[Run, float] = {}  # run -> when its last progress line was printed

    def run(self) -> None:
        """Until every run ended: start what may start, then collect what ended."""
        while self.queue or self.active:
            for run in list(self.queue):
                if self._may_start(run):  # one by one: each start takes a slot
                    self.queue.remove(run)
                    self._begin(run)
            for ended in self.executor.wait(0.2) if self.active else []:
                self.active.discard(ended.run)
                self._judge(ended)
            self._progress()

    def _progress(self, now: float | None = None) -> None:
        """A line for each run that has gone on :data:`PROGRESS_EVERY_S` since it started or
        since its last line: minutes so far and the cost model's estimate."""
        now = time.perf_counter() if now is None else now
        for run in sorted(self.active, key=lambda r: r.name):
            start = self.started.get(run)
            if start is None or now - self.shown.get(run, start) < PROGRESS_EVERY_S:
                continue
            self.shown[run] = now
            print(f"{'running':<7} {run.name:<{self.width}} {(now - start) / 60:>6.1f} min  "
                  f"of about {_minutes(run.cost)} (the cost model's estimate)",
                  file=self.out, flush=True)

    def abandon(self) -> None:
        """Interrupted: stop every run still going; none of them is done."""
        self.executor.stop()
        for run in self.active:
            (run.out_dir / "meta.json").unlink(missing_ok=True)
        self.active.clear()
        for fd in self.locks.values():
            os.close(fd)
        self.locks.clear()

    def _may_start(self, run: Run) -> bool:
        if run.derived:  # once its source ended (or is not part of this sweep)
            return run.source not in self.active and run.source not in self.queue
        slots = self.executor.slots
        return slots is None or len(self.active) < slots

    def _begin(self, run: Run) -> None:
        """Lock the run's folder, then derive it here or start it on the executor."""
        why = why_invalid(run)
        if why is not None:  # run_sweep never passes one; its folder is left alone
            self._finish(Outcome(run, False, 0.0, why))
            return
        lock = lock_run(run.out_dir)
        if lock is None:
            self._finish(Outcome(run, False, 0.0, skipped=True, message=(
                f"skipped: another process is writing {relative_path(run.out_dir, self.root)} "
                "(a run of a killed sweep, still going?); its folder is left alone")))
            return
        self.locks[run] = lock
        (run.out_dir / "meta.json").unlink(missing_ok=True)
        if run.derived:
            self._derive(run)
        else:
            job = papermill_job(run, self.profile, self.overrides, self.root)
            self.executor.start(run, job, lock)
            self.active.add(run)
            self.started[run] = time.perf_counter()
            print(f"{'start':<7} {run.name:<{self.width}} {'':>8}    about {_minutes(run.cost)}",
                  file=self.out, flush=True)

    def _derive(self, run: Run) -> None:
        assert run.source is not None and run.cfg is not None
        src = self.outcomes.get(run.source)
        if src is not None and not src.ok:
            why = f"source run {run.source.name} {'was skipped' if src.skipped else 'failed'}"
            log_error(run, why)
            self._finish(Outcome(run, False, 0.0, why))
            return
        t = time.perf_counter()
        try:
            derive_run(run, self.profile, self.root)
            run.log.write_text(f"seeds {list(run.cfg.seeds)} taken from {run.source.out_dir}\n")
        except Exception as err:
            log_error(run, f"{type(err).__name__}: {err}")
            self._finish(Outcome(run, False, time.perf_counter() - t,
                                 f"{type(err).__name__}: {err}"))
            return
        self._finish(Outcome(run, True, time.perf_counter() - t,
                             f"{_summary(run)}, from {run.source.name}"))

    def _judge(self, ended: Ended) -> None:
        """A run whose notebook stopped: done if papermill succeeded, meta.json records this
        run's inputs hash and the notebook trained the planned config."""
        run, rc, wall = ended.run, ended.returncode, ended.wall_s
        if rc != 0 or not up_to_date(run):
            why = error_line(run.log) or f"papermill exited with {rc}"
            self._finish(Outcome(run, False, wall, why))
            return
        mismatch = _trained_config_mismatch(run)
        if mismatch is not None:
            log_error(run, mismatch)
        self._finish(Outcome(run, mismatch is None, wall, mismatch or ""))

    def _finish(self, o: Outcome) -> None:
        """Record ``o``, print its line, and release the run's folder."""
        self.outcomes[o.run] = o
        if not o.ok and not o.skipped:
            (o.run.out_dir / "meta.json").unlink(missing_ok=True)
        detail = (o.message or _summary(o.run)) if o.ok else o.message
        print(f"{o.status:<7} {o.run.name:<{self.width}} {o.wall_s:>8.1f} s  {detail}",
              file=self.out, flush=True)
        fd = self.locks.pop(o.run, None)
        if fd is not None:
            os.close(fd)


#: Seconds between a long run's progress lines (the first comes this long after its start).
PROGRESS_EVERY_S = 120.0


def _minutes(seconds: float) -> str:
    """'40 s', '3 min', '21 min' (a rough estimate, rounded)."""
    return f"{seconds:.0f} s" if seconds < 90 else f"{seconds / 60:.0f} min"


def _trained_config_mismatch(run: Run) -> str | None:
    """None if the notebook trained exactly the config the sweep planned, else why not."""
    assert run.cfg is not None  # a run that trained loaded its params file
    trained = json.loads((run.out_dir / "meta.json").read_text()).get("config", {})
    planned = config_to_dict(run.cfg)
    diff = sorted(k for k in planned if k != "device" and trained.get(k) != planned[k])
    if not diff:
        return None
    shown = ", ".join(f"{k}={trained.get(k)!r} (planned {planned[k]!r})" for k in diff[:3])
    return f"the notebook trained another config than planned: {shown}"


def _summary(run: Run) -> str:
    """'regret m ± s over N seeds' from a finished run's files."""
    from rlstudy.results import load_run
    from rlstudy.runfiles import regret_line

    try:
        returns, meta = load_run(run.out_dir)
        return regret_line(returns, float(meta["config"]["optimal_return"]))
    except Exception as err:  # a summary must never fail the sweep
        return f"(no summary: {err})"


def derive_run(run: Run, profile: str, root: Path) -> None:
    """Write a results_from run: its seeds' rows of the source run, and a meta.json saying so."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    from rlstudy.results import RunResult, load_evaluation, load_run
    from rlstudy.runfiles import write_run

    assert run.source is not None and run.cfg is not None
    returns, src_meta = load_run(run.source.out_dir)
    mine = returns[returns["seed"].isin(run.cfg.seeds)].reset_index(drop=True)
    evaluation = load_evaluation(run.source.out_dir)
    if evaluation is not None:
        evaluation = evaluation[evaluation["seed"].isin(run.cfg.seeds)].reset_index(drop=True)
    result = RunResult(config=run.cfg, returns=mine, wall_time_s=0.0,
                       device=str(src_meta.get("device", "cpu")),
                       seed_steps=int(mine["length"].sum()), evaluation=evaluation)
    extra = {**run_meta(run, profile, root),
             "results_from": {"params_file": relative_path(run.source.params, root),
                              "run_dir": relative_path(run.source.out_dir, root),
                              "inputs_hash": src_meta.get("inputs_hash"),
                              "seeds": list(src_meta.get("seeds", [])),
                              "wall_time_s": src_meta.get("wall_time_s")}}
    params_file = extra.pop("params_file")
    ax = write_run(result, run.cfg, run.out_dir, params_file, extra, title=run.name)
    plt.close(ax.figure)
