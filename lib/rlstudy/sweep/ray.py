"""``python -m rlstudy sweep --executor ray``: a sweep's runs as Ray tasks.

One task per params file, declaring ``num_cpus=1`` (a run trains on one thread) and
``num_gpus=1`` when its config asks for ``device: cuda``. Workers need not share a
filesystem with the driver: the driver ships the params file and the notebook as bytes,
with the notebook parameters (the profile's overrides, the inputs hash); the worker runs
papermill in a temporary folder of its own and returns the run folder's files as bytes,
which the driver writes into ``reports/.../runs/<name>/``, meta.json last. A worker needs the
rlstudy package and environment.txt installed (``make setup setup-ray``), not the project;
it reports the digest of its training modules, and a run whose worker has other ones than
the driver's fails (its numbers would not be what the inputs hash says).

What is cached, what counts as done, the order, derived runs (made on the driver after
their source), the run folders' locks (held by the driver, the one writer of the folders)
and the progress lines are :func:`rlstudy.sweep.execute`'s, as for the local executor. A
worker that dies mid-run returns nothing, so its run has no meta.json: Ray reruns the task
up to ``max_retries`` times, and if it gives up the run is listed as failed and the next
sweep redoes it. The papermill a worker starts dies with the worker (PR_SET_PDEATHSIG).

Ray is optional (environment-ray.txt): it is imported here only, and only once a sweep has
something to run.
"""

from __future__ import annotations

import importlib.util
import logging
import os
import subprocess
import tempfile
import time
from dataclasses import replace
from pathlib import Path, PurePosixPath
from typing import Any, NamedTuple

from rlstudy import algorithms
from rlstudy.config import ConfigError
from rlstudy.results import atomic_write_text
from rlstudy.sweep.hashing import library_digest
from rlstudy.sweep.jobs import Ended, PapermillJob, die_with_parent, log_error, papermill_env
from rlstudy.sweep.plan import Run

__all__ = ["INSTALL_HINT", "ray_missing", "RayExecutor", "TaskResult", "run_notebook",
           "store_run_files"]

INSTALL_HINT = ("Ray is not installed in this environment: run `make setup-ray` "
                "(pip install -r environment-ray.txt)")


def ray_missing() -> str | None:
    """None when Ray can be imported, else how to install it (one line)."""
    try:
        found = importlib.util.find_spec("ray") is not None
    except (ImportError, ValueError):  # e.g. a broken or blocked ray in sys.modules
        found = False
    return None if found else INSTALL_HINT


# --------------------------------------------------------------------------- the worker's side


class TaskResult(NamedTuple):
    """What a worker sends back for one run."""

    returncode: int  # papermill's
    wall_s: float
    files: dict[str, bytes]  # the run folder: path relative to it -> content
    library: dict[str, str]  # the worker's library_digest() per algorithm: its training code


def run_notebook(job: PapermillJob, files: dict[str, bytes]) -> TaskResult:
    """Run one papermill job in a temporary folder laid out with ``files`` (path relative to
    that folder -> bytes) and collect its run folder. The Ray task's body; it needs only
    rlstudy and its dependencies installed, no project files."""
    with tempfile.TemporaryDirectory(prefix="rlstudy-ray-") as tmp:
        for rel, data in files.items():
            path = Path(tmp) / rel
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_bytes(data)
        out = Path(tmp) / job.out_dir
        out.mkdir(parents=True, exist_ok=True)
        t0 = time.perf_counter()
        with open(out / "run.log", "wb") as log:
            rc = subprocess.run(job.command(tmp), cwd=tmp, stdout=log, stderr=subprocess.STDOUT,
                                stdin=subprocess.DEVNULL, env=papermill_env(),
                                preexec_fn=die_with_parent(), check=False).returncode
        wall = time.perf_counter() - t0
        found = {p.relative_to(out).as_posix(): p.read_bytes() for p in sorted(out.rglob("*"))
                 if p.is_file() and not p.name.startswith(".tmp-")}
    return TaskResult(rc, wall, found, {a: library_digest(a) for a in algorithms.names()})


# --------------------------------------------------------------------------- the driver's side


def _portable(job: PapermillJob, run: Run) -> PapermillJob:
    """``job`` with every path inside the worker's folder: one outside the project (absolute
    here) gets a stand-in there."""
    def inside(path: str, stand_in: str) -> str:
        return stand_in if Path(path).is_absolute() else path

    return replace(job, notebook=inside(job.notebook, f"notebooks/{run.notebook.name}"),
                   params=inside(job.params, f"params/{run.name}.yaml"),
                   out_dir=inside(job.out_dir, f"runs/{run.name}"))


