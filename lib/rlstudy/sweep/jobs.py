"""A run's papermill job and the executor contract: what every executor starts, and how.

Notebook parameters. A run's notebook is executed by ``python -m papermill`` with
``-p params_file PATH`` plus a YAML of the other notebook parameters (``-y``): ``out_dir``,
``threads``, ``run_meta`` (what the notebook adds to meta.json: the inputs hash and its
inputs, the profile, the params file and the notebook, relative to the project) and the
profile's budget overrides (``episodes``, ``seeds``; ``eval_episodes`` goes in as a config
field), then a variant's config fields. In the notebook,
:func:`rlstudy.runfiles.notebook_config` turns them into the config.

Threads. Each papermill process trains on one thread: ``threads: 1`` and OMP_, MKL_ and
OPENBLAS_NUM_THREADS=1 (:func:`papermill_env`).

Executors. An :class:`Executor` only starts, waits for and stops papermill jobs; the books
(order, cache, meta.json, progress lines, failures) are :func:`rlstudy.sweep.execute`'s,
whichever executor runs them. A run is done exactly when meta.json is in place (the
notebook writes it last, by rename).

No orphans, no two writers. A process an executor starts must die with the process that
started it (:func:`die_with_parent`), and a run folder is written by one process at a time:
the sweep holds the folder's lock (:func:`lock_run`) while the run goes on and hands it to
the process that writes the folder, so the lock is held as long as any writer lives.
"""

from __future__ import annotations

import ctypes
import fcntl
import os
import signal
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

import yaml

from rlstudy.layout import relative_path
from rlstudy.sweep.plan import Run

__all__ = ["PapermillJob", "papermill_job", "papermill_env", "run_meta", "Ended", "Executor",
           "log_error", "error_line", "die_with_parent", "RUN_LOCK", "lock_run"]

#: A run folder's lock file (git-ignored): flock'ed while a process writes the folder.
RUN_LOCK = ".run.lock"
_PR_SET_PDEATHSIG = 1


def run_meta(run: Run, profile: str, root: Path) -> dict[str, Any]:
    """What the sweep adds to a run's meta.json (its inputs, the files it came from)."""
    return {"inputs_hash": run.inputs_hash, "inputs": run.inputs, "profile": profile,
            "params_file": relative_path(run.params, root),
            "notebook": relative_path(run.notebook, root)}


@dataclass(frozen=True)
class PapermillJob:
    """One run's papermill call: paths relative to papermill's working directory (absolute
    where they lie outside it) and the notebook parameters other than ``out_dir``."""

    notebook: str
    params: str
    out_dir: str
    parameters: dict[str, Any]

    def command(self, cwd: str | Path, python: str = sys.executable) -> list[str]:
        """``python -m papermill ...`` run in ``cwd``: run.ipynb goes into ``out_dir``."""
        parameters = {"out_dir": self.out_dir, **self.parameters}
        return [python, "-m", "papermill", "-k", "python3", "--cwd", str(cwd),
                "--no-progress-bar", self.notebook, f"{self.out_dir}/run.ipynb",
                "-p", "params_file", self.params, "-y", yaml.safe_dump(parameters)]


def papermill_job(run: Run, profile: str, overrides: dict[str, Any], root: Path
                  ) -> PapermillJob:
    """The papermill call of ``run`` with ``root`` as papermill's working directory."""
    # episodes/seeds None: keep the params file's values, not the notebook's quick defaults
    params: dict[str, Any] = {"threads": 1, "progress": True,
                              "run_meta": run_meta(run, profile, root),
                              "episodes": None, "seeds": None}
    params.update(overrides)  # episodes, seeds (notebook parameters), eval_episodes (a field)
    params.update(run.fields)  # a variant's config fields
    return PapermillJob(relative_path(run.notebook, root), relative_path(run.params, root),
                        relative_path(run.out_dir, root), params)


def papermill_env() -> dict[str, str]:
    """The environment of a papermill process: one thread per math library, unbuffered."""
    return {**os.environ, "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
            "OPENBLAS_NUM_THREADS": "1", "PYTHONUNBUFFERED": "1"}


def die_with_parent() -> Callable[[], None] | None:
    """A ``preexec_fn`` that has the child SIGKILLed when the thread that starts it dies
    (Linux's PR_SET_PDEATHSIG), so a killed sweep or Ray worker leaves no papermill behind
    (papermill's kernel follows: it exits once its parent is gone); None where prctl is
    missing. libc is looked up here, before the fork; a parent that died before the prctl
    took effect is caught by comparing the parent pid."""
    try:
        prctl = ctypes.CDLL(None, use_errno=True).prctl
    except (OSError, AttributeError):
        return None
    parent = os.getpid()

    def preexec() -> None:
        prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)
        if os.getppid() != parent:  # the parent died between fork and prctl
            os.kill(os.getpid(), signal.SIGKILL)

    return preexec


def lock_run(out_dir: Path) -> int | None:
    """Take the run folder's lock (creating the folder): an open file descriptor holding an
    exclusive flock on ``out_dir/.run.lock``, or None when another process holds it. The
    lock lasts until every copy of the descriptor is closed: pass it to the process that
    writes the folder (``pass_fds``) and it outlives the sweep as long as that process does."""
    out_dir.mkdir(parents=True, exist_ok=True)
    fd = os.open(out_dir / RUN_LOCK, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o644)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        os.close(fd)
        return None
    return fd


def log_error(run: Run, text: str) -> None:
    """Write ``text`` as the run's run.log (a run that failed before or after papermill)."""
    run.out_dir.mkdir(parents=True, exist_ok=True)
    run.log.write_text(text.rstrip() + "\n")


def error_line(log: Path) -> str:
    """The most telling line of a failed run's log (the exception, e.g. ConfigError: ...)."""
    try:
        lines = [ln.strip() for ln in log.read_text(errors="replace").splitlines() if ln.strip()]
    except OSError:
        return ""
    for ln in reversed(lines):
        if "ConfigError" in ln:
            return ln[ln.index("ConfigError"):]
    for ln in reversed(lines):
        if "Error" in ln and not ln.startswith("File "):
            return ln
    return lines[-1] if lines else ""


@dataclass
class Ended:
    """A run whose notebook stopped: papermill's exit code (its files are in the run folder,
    meta.json last) and its wall time."""

    run: Run
    returncode: int
    wall_s: float


class Executor(Protocol):
    """Where a sweep's notebooks run. :func:`rlstudy.sweep.execute` keeps the books (order,
    derived runs, meta.json, progress lines); an executor only starts, waits for and stops
    papermill."""

    slots: int | None  # runs at a time (None: as many as it takes; it queues the rest)

    def describe(self) -> str: ...  # for the sweep's header line, e.g. "2 at a time"

    def open(self) -> None: ...  # before the first start

    def start(self, run: Run, job: PapermillJob, lock: int) -> None:
        """Start ``job``. ``lock`` is the run folder's lock (:func:`lock_run`), held by the
        sweep until the run ended: a process started here that writes the folder inherits
        it, so the folder stays locked while that process lives."""

    def wait(self, timeout: float) -> list[Ended]: ...  # runs that ended (blocks <= timeout)

    def stop(self) -> None: ...  # end every run still going (interrupted)

    def close(self) -> None: ...  # after the last run, or after stop
