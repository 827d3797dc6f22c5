"""``python -m rlstudy sweep``: every params file through its notebook, cached and parallel.

The command plans every params file (:mod:`rlstudy.sweep.plan`), lists each invalid one at
once with its one-line error, runs the valid ones that are not up to date
(:func:`rlstudy.sweep.execute`) and exits 0 when every selected run is done, 1 when one
failed or was invalid, 2 on bad arguments, when another sweep of the same profile holds
the lock (checked before anything is printed) or when two params files claim the same table
row (:func:`~rlstudy.sweep.plan.duplicate_rows`, before anything starts). ``--dry-run`` lists
what would run.
``--executor ray`` runs the same notebooks as Ray tasks (:mod:`rlstudy.sweep.ray`).
"""

from __future__ import annotations

import argparse
import contextlib
import fcntl
import sys
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TextIO

from rlstudy.config import ConfigError
from rlstudy.layout import FULL_PROFILE, relative_path
from rlstudy.sweep.execute import Outcome, execute
from rlstudy.sweep.hashing import pin_mismatch
from rlstudy.sweep.jobs import Executor
from rlstudy.sweep.local import LocalExecutor
from rlstudy.sweep.plan import (
    Run,
    damage,
    duplicate_rows,
    load_profile,
    plan,
    select,
    up_to_date,
    why_invalid,
)

__all__ = ["run_sweep", "add_parser"]


def run_sweep(profile: str = FULL_PROFILE, jobs: int = 2, only: str | None = None,
              force: bool = False, root: str | Path = ".", params_root: str | Path = "params",
              reports_root: str | Path = "reports", notebooks: str | Path = "notebooks",
              dry_run: bool = False, out: TextIO | None = None,
              executor: Executor | None = None) -> int:
    """The sweep; returns the exit code (0: every selected run done, 1: some failed or are
    invalid, 2: another sweep of this profile is running, or two params files claim one
    table row).

    ``executor`` runs the notebooks (default: ``jobs`` papermill processes on this machine).
    """
    out = out or sys.stdout
    root = Path(root).resolve()
    params_root, reports_root, notebooks = (Path(p) if Path(p).is_absolute() else root / p
                                            for p in (params_root, reports_root, notebooks))
    if jobs < 1:
        raise ConfigError(f"--jobs {jobs}: must be >= 1")
    executor = executor or LocalExecutor(jobs, root)
    pname, overrides = load_profile(profile, params_root)
    lock = contextlib.nullcontext(True) if dry_run else _sweep_lock(reports_root, pname)
    with lock as held:
        if not held:  # before the plan is printed: this sweep does nothing
            print(f"error: another sweep of profile {pname} is running on {reports_root}; "
                  "wait for it to finish", file=out)
            return 2
        mismatch = pin_mismatch(root / "environment.txt")
        if mismatch:  # the key holds what is installed: runs would not be the study's
            print(f"error: {mismatch}", file=out)
            return 2
        planned = plan(params_root, reports_root, notebooks, pname, overrides, root)
        twice = duplicate_rows([r.params for r in planned if r.variant is None], root)
        if twice:  # whatever --only selects: the report could not tell the two apart
            print(f"error: {twice}", file=out)
            return 2
        runs = select(planned, only, root)
        if not runs:
            print(f"no params file under {params_root} matches {only!r}", file=out)
            return 1
        chosen = _Chosen.of(runs, force, root)
        _print_plan(chosen, pname, overrides, executor, out)
        if dry_run:
            for r in sorted(chosen.todo, key=lambda r: (-r.cost, r.name)):
                print(f"  would run {r.name} -> {relative_path(r.out_dir, root)}", file=out)
            return 1 if chosen.invalid else 0
        t = time.perf_counter()
        outcomes = execute(chosen.todo, executor, pname, overrides, root, out)
        return _report(outcomes, chosen, time.perf_counter() - t, root, out)


@dataclass
class _Chosen:
    """The selected runs: those to run, the invalid ones (and why), the damaged ones among
    those to run (and why: they run again unless restored), the rest up to date."""

    runs: list[Run]
    todo: list[Run]
    invalid: dict[Run, str]
    damaged: dict[Run, str]

    @classmethod
    def of(cls, runs: list[Run], force: bool, root: Path) -> _Chosen:
        invalid = {r: why for r in runs if (why := why_invalid(r)) is not None}
        todo = [r for r in runs if r not in invalid and (force or not up_to_date(r))]
        damaged = {r: why for r in todo if (why := damage(r, root)) is not None}
        return cls(runs, todo, invalid, damaged)

    @property
    def up_to_date(self) -> int:
        return len(self.runs) - len(self.todo) - len(self.invalid)


def _count(n: int, noun: str) -> str:
    """'1 run', '2 runs'."""
    return f"{n} {noun}{'' if n == 1 else 's'}"