def store_run_files(out_dir: Path, files: dict[str, bytes], complete: bool) -> None:
    """Write a worker's run folder into ``out_dir``: each file by rename, meta.json last and
    only when ``complete`` (papermill succeeded); then a file of an earlier run that this one
    did not write (an evaluation.csv, say) is removed, as the notebook's save_run does."""
    for rel in files:
        parts = PurePosixPath(rel).parts
        if PurePosixPath(rel).is_absolute() or ".." in parts or not parts:
            raise ValueError(f"a worker returned a file outside its run folder: {rel!r}")
    for rel, data in sorted(files.items()):
        if rel != "meta.json":
            atomic_write_text(out_dir / rel, data)
    if not complete or "meta.json" not in files:
        return
    for old in out_dir.rglob("*"):
        rel = old.relative_to(out_dir).as_posix()
        if old.is_file() and rel not in files and not old.name.startswith("."):
            old.unlink()
    atomic_write_text(out_dir / "meta.json", files["meta.json"])


class RayExecutor:
    """Runs a sweep's notebooks as Ray tasks on the cluster at ``address`` (None:
    ``RAY_ADDRESS``, else a new local Ray that :meth:`open` starts and :meth:`close` stops)."""

    slots: int | None = None  # submit every run; the cluster's free CPUs set the pace

    def __init__(self, address: str | None = None, max_retries: int = 3) -> None:
        if max_retries < 0:
            raise ConfigError(f"--max-retries {max_retries}: must be >= 0")
        self.address = address
        self.max_retries = max_retries
        self._task: Any = None
        self._running: dict[Any, tuple[Run, float]] = {}  # ObjectRef -> (run, submitted at)

    def _address(self) -> str | None:
        return self.address or os.environ.get("RAY_ADDRESS") or None

    def describe(self) -> str:
        return f"as Ray tasks on {self._address() or 'a local Ray'}"

    def open(self) -> None:
        address = self._address()
        options: dict[str, Any] = {"address": address}
        if address is None:  # a new Ray of our own, even if one runs here; on 127.0.0.1 only
            os.environ.setdefault("RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER", "0")
            options = {"address": "local", "include_dashboard": False}
        import ray

        try:
            ray.init(**options, log_to_driver=False, logging_level=logging.WARNING)
        except (ConnectionError, RuntimeError, ValueError) as err:
            raise ConfigError(f"cannot start or reach Ray at {address or 'local'}: "
                              f"{err}") from None
        self._task = ray.remote(run_notebook)

    def start(self, run: Run, job: PapermillJob, lock: int) -> None:
        # ``lock`` stays with the driver: it alone writes the run folder (store_run_files)
        job = _portable(job, run)
        files = {job.params: run.params.read_bytes(), job.notebook: run.notebook.read_bytes()}
        gpus = 1 if run.cfg is not None and run.cfg.device == "cuda" else 0
        ref = self._task.options(num_cpus=1, num_gpus=gpus, max_retries=self.max_retries,
                                 name=run.name).remote(job, files)
        self._running[ref] = (run, time.perf_counter())

    def wait(self, timeout: float) -> list[Ended]:
        import ray

        if not self._running:
            return []
        ready, _ = ray.wait(list(self._running), num_returns=1, timeout=timeout)
        ended = []
        for ref in ready:
            run, t0 = self._running.pop(ref)
            try:
                result: TaskResult = ray.get(ref)
            except ray.exceptions.RayError as err:  # the worker died (retries spent), ...
                first = (str(err).strip().splitlines() or [""])[0]
                log_error(run, f"ray: {type(err).__name__}: {first}")
                ended.append(Ended(run, -1, time.perf_counter() - t0))
                continue
            alg = run.cfg.algorithm if run.cfg is not None else ""
            if result.library.get(alg) != run.inputs.get("library"):  # not our numbers
                log_error(run, "ray: the worker's rlstudy training modules differ from this "
                                "checkout's (library digest): install the same commit on every "
                                "worker")
                ended.append(Ended(run, -1, result.wall_s))
                continue
            store_run_files(run.out_dir, result.files, complete=result.returncode == 0)
            ended.append(Ended(run, result.returncode, result.wall_s))
        return ended

    def stop(self) -> None:
        import ray

        for ref in self._running:
            ray.cancel(ref, force=True)
        self._running.clear()

    def close(self) -> None:
        import ray

        ray.shutdown()
