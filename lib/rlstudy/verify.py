"""``python -m rlstudy verify``: retrain every finished run of a profile as it was trained (all
its seeds, stacked, from the config its meta.json records) for its first episodes, and compare
the returns with its committed returns.csv bit for bit. Writes nothing.

The same config and seed give the same returns on one kind of CPU; across kinds some kernels
round differently and the learning dynamics amplify it, so a run made on another kind may part
after some episodes. A difference on a run whose record names this machine's kind of CPU (its
model and vector extensions) is a bug, not rounding: exit 1. So is a damaged run (its data
files are not those its meta.json records).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TextIO

import numpy as np
import pandas as pd

from rlstudy.layout import FULL_PROFILE, profile_names, relative_path, runs_root
from rlstudy.results import damaged, machine

__all__ = ["Check", "committed_runs", "first_differences", "machine_kind", "check_run",
           "verify", "add_parser"]

HELP = "retrain every committed run's seeds and say which give its returns bit for bit here"


@dataclass(frozen=True)
class Check:
    """One run's verification: the episodes compared per seed, the first episode that
    differs per seed (absent: identical), the kind of CPU that made it and whether it is
    this machine's kind (None: its record has no CPU facts), or why it could not be checked."""

    run: str
    episodes: int
    seeds: tuple[int, ...]
    first_diff: dict[int, int] = field(default_factory=dict)
    made_on: str = "?"
    same_kind: bool | None = None
    problem: str | None = None  # damaged, or its record does not load

    @property
    def identical(self) -> bool:
        return self.problem is None and not self.first_diff

    @property
    def is_error(self) -> bool:
        """A damaged run, or a difference on this machine's own kind of CPU (a bug)."""
        return self.problem is not None or (bool(self.first_diff) and self.same_kind is True)

    def line(self) -> str:
        """One line: identical through episode N, or the first differing episode per seed."""
        if self.problem is not None:
            return f"PROBLEM   {self.run}: {self.problem}"
        if not self.first_diff:
            return (f"identical {self.run}: {len(self.seeds)} seeds through episode "
                    f"{self.episodes}")
        parts = ", ".join(f"seed {s} from episode {e}" for s, e in sorted(self.first_diff.items()))
        same = len(self.seeds) - len(self.first_diff)
        kind = ("the same kind as the retrain's: a bug, not rounding" if self.same_kind else
                f"made on {self.made_on}")
        return (f"differs   {self.run}: {parts}" + (f" ({same} identical)" if same else "")
                + f"; {kind}")


def machine_kind(machine: dict[str, Any]) -> str:
    """A run record's machine in words: its CPU model and vector extensions where it has
    them (and the kernel settings of its environment), else its platform string."""
    if machine.get("cpu"):
        vector = "+".join(machine.get("vector") or []) or "no AVX2"
        env = " ".join(f"{k}={v}" for k, v in sorted((machine.get("kernel_env") or {}).items()))
        return f"{machine['cpu']} ({vector}{'; ' + env if env else ''})"
    return str(machine.get("platform", "?"))


def _same_kind(machine: dict[str, Any], here: dict[str, Any]) -> bool | None:
    """Whether a run's recorded machine is this one's kind: CPU model, vector extensions and
    kernel settings (None: the record has no CPU facts)."""
    if not machine.get("cpu") or not here.get("cpu"):
        return None
    if sorted(machine.get("vector") or []) != sorted(here.get("vector") or []) or \
            machine["cpu"] != here["cpu"]:
        return False
    if "kernel_env" not in machine or "kernel_env" not in here:
        return None  # a record from before kernel settings were recorded: not known
    return bool(machine["kernel_env"] == here["kernel_env"])


def committed_runs(root: Path) -> list[tuple[str, Path]]:
    """(run id, folder) of every finished run under ``root`` that trained its own seeds (one
    that takes them from a wider run is checked there), sorted by run id."""
    out = []
    for meta in sorted(root.rglob("meta.json")):
        try:
            record = json.loads(meta.read_text())
        except (OSError, ValueError):
            record = {}
        if isinstance(record, dict) and record.get("results_from"):
            continue
        out.append((meta.parent.relative_to(root).as_posix(), meta.parent))
    return out


