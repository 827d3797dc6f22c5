"""The Ray executor: a sweep as Ray tasks on a local head (127.0.0.1), files back by value.

The tests that need Ray are skipped where it is not installed (`make setup-ray`). Each Ray
they start (a head by `ray start`, or the driver's own local Ray) has a fresh TMPDIR, so its
sockets, logs and the workers' temporary run folders live there; afterwards every process
started from it is ended by pid, and none may be left.
"""

from __future__ import annotations

import contextlib
import importlib.util
import json
import os
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path

import pandas as pd
import pytest

from rlstudy.cli import main
from rlstudy.sweep import ray as ray_executor
from rlstudy.sweep.ray import store_run_files
from test_sweep import (
    DERIVED,
    DQN,
    NOTEBOOKS,
    REINFORCE,
    _alive,
    _finished,
    _ours,
    _ran,
    _sweep,
    _table,
    _tree,
)

needs_ray = pytest.mark.skipif(importlib.util.find_spec("ray") is None,
                               reason="Ray is not installed (make setup-ray)")
RUN_FILES = ["curve.png", "evaluation.csv", "meta.json", "returns.csv", "run.ipynb", "run.log"]


# ---------------------------------------------------------------- processes, by pid


def _end(group: int | None, folder: Path, grace: float = 5.0) -> set[int]:
    """SIGTERM, then SIGKILL, every process :func:`_ours` finds; returns those still
    there after ``grace`` seconds (zombies excepted)."""
    first = _ours(group, folder)
    for pid in first:
        with _quiet():
            os.kill(pid, signal.SIGTERM)
    deadline = time.monotonic() + grace
    while time.monotonic() < deadline and _alive(_ours(group, folder)):
        time.sleep(0.2)
    stubborn = _alive(_ours(group, folder))
    for pid in stubborn:
        with _quiet():
            os.kill(pid, signal.SIGKILL)
    return stubborn


class _quiet:
    def __enter__(self) -> None:
        return None

    def __exit__(self, *exc: object) -> bool:
        return exc[0] is not None and issubclass(exc[0], ProcessLookupError)  # type: ignore


# ---------------------------------------------------------------- a Ray of our own


def _ray_env(folder: Path) -> dict[str, str]:
    """Environment of a Ray (and its driver) that binds to 127.0.0.1 and keeps to ``folder``."""
    env = {k: v for k, v in os.environ.items() if not k.startswith("RAY_")}
    env.update(TMPDIR=str(folder), RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER="0",  # 127.0.0.1, not the
               RAY_USAGE_STATS_ENABLED="0", RAY_AUTH_TOKEN=secrets.token_hex(32),  # LAN address
               OMP_NUM_THREADS="1")
    return env


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@contextlib.contextmanager
def _folder() -> Iterator[Path]:
    """A short temporary folder (Ray's socket paths must be short); every process started
    from it is ended afterwards, and it fails if one outlived its SIGTERM."""
    folder = Path(tempfile.mkdtemp(prefix="rlray-", dir="/tmp"))
    try:
        yield folder
    finally:
        left = _end(None, folder)
        shutil.rmtree(folder, ignore_errors=True)
        assert not left, f"processes left behind: {sorted(left)}"


@pytest.fixture
def ray_folder() -> Iterator[Path]:
    """A folder for a Ray that the test's driver starts itself (no address)."""
    with _folder() as folder:
        yield folder


@pytest.fixture(scope="module")
def ray_head() -> Iterator[tuple[str, dict[str, str], Path]]:
    """A Ray head on 127.0.0.1 (2 CPUs, no dashboard): (its address, a driver's env, its
    folder), stopped after this module's tests."""
    with _folder() as folder:
        env = _ray_env(folder)
        address = f"127.0.0.1:{_free_port()}"
        ray = str(Path(sys.executable).parent / "ray")
        head = subprocess.run(
            [ray, "start", "--head", "--node-ip-address", "127.0.0.1", "--port",
             address.rsplit(":", 1)[1], "--num-cpus", "2", "--include-dashboard=false",
             "--disable-usage-stats", "--temp-dir", str(folder / "ray")],
            env=env, capture_output=True, text=True, timeout=120, start_new_session=True)
        # `ray start` leaves its daemons in its process group; workers are their children
        groups = {pgid for _, pgid, cmd, _ in _table().values() if str(folder) in cmd}
        try:
            assert head.returncode == 0, head.stdout + head.stderr
            yield address, env, folder
        finally:
            for group in groups:
                _end(group, folder, grace=1.0)


def _ray_sweep(tmp: Path, env: dict[str, str], *args: str) -> subprocess.Popen:
    """``python -m rlstudy sweep --executor ray ...`` on the tiny profile, started."""
    cmd = [sys.executable, "-m", "rlstudy", "sweep", "--root", str(tmp), "--notebooks",
           str(NOTEBOOKS), "--profile", "tiny", "--executor", "ray", *args]
    return subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)


def _outcome(sweep: subprocess.Popen, kill_worker_of: str | None = None,
             folder: Path | None = None) -> tuple[int, str, str]:
    """(exit code, stdout, stderr) of a started sweep, after killing the Ray worker that
    runs ``kill_worker_of`` (a run name) once its papermill is up."""
    try:
        if kill_worker_of is not None and folder is not None:
            _kill_worker_of(kill_worker_of, folder)
        out, err = sweep.communicate(timeout=300)
    finally:
        sweep.kill()
    return sweep.returncode, out, err


