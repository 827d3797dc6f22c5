"""A run's results and its files: returns.csv and meta.json, written atomically. No torch here."""

from __future__ import annotations

import hashlib
import json
import os
import platform
import subprocess
import tempfile
from dataclasses import dataclass, field
from datetime import datetime, timezone
from importlib import metadata
from pathlib import Path
from typing import Any

import pandas as pd

__all__ = ["RunResult", "RETURN_COLUMNS", "save_run", "load_run", "is_done", "provenance",
           "machine", "cpu_facts", "VECTOR_FLAGS", "KERNEL_ENV", "kernel_env",
           "git_commit", "package_versions",
           "atomic_write_text", "load_evaluation", "DATA_FILES", "file_digests", "damaged"]

RETURN_COLUMNS = ["seed", "episode", "return", "length"]
PACKAGES = ["rlstudy", "torch", "gymnasium", "numpy", "pandas", "matplotlib", "seaborn",
            "papermill", "nbconvert", "weasyprint"]


@dataclass
class RunResult:
    """What :func:`rlstudy.train` returns.

    ``returns``: one row per (seed, episode): seed, episode, return, length, terminated.
    ``evaluation``: one row per (seed, eval episode) when ``eval_episodes > 0``, else None.
    """

    config: Any  # the Config that was trained
    returns: pd.DataFrame
    wall_time_s: float
    device: str
    seed_steps: int  # env steps summed over seeds
    evaluation: pd.DataFrame | None = None
    extras: dict[str, Any] = field(default_factory=dict)


def git_commit(cwd: str | Path | None = None) -> str | None:
    """The current commit hash, with '-dirty' when tracked files outside reports/ have
    changes (a sweep rewrites the committed run folders under reports/), or None."""
    try:
        run = lambda *a: subprocess.run(["git", *a], cwd=cwd, capture_output=True, text=True,  # noqa: E731
                                        timeout=10, check=True).stdout.strip()
        sha = run("rev-parse", "HEAD")
        dirty = run("status", "--porcelain", "--untracked-files=no", "--", ":/",
                    ":(top,exclude)reports")
        return sha + ("-dirty" if dirty else "")
    except (OSError, subprocess.SubprocessError):
        return None


def package_versions() -> dict[str, str]:
    out = {"python": platform.python_version()}
    for name in PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            pass
    return out


#: the vector extensions that decide how a float reduction or a libm call rounds here
VECTOR_FLAGS = ("avx2", "avx512f", "avx512_bf16", "amx_bf16", "amx_tile")


def cpu_facts(cpuinfo: str | Path = "/proc/cpuinfo") -> dict[str, Any]:
    """{'cpu': model name, 'vector': the :data:`VECTOR_FLAGS` it has} from a Linux cpuinfo
    file ({} where there is none): the same code and seed give the same returns on one kind
    of CPU, not always across kinds (numpy's and torch's kernels follow the vector width)."""
    try:
        text = Path(cpuinfo).read_text()
    except OSError:
        return {}
    fields: dict[str, str] = {}
    for line in text.splitlines():
        key, _, value = line.partition(":")
        fields.setdefault(key.strip(), value.strip())
    flags = set(fields.get("flags", "").split())
    return {"cpu": fields.get("model name", ""), "vector": [f for f in VECTOR_FLAGS if f in flags]}


#: environment variables that choose the kernels numpy's and torch's BLAS run, and so how they
#: round: the same code and seed under another value can part after a few episodes (measured:
#: OPENBLAS_CORETYPE=Haswell against OpenBLAS's own choice on an AVX-512 CPU, DQN Acrobot)
KERNEL_ENV = ("OPENBLAS_CORETYPE", "OPENBLAS_NUM_THREADS", "MKL_CBWR", "MKL_ENABLE_INSTRUCTIONS",
              "ATEN_CPU_CAPABILITY", "NPY_DISABLE_CPU_FEATURES", "OMP_NUM_THREADS")


def kernel_env() -> dict[str, str]:
    """The :data:`KERNEL_ENV` variables set in this process's environment."""
    return {k: os.environ[k] for k in KERNEL_ENV if k in os.environ}


def machine() -> dict[str, Any]:
    """This machine as meta.json records it: platform, processor, CPUs, :func:`cpu_facts` and
    the kernel settings of the environment (:func:`kernel_env`, where any is set)."""
    env = kernel_env()
    return {"platform": platform.platform(), "processor": platform.machine(),
            "cpus": os.cpu_count(), **cpu_facts(), **({"kernel_env": env} if env else {})}