def first_differences(old: pd.DataFrame, new: pd.DataFrame, episodes: int) -> dict[int, int]:
    """{seed: first episode whose return or length differs} over each seed's first
    ``episodes`` episodes (a seed missing from one side differs from episode 0)."""
    out = {}
    for seed in sorted(set(old["seed"]) | set(new["seed"])):
        a = old[(old["seed"] == seed) & (old["episode"] < episodes)].sort_values("episode")
        b = new[(new["seed"] == seed) & (new["episode"] < episodes)].sort_values("episode")
        n = min(len(a), len(b))
        cols = ["return", "length"]
        diff = np.flatnonzero((a[cols].to_numpy()[:n] != b[cols].to_numpy()[:n]).any(axis=1))
        if diff.size:
            out[int(seed)] = int(a["episode"].to_numpy()[diff[0]])
        elif len(a) != len(b):
            out[int(seed)] = n
    return out


def _retrain(config: dict[str, Any], episodes: int) -> pd.DataFrame:
    """The run's seeds retrained from its recorded config for ``episodes`` episodes, on the
    CPU (where every committed run trained), without evaluation."""
    import rlstudy
    from rlstudy.config import make_config

    raw = {**config, "episodes": episodes, "eval_episodes": 0, "device": "cpu"}
    return rlstudy.train(make_config(raw, "<verify>"), threads=1).returns


def from_tree(other: Path) -> Callable[[str], Callable[[dict[str, Any], int], pd.DataFrame]]:
    """A stand-in for retraining: run ``run``'s returns as another runs tree holds them (the
    same runs already retrained elsewhere, e.g. a profile retrained on another kind of CPU),
    its first ``episodes`` episodes."""
    def for_run(run: str) -> Callable[[dict[str, Any], int], pd.DataFrame]:
        def read(config: dict[str, Any], episodes: int) -> pd.DataFrame:
            ret = pd.read_csv(other / run / "returns.csv")
            return ret[ret["episode"] < episodes]
        return read
    return for_run


def check_run(run: str, folder: Path, episodes: int | None, here: dict[str, Any],
              shown_as: str, retrain: Callable[[dict[str, Any], int], pd.DataFrame] = _retrain
              ) -> Check:
    """Retrain one run's seeds for ``episodes`` (None: all of them) and compare."""
    try:
        meta = json.loads((folder / "meta.json").read_text())
        config = dict(meta["config"])
        old = pd.read_csv(folder / "returns.csv")
    except (OSError, ValueError, KeyError, TypeError) as err:
        return Check(run, 0, (), problem=f"its record does not load ({type(err).__name__}: "
                                         f"{err})")
    seeds = tuple(int(s) for s in config.get("seeds", []))
    machine = meta.get("machine") or {}
    made_on, same = machine_kind(machine), _same_kind(machine, here)
    why = damaged(folder, meta, shown_as)
    if why is not None:
        return Check(run, 0, seeds, made_on=made_on, same_kind=same, problem=why)
    n = int(config["episodes"]) if episodes is None else min(episodes, int(config["episodes"]))
    try:
        new = retrain(config, n)
    except (OSError, ValueError, KeyError) as err:  # a retrain read from another tree
        return Check(run, n, seeds, made_on=made_on, same_kind=same,
                     problem=f"its retrain does not load ({type(err).__name__}: {err})")
    return Check(run, n, seeds, first_differences(old, new, n), made_on, same)


