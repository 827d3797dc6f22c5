"""The local executor: ``--jobs`` papermill processes at a time on this machine.

Each papermill runs in a session (process group) of its own, so a Ctrl-C in the terminal
reaches the sweep only, which then ends every papermill it started, group and all. Each
dies with the sweep (PR_SET_PDEATHSIG, :func:`~rlstudy.sweep.jobs.die_with_parent`), its
kernel with it, even when the sweep is killed with SIGKILL; and each holds its run folder's
lock for as long as it lives.
"""

from __future__ import annotations

import os
import signal
import subprocess
import time
from pathlib import Path
from typing import IO

from rlstudy.sweep.jobs import Ended, PapermillJob, die_with_parent, papermill_env
from rlstudy.sweep.plan import Run

__all__ = ["LocalExecutor"]


def _kill(proc: subprocess.Popen[bytes]) -> None:
    """End a papermill process we started and its process group: SIGTERM, then SIGKILL."""
    for sig in (signal.SIGTERM, signal.SIGKILL):
        try:
            os.killpg(proc.pid, sig)
        except ProcessLookupError:
            return
        try:
            proc.wait(timeout=5)
            return
        except subprocess.TimeoutExpired:
            continue


class LocalExecutor:
    """``jobs`` papermill processes at a time on this machine, each its own process group.

    Start and wait from one thread: PR_SET_PDEATHSIG fires when the thread that started a
    child ends."""

    def __init__(self, jobs: int, root: Path) -> None:
        self.slots: int | None = jobs
        self.root = root
        self._running: dict[Run, tuple[subprocess.Popen[bytes], float, IO[bytes]]] = {}

    def describe(self) -> str:
        return f"{self.slots} at a time"

    def open(self) -> None:
        pass

    def start(self, run: Run, job: PapermillJob, lock: int) -> None:
        log = run.log.open("wb")
        proc = subprocess.Popen(job.command(self.root), cwd=self.root, stdout=log,
                                stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                env=papermill_env(), start_new_session=True, pass_fds=(lock,),
                                preexec_fn=die_with_parent())
        self._running[run] = (proc, time.perf_counter(), log)

    def wait(self, timeout: float) -> list[Ended]:
        ended = []
        for run, (proc, t0, log) in list(self._running.items()):
            rc = proc.poll()
            if rc is not None:
                log.close()
                del self._running[run]
                ended.append(Ended(run, rc, time.perf_counter() - t0))
        if not ended and self._running:
            time.sleep(timeout)
        return ended

    def stop(self) -> None:
        for proc, _, log in self._running.values():
            _kill(proc)
            log.close()
        self._running.clear()

    def close(self) -> None:
        pass