def provenance() -> dict[str, Any]:
    """Commit, versions, machine and time of day, for meta.json."""
    return {
        "git_commit": git_commit(Path(__file__).resolve().parent),
        "versions": package_versions(),
        "machine": machine(),
        "finished_at": datetime.now(timezone.utc).isoformat(timespec="seconds"),
    }


def atomic_write_text(path: Path, text: str | bytes) -> None:
    """Write ``text`` (or bytes) to a temp file beside ``path``, then rename it into place."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=".tmp-", dir=path.parent)
    try:
        with os.fdopen(fd, "wb" if isinstance(text, bytes) else "w") as fh:
            fh.write(text)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; give the usual file mode
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def save_run(result: RunResult, out_dir: str | Path, config: dict[str, Any],
             config_hash: str, extra_meta: dict[str, Any] | None = None) -> Path:
    """Write returns.csv (and evaluation.csv) then meta.json into ``out_dir``.

    meta.json is written last and atomically: a directory without it is not a finished run.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    (out / "meta.json").unlink(missing_ok=True)
    atomic_write_text(out / "returns.csv", result.returns.to_csv(index=False))
    if result.evaluation is not None:
        atomic_write_text(out / "evaluation.csv", result.evaluation.to_csv(index=False))
    else:
        (out / "evaluation.csv").unlink(missing_ok=True)  # a stale one from an earlier run
    meta = {
        "config": config,
        "config_hash": config_hash,
        "seeds": list(config.get("seeds", [])),
        "wall_time_s": round(result.wall_time_s, 3),
        "device": result.device,
        "seed_steps": result.seed_steps,
        "files": file_digests(out),
        **provenance(),
        **(extra_meta or {}),
    }
    atomic_write_text(out / "meta.json", json.dumps(meta, indent=2, sort_keys=True) + "\n")
    return out


#: the files of a run that hold its data; meta.json records their sha256 (``files``)
DATA_FILES = ("returns.csv", "evaluation.csv")


def file_digests(run_dir: str | Path) -> dict[str, str]:
    """{file name: sha256 hex} of the :data:`DATA_FILES` present in ``run_dir``."""
    d = Path(run_dir)
    return {name: hashlib.sha256((d / name).read_bytes()).hexdigest()
            for name in DATA_FILES if (d / name).is_file()}


def damaged(run_dir: str | Path, meta: dict[str, Any], shown_as: str | Path | None = None
            ) -> str | None:
    """Why a finished run's data files are not those it wrote (one line naming the file and
    how to restore it), or None: each file meta.json's ``files`` records is there with the
    bytes it had. A record without ``files`` (written before they were recorded) is not
    checked. ``shown_as``: the folder as the line names it (default ``run_dir``)."""
    recorded = meta.get("files")
    if not isinstance(recorded, dict):
        return None
    d = Path(run_dir)
    now = file_digests(d)
    for name, digest in sorted(recorded.items()):
        if now.get(name) != digest:
            path = Path(shown_as if shown_as is not None else d) / name
            what = ("is missing" if name not in now else
                    "differs from the sha256 its meta.json records")
            return (f"{path.as_posix()} {what} (damaged): restore it with `git checkout -- "
                    f"{path.as_posix()}`, or retrain the run")
    return None


def is_done(run_dir: str | Path) -> bool:
    """A run is finished exactly when its meta.json is in place."""
    return (Path(run_dir) / "meta.json").is_file()


def load_run(run_dir: str | Path) -> tuple[pd.DataFrame, dict[str, Any]]:
    """(returns DataFrame, meta dict) of a finished run directory."""
    d = Path(run_dir)
    if not is_done(d):
        raise FileNotFoundError(f"{d}: not a finished run (no meta.json)")
    meta = json.loads((d / "meta.json").read_text())
    returns = pd.read_csv(d / "returns.csv")
    return returns, meta


def load_evaluation(run_dir: str | Path) -> pd.DataFrame | None:
    """A finished run's evaluation.csv (seed, eval_episode, return, length), or None if it has
    none."""
    path = Path(run_dir) / "evaluation.csv"
    return pd.read_csv(path) if is_done(run_dir) and path.is_file() else None