def verify(root: Path, episodes: int | None, only: str | None, out: TextIO,
           project: Path, retrain: Callable[[dict[str, Any], int], pd.DataFrame] = _retrain,
           against: Path | None = None) -> int:
    """Check every committed run under ``root`` (those matching the glob ``only``), one line
    each as it finishes, then a summary by the machine that made them; the exit code (1: a
    damaged run, or a difference on this machine's kind of CPU). ``against``: compare with
    the same runs as another runs tree holds them instead of retraining (only the runs it
    has; the machine compared with is the one its records name)."""
    import fnmatch

    here = machine()
    runs = [(r, d) for r, d in committed_runs(root) if not only or fnmatch.fnmatch(r, only)]
    if against is not None:
        runs = [(r, d) for r, d in runs if (against / r / "meta.json").is_file()]
    if not runs:
        print(f"verify: no finished run under {root}" + (f" matches {only!r}" if only else ""),
              file=out)
        return 1
    what = "every episode" if episodes is None else f"the first {episodes} episodes"
    where = "retrained on"
    if against is not None:
        first = json.loads((against / runs[0][0] / "meta.json").read_text())
        here = first.get("machine") or {}
        where = f"against the same runs in {relative_path(against, project)}, made on"
    print(f"verify: {_count(len(runs), 'run')} under {relative_path(root, project)}, {what} "
          f"of every seed, {where} {machine_kind(here)}", file=out, flush=True)
    checks = []
    t0 = time.perf_counter()
    for k, (run, folder) in enumerate(runs, 1):
        t = time.perf_counter()
        against_here, why = here, None
        if against is not None:  # the machine and files of this run's retrain, as recorded
            other = json.loads((against / run / "meta.json").read_text())
            against_here = other.get("machine") or {}
            why = damaged(against / run, other, relative_path(against / run, project))
        c = (Check(run, 0, (), problem=f"its retrain: {why}") if why else
             check_run(run, folder, episodes, against_here, relative_path(folder, project),
                       retrain if against is None else from_tree(against)(run)))
        checks.append(c)
        print(f"[{k}/{len(runs)} {time.perf_counter() - t:5.0f} s] {c.line()}", file=out,
              flush=True)
    by: Counter[tuple[str, bool]] = Counter((c.made_on, c.identical) for c in checks)
    print(f"summary ({time.perf_counter() - t0:.0f} s), by the machine that made the runs:",
          file=out)
    for made_on in sorted({c.made_on for c in checks}):
        same = by[(made_on, True)]
        total = same + by[(made_on, False)]
        print(f"  {made_on}: {same} of {total} identical", file=out)
    errors = [c for c in checks if c.is_error]
    if errors:
        print(f"error: {_count(len(errors), 'run')} damaged or differing on this machine's own "
              "kind of CPU (a bug, not rounding): " + ", ".join(c.run for c in errors), file=out)
    return 1 if errors else 0


def _count(n: int, noun: str) -> str:
    return f"{n} {noun}{'' if n == 1 else 's'}"


def _episodes_arg(text: str) -> int | None:
    if text == "all":
        return None
    try:
        n = int(text)
    except ValueError:
        n = 0
    if n < 1:
        raise argparse.ArgumentTypeError(f"{text!r}: give a number of episodes >= 1, or all")
    return n


def _as_the_sweep_trains() -> None:
    """Re-run this command in the environment the sweep gives a run (one BLAS and OpenMP
    thread: :func:`rlstudy.sweep.jobs.papermill_env`), which the runs record and which can
    change how a kernel rounds; those variables only act when set before numpy loads."""
    import os

    from rlstudy.sweep.jobs import papermill_env

    env = papermill_env()
    keys = ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS")
    if any(os.environ.get(k) != env[k] for k in keys):
        os.execve(sys.executable, [sys.executable, "-m", "rlstudy", *sys.argv[1:]], env)


def _cmd(args: argparse.Namespace) -> int:
    _as_the_sweep_trains()
    known = profile_names(Path(args.params_dir))
    if args.profile not in known:
        print(f"error: --profile {args.profile!r}: no such profile; profiles: "
              f"{', '.join(known) or 'none'}", file=sys.stderr)
        return 2
    project = Path.cwd()
    against = Path(args.against) if args.against else None
    if against is not None and not against.is_dir():
        print(f"error: --against {args.against}: no such runs folder", file=sys.stderr)
        return 2
    return verify(runs_root(args.profile, args.reports), args.episodes, args.only, sys.stdout,
                  project, against=against)


def add_parser(sub: Any) -> None:
    """The ``verify`` subcommand, on the subparsers ``sub`` of the command line."""
    p = sub.add_parser("verify", help=HELP,
                       description="Retrain every committed run of a profile as it was trained "
                                   "(all its seeds, stacked, from the config its meta.json "
                                   "records) and compare its returns with returns.csv bit for "
                                   "bit: per run, identical through episode N or the first "
                                   "episode that differs per seed, with the machine that made "
                                   "it; then a summary by machine. Writes nothing. Exit 1 on a "
                                   "damaged run or a difference on this machine's own kind of "
                                   "CPU.")
    p.add_argument("--episodes", type=_episodes_arg, default=150,
                   help="episodes per seed to retrain and compare (default 150: runs made on "
                        "another kind of CPU part after 1-140; 'all': whole runs)")
    p.add_argument("--only", help="glob over run ids, e.g. 'dqn/acrobot/*' or 'replica/*'")
    p.add_argument("--against", help="compare with the same runs in another runs folder (e.g. "
                                     "reports/profiles/cpu-amd-epyc-avx512/runs: a retrain on "
                                     "another machine) instead of retraining here")
    p.add_argument("--profile", default=FULL_PROFILE, help="profile (default full)")
    p.add_argument("--reports", default="reports", help="results tree (default reports)")
    p.add_argument("--params-dir", default="params", help="params tree (default params)")
    p.set_defaults(func=_cmd)