def _print_plan(chosen: _Chosen, profile: str, overrides: dict[str, Any], executor: Executor,
                out: TextIO) -> None:
    """The header line, then each invalid run with why (at once, before anything starts)."""
    invalid = f", {len(chosen.invalid)} invalid" if chosen.invalid else ""
    print(f"sweep: profile {profile} {overrides or '(as written)'}, "
          f"{_count(len(chosen.runs), 'run')}: "
          f"{chosen.up_to_date} up to date, {len(chosen.todo)} to run{invalid}, "
          f"{executor.describe()}", file=out, flush=True)
    for r in sorted(chosen.invalid, key=lambda r: r.name):
        print(f"  invalid {r.name}: {chosen.invalid[r]}", file=out, flush=True)
    for r in sorted(chosen.damaged, key=lambda r: r.name):
        print(f"  damaged {r.name}: {chosen.damaged[r]}", file=out, flush=True)


def _report(outcomes: list[Outcome], chosen: _Chosen, wall_s: float, root: Path,
            out: TextIO) -> int:
    """The sweep's closing lines (the total, then each failed or invalid run); its exit code."""
    failed = [o for o in outcomes if not o.ok]
    invalid = f"{len(chosen.invalid)} invalid, " if chosen.invalid else ""
    print(f"total: {len(outcomes) - len(failed)} done, {len(failed)} failed, {invalid}"
          f"{chosen.up_to_date} up to date, {wall_s:.1f} s", file=out, flush=True)
    if failed:
        print(f"{_count(len(failed), 'failed run')}:", file=out)
        for o in failed:
            nb = relative_path(o.run.executed, root) if o.run.executed.is_file() else "(none)"
            print(f"  {o.run.name}: {o.message}\n    log {relative_path(o.run.log, root)}\n"
                  f"    notebook {nb}", file=out)
    if chosen.invalid:
        print(f"{_count(len(chosen.invalid), 'invalid params file')}, not run:", file=out)
        for r in sorted(chosen.invalid, key=lambda r: r.name):
            print(f"  {r.name}: {chosen.invalid[r]}", file=out)
    return 1 if failed or chosen.invalid else 0


@contextlib.contextmanager
def _sweep_lock(reports_root: Path, profile: str) -> Iterator[bool]:
    """An exclusive, non-blocking lock per (reports root, profile): two sweeps at once
    would both rewrite the same run folders. Yields False when another sweep holds it."""
    reports_root.mkdir(parents=True, exist_ok=True)
    with open(reports_root / f".sweep-{profile}.lock", "w") as fh:
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            yield False
            return
        try:
            yield True
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)


def _cmd(args: argparse.Namespace) -> int:
    executor: Executor | None = None
    if args.executor == "ray":
        from rlstudy.sweep.ray import RayExecutor, ray_missing

        if (why := ray_missing()) is not None:
            print(f"error: {why}", file=sys.stderr)
            return 2
        executor = RayExecutor(args.address, max_retries=args.max_retries)
    return run_sweep(profile=args.profile, jobs=args.jobs, only=args.only, force=args.force,
                     root=args.root, params_root=args.params_root,
                     reports_root=args.reports_root, notebooks=args.notebooks,
                     dry_run=args.dry_run, executor=executor)


def add_parser(sub: Any) -> None:
    """The ``sweep`` subcommand, on the subparsers ``sub`` of the command line."""
    p = sub.add_parser("sweep", help="run every params file through its notebook (cached, "
                                     "parallel)",
                       description="Run every params file through its notebook, cached and "
                                   "parallel: a run is skipped while its inputs (params, "
                                   "profile, notebook, training code, environment) are "
                                   "unchanged.")
    p.add_argument("--profile", default=FULL_PROFILE,
                   help="profile name in params/profiles/ or a path to a profile YAML "
                        "(default full)")
    p.add_argument("--jobs", type=int, default=2,
                   help="notebooks at a time (default 2; --executor ray: the cluster decides)")
    p.add_argument("--only", help="glob over run names, e.g. 'dqn/acrobot/*' or '*softmax*'")
    p.add_argument("--force", action="store_true", help="re-run even up-to-date runs")
    p.add_argument("--executor", default="local", choices=["local", "ray"],
                   help="where runs execute: local papermill processes, or Ray tasks "
                        "(make setup-ray)")
    p.add_argument("--address", help="--executor ray: the cluster's address, e.g. HEAD:6379 "
                                     "(default: RAY_ADDRESS, else start a local Ray)")
    p.add_argument("--max-retries", type=int, default=3,
                   help="--executor ray: times Ray reruns a run whose worker died (default 3)")
    p.add_argument("--root", default=".", help="project root: papermill's cwd (default .)")
    p.add_argument("--params-root", default="params", help="params tree (default params)")
    p.add_argument("--reports-root", default="reports", help="results tree (default reports)")
    p.add_argument("--notebooks", default="notebooks", help="notebook folder (default notebooks)")
    p.add_argument("--dry-run", action="store_true",
                   help="list what would run (and each invalid params file) and stop")
    p.set_defaults(func=_cmd)
