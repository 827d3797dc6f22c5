"""Shared fixtures: the project root and a papermill runner for the notebook and sweep tests.

And for the report's tests: the synthetic runs (``runs_root``) and their store (``store``).
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def papermill_command(notebook: Path, output: Path, *args: str, cwd: Path = ROOT) -> list[str]:
    """``python -m papermill`` as the sweep calls it (creates the output's folder)."""
    Path(output).parent.mkdir(parents=True, exist_ok=True)
    return [sys.executable, "-m", "papermill", "-k", "python3", "--cwd", str(cwd),
            "--no-progress-bar", str(notebook), str(output), *args]


@pytest.fixture(scope="session")
def root() -> Path:
    """The project root (papermill's --cwd for notebook tests)."""
    return ROOT


@pytest.fixture(scope="session")
def papermill_many():
    """Run several papermill commands at once (kernel starts dominate; overlap them).

    Takes {key: command list}; returns {key: CompletedProcess-like (returncode, stdout, stderr)}.
    """

    def run(commands: dict[str, list[str]]) -> dict[str, subprocess.CompletedProcess]:
        env = {**os.environ, "OMP_NUM_THREADS": "1"}
        procs = {k: subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE,
                                     stderr=subprocess.PIPE, text=True, env=env)
                 for k, cmd in commands.items()}
        out = {}
        for k, p in procs.items():
            stdout, stderr = p.communicate(timeout=300)
            out[k] = subprocess.CompletedProcess(p.args, p.returncode, stdout, stderr)
        return out

    return run


@pytest.fixture(scope="session")
def runs_root(tmp_path_factory) -> Path:
    """Synthetic runs of every table row and figure, the sections beyond them and the replica
    (tests/report_fixtures.py), written once; tests copy it before changing anything."""
    from report_fixtures import write_all_runs, write_extra_runs, write_replica_runs

    root = tmp_path_factory.mktemp("runs") / "runs"
    return write_replica_runs(write_extra_runs(write_all_runs(root)))


@pytest.fixture(scope="module")
def store(runs_root):
    """:func:`rlstudy.report.load_runs` of ``runs_root``, loaded once per test module (its
    derived facts are cached on it)."""
    from rlstudy.report import load_runs

    return load_runs(runs_root)