def _kill_worker_of(run: str, folder: Path, timeout: float = 120) -> int:
    """SIGKILL the Ray worker whose papermill runs ``run`` (once papermill is up); its pid."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        procs = _table()
        for ppid, _, cmd, cwd in procs.values():
            if ("papermill" in cmd and f"{run}.yaml" in cmd and cwd.startswith(str(folder))
                    and procs.get(ppid, (0, 0, "", ""))[2].startswith("ray::")):
                os.kill(ppid, signal.SIGKILL)
                return ppid
        time.sleep(0.1)
    raise AssertionError(f"no papermill of {run} under a Ray worker within {timeout} s")


# ---------------------------------------------------------------- fast: no Ray started


def test_without_ray_the_sweep_says_how_to_install_it(monkeypatch, capsys):
    monkeypatch.setattr(ray_executor.importlib.util, "find_spec", lambda name: None)
    assert main(["sweep", "--executor", "ray", "--address", "127.0.0.1:6379"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "make setup-ray" in err and "Ray is not installed" in err


def test_run_files_come_back_meta_json_last(tmp_path: Path):
    out = tmp_path / "run"
    out.mkdir()
    (out / "evaluation.csv").write_text("stale\n")  # an earlier run's, not this one's
    files = {"returns.csv": b"seed\n0\n", "run.log": b"log\n", "meta.json": b"{}\n"}
    store_run_files(out, files, complete=False)  # papermill failed: no meta.json
    assert sorted(p.name for p in out.iterdir()) == ["evaluation.csv", "returns.csv", "run.log"]
    store_run_files(out, files, complete=True)
    assert sorted(p.name for p in out.iterdir()) == ["meta.json", "returns.csv", "run.log"]
    assert (out / "returns.csv").read_bytes() == b"seed\n0\n"
    with pytest.raises(ValueError, match="outside its run folder"):
        store_run_files(out, {"../x": b""}, complete=True)


# ---------------------------------------------------------------- slow: Ray and papermill


@needs_ray
@pytest.mark.slow
def test_a_sweep_on_a_ray_head_matches_the_local_sweep(tmp_path: Path, capsys, ray_head):
    """Same files, same returns; one worker killed mid-run is retried by Ray."""
    address, env, folder = ray_head
    tmp = _tree(tmp_path, {"dqn/cartpole/a.yaml": DQN, "reinforce/cartpole/b.yaml": REINFORCE,
                           "dqn/cartpole/c.yaml": DERIVED})
    rc, local_out = _sweep(tmp, capsys, "--reports-root", "local")
    assert rc == 0, local_out
    rc, out, err = _outcome(_ray_sweep(tmp, env, "--address", address, "--reports-root", "ray",
                                       "--max-retries", "1"), "dqn/cartpole/a", folder)
    assert rc == 0, out + err
    assert "to run, as Ray tasks on 127.0.0.1:" in out
    assert _ran(out) == _ran(local_out) == ["dqn/cartpole/a", "dqn/cartpole/c",
                                            "reinforce/cartpole/b"]
    assert "total: 3 done, 0 failed" in out and "regret" in out
    for name in ("dqn/cartpole/a", "reinforce/cartpole/b", "dqn/cartpole/c"):
        mine, theirs = (tmp / root / "profiles/tiny/runs" / name for root in ("ray", "local"))
        want = RUN_FILES if name != "dqn/cartpole/c" else [
            f for f in RUN_FILES if f != "run.ipynb"]  # a derived run executes no notebook
        files = sorted(p.name for p in mine.iterdir() if p.name != ".run.lock")  # the sweep's lock
        assert files == want, name
        for f in ("returns.csv", "evaluation.csv"):
            pd.testing.assert_frame_equal(pd.read_csv(mine / f), pd.read_csv(theirs / f))
        meta, ref = (json.loads((d / "meta.json").read_text()) for d in (mine, theirs))
        for key in ("inputs_hash", "config", "seeds", "params_file", "notebook", "profile"):
            assert meta.get(key) == ref.get(key), (name, key)
    assert not list((tmp / "ray").rglob(".tmp-*"))

    rc, out, err = _outcome(_ray_sweep(tmp, env, "--address", address, "--reports-root", "ray"))
    assert rc == 0 and "3 up to date, 0 to run" in out, out + err
    assert _ran(out) == []


@needs_ray
@pytest.mark.slow
def test_a_killed_worker_leaves_its_run_not_done(tmp_path: Path, ray_folder: Path, ray_head):
    """No address: the driver starts a local Ray. No retries: the run killed mid-way is
    listed as failed without meta.json, the other run is done, the next sweep (on the head)
    redoes it."""
    env = _ray_env(ray_folder)
    tmp = _tree(tmp_path, {"dqn/cartpole/a.yaml": DQN, "reinforce/cartpole/b.yaml": REINFORCE})
    runs = tmp / "reports/profiles/tiny/runs"
    rc, out, err = _outcome(_ray_sweep(tmp, env, "--max-retries", "0"), "dqn/cartpole/a",
                            ray_folder)
    assert rc == 1, out + err
    assert "as Ray tasks on a local Ray" in out
    assert "total: 1 done, 1 failed" in out
    failed = [(name, rest) for status, name, rest in _finished(out) if status == "FAILED"]
    assert len(failed) == 1 and failed[0][0] == "dqn/cartpole/a" and "Worker" in failed[0][1], out
    assert not (runs / "dqn/cartpole/a/meta.json").exists()
    assert (runs / "reinforce/cartpole/b/meta.json").is_file()
    assert "dqn/cartpole/a: ray: " in out.split("failed run:", 1)[1]

    address, head_env, _ = ray_head
    rc, out, err = _outcome(_ray_sweep(tmp, head_env, "--address", address))
    assert rc == 0, out + err
    assert "1 up to date, 1 to run" in out and _ran(out) == ["dqn/cartpole/a"]
    assert (runs / "dqn/cartpole/a/meta.json").is_file()
