"""Where things live: params file <-> run id <-> run folder, per profile (the one home).

A params file ``params/<algorithm>/<env>/<name>.yaml`` (or ``params/ablations/<what>/<name>.yaml``)
has the run id ``<algorithm>/<env>/<name>``. A variant of the study (a YAML in
``params/variants/``, e.g. the replica of the original's code) runs the same params files
under the run id ``<variant>/<run id>``. A run's folder is ``<profile root>/runs/<run id>``,
where the profile root is ``reports/`` for the full profile and
``reports/profiles/<profile>/`` for any other; the profile's report is written to its root.
``params/profiles/`` and ``params/variants/`` hold settings, not runs.

The project root (:func:`project_root`) is where relative paths of a notebook parameter
resolve, wherever the kernel was started: JupyterLab starts it in ``notebooks/``.
Interactive runs go under ``reports/scratch/`` (:data:`SCRATCH`), which git ignores and
no report reads.
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["FULL_PROFILE", "SCRATCH", "ROOT_ENV", "project_root", "resolve", "SETTINGS_FOLDERS",
           "profile_names", "profile_root", "runs_root", "run_dir", "run_id", "params_files",
           "variant_run_id", "relative_path", "STUDY_EXTRAS", "study_extra"]

FULL_PROFILE = "full"
#: Where interactive runs go (relative to the project root): git ignores it, no report reads it.
SCRATCH = "reports/scratch"
#: An environment variable naming the project root, which then wins over every other guess.
ROOT_ENV = "RLSTUDY_ROOT"
#: Folders of params/ that hold settings (profiles, variants, the confirmatory plan), not params
#: files of runs.
SETTINGS_FOLDERS = ("profiles", "variants", "confirm")


def profile_names(params_root: str | Path = "params") -> list[str]:
    """The profiles a user may name: params/profiles/<name>.yaml, sorted."""
    return sorted(q.stem for q in (Path(params_root) / "profiles").glob("*.yaml"))


def profile_root(profile: str, reports: str | Path = "reports") -> Path:
    """reports/ for the full profile, reports/profiles/<profile>/ for any other."""
    reports = Path(reports)
    return reports if profile == FULL_PROFILE else reports / "profiles" / profile


def runs_root(profile: str, reports: str | Path = "reports") -> Path:
    """The folder holding a profile's run folders: <profile root>/runs."""
    return profile_root(profile, reports) / "runs"


def run_dir(run_id: str, profile: str, reports: str | Path = "reports") -> Path:
    """The folder of run ``run_id`` in ``profile``."""
    return runs_root(profile, reports) / run_id


def run_id(params_file: Path, params_root: Path) -> str:
    """``params/dqn/cartpole/x.yaml`` -> ``dqn/cartpole/x``."""
    return params_file.relative_to(params_root).with_suffix("").as_posix()


def variant_run_id(variant: str, base: str) -> str:
    """The run id of params file run ``base`` under ``variant``: ``replica/dqn/cartpole/x``."""
    return f"{variant}/{base}"


def params_files(params_root: str | Path) -> list[Path]:
    """Every params file of a run under ``params_root`` (not profiles/ or variants/), sorted."""
    root = Path(params_root)
    return sorted(p for p in root.rglob("*.yaml")
                  if p.relative_to(root).parts[0] not in SETTINGS_FOLDERS)


def relative_path(path: Path, root: Path) -> str:
    """``path`` relative to ``root`` when it lies below it, else absolute (both resolved)."""
    try:
        return path.resolve().relative_to(root.resolve()).as_posix()
    except ValueError:
        return str(path.resolve())


def _is_project(folder: Path) -> bool:
    """A folder laid out as this project: it holds params/ (a checkout, the root a sweep
    runs papermill in, or the folder a Ray worker lays a run out in)."""
    return (folder / "params").is_dir()


def project_root(start: str | Path | None = None) -> Path:
    """The project's root folder, absolute: ``$RLSTUDY_ROOT`` if set; else the nearest of
    ``start`` (default: the working directory) and its parents that holds ``params/`` (so a
    kernel started in ``notebooks/`` finds the checkout above it, and a sweep's papermill,
    started in the project root, keeps it); else
    the checkout this package is installed from (editable install: ``lib/rlstudy`` -> the
    folder two above); else ``start`` itself."""
    env = os.environ.get(ROOT_ENV)
    if env:
        return Path(env).expanduser().resolve()
    here = Path(start if start is not None else Path.cwd()).resolve()
    for folder in (here, *here.parents):
        if _is_project(folder):
            return folder
    package_checkout = Path(__file__).resolve().parents[2]
    if _is_project(package_checkout):
        return package_checkout
    return here


def resolve(path: str | Path, root: str | Path | None = None) -> Path:
    """``path`` if absolute, else ``path`` below ``root`` (default :func:`project_root`):
    a notebook parameter or a library default means the same file from any folder."""
    p = Path(path).expanduser()
    return p if p.is_absolute() else Path(root if root is not None else project_root()) / p


#: Runs of the study that fill no table row and no figure, by run-id glob: the uniform random
#: policy (the yardstick for seeds that never learn) and table rows' configurations on fresh
#: seeds (a "best row" claim checked on seeds that did not pick the row).
STUDY_EXTRAS = ("uniform/*", "*-fresh")


def study_extra(run_id: str) -> bool:
    """Whether ``run_id`` is one of :data:`STUDY_EXTRAS` (part of the study, not a user's run)."""
    import fnmatch

    return any(fnmatch.fnmatch(run_id, g) for g in STUDY_EXTRAS)
