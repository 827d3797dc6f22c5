"""``python -m rlstudy sweep``: every params file through its notebook, cached and parallel.

Layout. ``params/<algorithm>/<env>/<name>.yaml`` runs through ``notebooks/<algorithm>.ipynb``
(the notebook of the file's ``algorithm``, so ``params/ablations/...`` files work alike)
into ``reports/runs/<algorithm>/<env>/<name>/`` (profile ``full``) or
``reports/profiles/<profile>/runs/<algorithm>/<env>/<name>/`` (any other profile), which
then holds run.ipynb (the executed notebook), run.log (papermill's output), returns.csv,
meta.json and curve.png. ``params/profiles/`` holds the profiles, not runs.

Notebook parameters. The sweep calls papermill with ``-p params_file PATH`` plus a YAML of
the other notebook parameters (``-y``): ``out_dir``, ``threads``, ``run_meta`` and the
profile's budget overrides (``episodes``, ``seeds``; ``eval_episodes`` goes in as a config
field). In the notebook, :func:`notebook_config` builds the config: every name papermill
injected that is not one of :data:`NOTEBOOK_PARAMETERS` is a config field, so
``papermill ... -f params/dqn/cartpole/x.yaml`` (a whole params file as parameters) works
as well, and a misspelt parameter fails with the library's one-line ConfigError instead of
papermill's mere warning.

Cache. A run is up to date when its meta.json exists and records the same
``inputs_hash``: a SHA-256 over the content of

- the params file (its parsed YAML, so comments and layout do not count),
- the profile's overrides,
- the notebook's cells (type and source; not outputs or metadata),
- the resolved config (every field, defaults included),
- the code of the library's training modules (:data:`HASHED_MODULES`: envs, nets, stacked,
  buffers, exploration, agents, train), each module's AST without docstrings, keyed by
  module name: editing the report, the plots, the metrics, the config's messages, the
  sweep's scheduling, any docstring or comment, or moving a module that keeps its name
  does not invalidate finished runs,
- ``environment.txt`` (the pinned dependency versions).

Only file contents and paths relative to the project enter the hash (no mtimes, no
absolute paths), so a fresh clone with committed results re-runs nothing. A run derived
with ``results_from`` (it takes its seeds' rows from another params file's run instead of
training) hashes its own params file, the profile and its source run's ``inputs_hash``.

Atomicity. A run is done exactly when meta.json is in place (``save_run`` writes it last,
by rename). The sweep removes a run's meta.json before starting it and after any failure,
so a run killed mid-way is simply redone by the next call.

Scheduling. ``--jobs`` papermill processes at a time, each on one thread (``threads: 1``
and OMP_, MKL_ and OPENBLAS_NUM_THREADS=1), the most expensive runs first (estimated from
algorithm, env, episodes and seeds); a derived run waits for its source. ``--executor ray``
runs the same notebooks as Ray tasks instead (:mod:`rlstudy.ray_executor`); the books above
(order, cache, meta.json, progress lines, failures) are :func:`execute`'s, whichever runs them.
"""

from __future__ import annotations

import argparse
import ast
import contextlib
import fcntl
import fnmatch
import hashlib
import json
import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal, Protocol

import yaml

from rlstudy.config import Config, ConfigError, config_hash, config_to_dict, load_config
from rlstudy.layout import (FULL_PROFILE, params_files, relative_path, run_dir, run_id,
                            variant_run_id)

__all__ = ["BUDGET_FIELDS",
           "load_profile", "code_digest", "module_file", "module_digests", "library_digest", "notebook_digest", "params_digest", "plan",
           "run_sweep", "add_parser", "Run", "PapermillJob", "papermill_job", "papermill_env",
           "Ended", "Executor", "LocalExecutor", "execute", "relative_path"]

#: The only fields a profile may override.
BUDGET_FIELDS = ("episodes", "seeds", "eval_episodes")
#: The library modules a run's numbers come from, by module name: only their code (AST without
#: docstrings) enters the inputs hash, so editing the report, claims, plots, metrics, the CLI
#: or the sweep itself, or a docstring or comment anywhere, does not invalidate finished runs
#: (curve.png is a preview; the report draws from returns.csv). config.py is not among them:
#: the resolved config itself (every field, defaults included) enters the hash instead.
HASHED_MODULES = ("rlstudy.envs", "rlstudy.nets", "rlstudy.stacked", "rlstudy.buffers",
                  "rlstudy.exploration", "rlstudy.train", "rlstudy.agents",
                  "rlstudy.agents.dqn", "rlstudy.agents.reinforce")

# Rough cost model for longest-first scheduling: seconds per episode of a one-seed stack on
# one core, fitted to the full profile's wall times of December 2026 (2-core Xeon, the
# features-first DQN step); S seeds cost S**0.9 times as much (the stack amortises little
# once the gradient step dominates).
_SECONDS_PER_EPISODE = {("dqn", "CartPole-v1"): 0.18, ("dqn", "Acrobot-v1"): 0.07,
                        ("reinforce", "CartPole-v1"): 0.006, ("reinforce", "Acrobot-v1"): 0.016}


# --------------------------------------------------------------------------- hashing


def _sha(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def _canonical(obj: Any) -> bytes:
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), default=str).encode()


def _strip_docstrings(tree: ast.AST) -> ast.AST:
    """``tree`` without its string-literal statements (docstrings, field docstrings)."""
    for node in ast.walk(tree):
        body = getattr(node, "body", None)
        if isinstance(body, list):
            kept = [n for n in body if not (isinstance(n, ast.Expr) and
                                            isinstance(n.value, ast.Constant) and
                                            isinstance(n.value.value, str))]
            node.body = kept or [ast.Pass()]  # type: ignore[attr-defined]
    return tree


def code_digest(source: str) -> str:
    """SHA-256 of a module's code: its AST with docstrings dropped (comments and layout never
    enter an AST), so only an edit that changes what runs changes the digest."""
    tree = _strip_docstrings(ast.parse(source))
    return _sha(ast.dump(tree, annotate_fields=False, include_attributes=False).encode())


def module_file(name: str, package_dir: str | Path | None = None) -> Path:
    """The source file of module ``name`` (``rlstudy.a.b``) in the package at ``package_dir``
    (default: this one): ``a/b.py`` or ``a/b/__init__.py``."""
    root = Path(package_dir) if package_dir else Path(__file__).resolve().parent
    parts = name.split(".")[1:]
    for path in (root.joinpath(*parts).with_suffix(".py") if parts else None,
                 root.joinpath(*parts, "__init__.py")):
        if path is not None and path.is_file():
            return path
    raise FileNotFoundError(f"no module {name} under {root}")


def module_digests(package_dir: str | Path | None = None) -> dict[str, str]:
    """{module name: :func:`code_digest`} of every module in :data:`HASHED_MODULES`."""
    return {name: code_digest(module_file(name, package_dir).read_text())
            for name in HASHED_MODULES}


def library_digest(package_dir: str | Path | None = None) -> str:
    """One SHA-256 over :func:`module_digests`: the code of the training modules, keyed by
    module name (not file path), so moving a module that keeps its name changes nothing."""
    return _sha(_canonical(module_digests(package_dir)))


def notebook_digest(path: str | Path) -> str:
    """SHA-256 over a notebook's cells (type and source only)."""
    nb = json.loads(Path(path).read_text())
    cells = [(c.get("cell_type"), "".join(c.get("source", "")) if isinstance(c.get("source"), list)
              else c.get("source", "")) for c in nb.get("cells", [])]
    return _sha(_canonical(cells))


def params_digest(path: str | Path) -> str:
    """SHA-256 of a params file's parsed YAML (its raw bytes if it does not parse)."""
    data = Path(path).read_bytes()
    try:
        return _sha(_canonical(yaml.safe_load(data)))
    except yaml.YAMLError:
        return _sha(data)


def _file_digest(path: Path) -> str:
    return _sha(path.read_bytes().replace(b"\r\n", b"\n")) if path.is_file() else "missing"


# --------------------------------------------------------------------------- profiles


def _profile_error(source: str, message: str) -> ConfigError:
    return ConfigError(f"{source}: {message}")


def load_profile(spec: str, params_root: str | Path = "params") -> tuple[str, dict[str, Any]]:
    """(name, budget overrides) of a profile given by name (params/profiles/NAME.yaml) or path.

    A profile may only set :data:`BUDGET_FIELDS`; anything else is a ConfigError.
    """
    profiles = Path(params_root) / "profiles"
    if spec.endswith((".yaml", ".yml")) or os.sep in spec or "/" in spec:
        path = Path(spec)
    else:
        path = profiles / f"{spec}.yaml"
    if not path.is_file():
        have = ", ".join(sorted(q.stem for q in profiles.glob("*.yaml"))) or "none"
        raise ConfigError(f"no such profile {spec!r} ({path}); profiles in {profiles}: {have}")
    source = str(path)
    try:
        raw = yaml.safe_load(path.read_text())
    except yaml.YAMLError as err:
        raise _profile_error(source, f"malformed YAML: {getattr(err, 'problem', err)}") from None
    raw = {} if raw is None else raw
    if not isinstance(raw, dict):
        raise _profile_error(source, f"expected a mapping, got {type(raw).__name__}")
    for key, value in raw.items():
        if key not in BUDGET_FIELDS:
            raise _profile_error(source, f"field '{key}': a profile may only override budget "
                                         f"fields ({', '.join(BUDGET_FIELDS)})")
        if key == "seeds":
            ok = (isinstance(value, list) and value and len(set(value)) == len(value) and
                  all(isinstance(s, int) and not isinstance(s, bool) and s >= 0 for s in value))
            if not ok:
                raise _profile_error(source, f"field 'seeds': expected a list of distinct "
                                             f"integers >= 0, got {value!r}")
        else:
            lo = 1 if key == "episodes" else 0
            if isinstance(value, bool) or not isinstance(value, int) or value < lo:
                raise _profile_error(source, f"field '{key}': expected an integer >= {lo}, "
                                             f"got {value!r}")
    return path.stem, dict(raw)


# --------------------------------------------------------------------------- planning


@dataclass(eq=False)
class Run:
    """One params file of the sweep and where its results go."""

    name: str  # e.g. "dqn/cartpole/type1-softmax-t1-lr1e-4" (relative to the params root)
    params: Path
    notebook: Path
    out_dir: Path
    cfg: Config | None = None  # None when the file does not load (the notebook reports why)
    error: str | None = None  # why it does not load
    source: Run | None = None  # results_from: the run whose seeds this one takes
    source_error: str | None = None  # a results_from that cannot be honoured
    inputs: dict[str, str] = field(default_factory=dict)
    inputs_hash: str = ""
    cost: float = 0.0
    variant: str | None = None  # the variant this run belongs to (None: the study itself)
    fields: dict[str, Any] = field(default_factory=dict)  # the variant's config fields

    @property
    def derived(self) -> bool:
        """Takes its seeds from another run (a variant's run always trains its own)."""
        return self.cfg is not None and self.cfg.results_from is not None and \
            self.variant is None

    @property
    def log(self) -> Path:
        return self.out_dir / "run.log"

    @property
    def executed(self) -> Path:
        return self.out_dir / "run.ipynb"


@dataclass(frozen=True)
class Variant:
    """A variant of the study (``params/variants/<name>.yaml``): config fields set on top of
    every covered params file, per algorithm. ``of: table_rows`` covers the files that
    reproduce a table row; ``of: all`` every params file."""

    name: str
    path: Path
    of: Literal["table_rows", "all"]
    fields: dict[str, dict[str, Any]]  # algorithm -> {field: value}

    def covers(self, cfg: Config | None) -> bool:
        """Whether a params file (its config; None: it does not load) is one of this variant's."""
        return cfg is not None and (self.of == "all" or cfg.table is not None)


def load_variants(params_root: str | Path) -> list[Variant]:
    """Every variant in ``params_root/variants/`` (sorted by name); ConfigError if one is bad.

    Its config fields are checked against each params file when the runs are planned.
    """
    out = []
    for path in sorted((Path(params_root) / "variants").glob("*.yaml")):
        source = str(path)
        try:
            raw = yaml.safe_load(path.read_text())
        except yaml.YAMLError as err:
            raise ConfigError(f"{source}: malformed YAML: {getattr(err, 'problem', err)}") from None
        raw = {} if raw is None else raw
        if not isinstance(raw, dict):
            raise ConfigError(f"{source}: expected a mapping, got {type(raw).__name__}")
        of = raw.get("of", "all")
        if of not in ("table_rows", "all"):
            raise ConfigError(f"{source}: field 'of': {of!r} is not allowed; use table_rows or all")
        fields: dict[str, dict[str, Any]] = {}
        for key, value in raw.items():
            if key == "of":
                continue
            if key not in ("dqn", "reinforce") or not isinstance(value, dict):
                raise ConfigError(f"{source}: field '{key}': a variant sets 'of' and, under "
                                  "'dqn' or 'reinforce', config fields (a mapping)")
            bad = sorted(set(value) & {"algorithm", "env", "seeds", "episodes", "table", "row"})
            if bad:
                raise ConfigError(f"{source}: field '{key}.{bad[0]}': a variant may not change "
                                  "what a params file is (algorithm, env, budget, table row)")
            fields[key] = dict(value)
        out.append(Variant(path.stem, path, of, fields))
    return out


def _variant_run(variant: Variant, base: Run, overrides: dict[str, Any], profile: str,
                 reports_root: Path) -> Run:
    """``base``'s params file under ``variant``: its own run id and folder, trained itself."""
    assert base.cfg is not None
    name = variant_run_id(variant.name, base.name)
    fields = variant.fields.get(base.cfg.algorithm, {})
    run = Run(name=name, params=base.params, notebook=base.notebook,
              out_dir=run_dir(name, profile, reports_root), variant=variant.name, fields=fields)
    try:
        run.cfg = load_config(base.params, **overrides, **fields)
    except ConfigError as err:
        run.error = f"{err} (with variant {variant.path})"
    run.cost = _estimate_cost(run.cfg)
    return run


def _estimate_cost(cfg: Config | None) -> float:
    if cfg is None:
        return 0.0
    per_episode = _SECONDS_PER_EPISODE.get((cfg.algorithm, cfg.env), 0.3)
    return cfg.episodes * len(cfg.seeds) ** 0.9 * per_episode


def plan(params_root: Path, reports_root: Path, notebooks: Path, profile: str,
         overrides: dict[str, Any], root: Path) -> list[Run]:
    """Every params file under ``params_root`` as a Run, then each variant's runs, with hashes."""
    lib = library_digest()
    env = _file_digest(root / "environment.txt")
    prof = _sha(_canonical(overrides))
    runs: list[Run] = []
    for path in params_files(params_root):
        name = run_id(path, params_root)
        run = Run(name=name, params=path, notebook=notebooks / f"{name.split('/')[0]}.ipynb",
                  out_dir=run_dir(name, profile, reports_root))
        try:
            run.cfg = load_config(path, **overrides)
            run.notebook = notebooks / f"{run.cfg.algorithm}.ipynb"
        except ConfigError as err:
            run.error = str(err)
        run.cost = _estimate_cost(run.cfg)
        runs.append(run)
    for variant in load_variants(params_root):
        runs += [_variant_run(variant, base, overrides, profile, reports_root)
                 for base in runs if base.variant is None and variant.covers(base.cfg)]
    by_path = {r.params.resolve(): r for r in runs}
    for run in runs:
        if run.derived:
            target = Path(run.cfg.results_from)
            target = target if target.is_absolute() else root / target
            src = by_path.get(target.resolve())
            run.source, run.source_error = src, _check_source(run, src, target)
        nb = _file_digest(run.notebook) if not run.notebook.is_file() else \
            notebook_digest(run.notebook)
        run.inputs = {"params": params_digest(run.params), "profile": prof,
                      "config": _sha(_canonical(config_to_dict(run.cfg))) if run.cfg else None}
        if run.variant is not None:
            run.inputs["variant"] = run.variant
        if not run.derived:
            run.inputs.update(notebook=nb, library=lib, environment=env)
    for run in runs:  # sources first: a derived run's hash includes its source's
        if not run.derived:
            run.inputs_hash = _sha(_canonical(run.inputs))
    for run in runs:
        if run.derived:
            run.inputs["source"] = run.source.inputs_hash if run.source else "missing"
            run.inputs_hash = _sha(_canonical(run.inputs))
    return runs


def _check_source(run: Run, src: Run | None, target: Path) -> str | None:
    what = f"results_from {run.cfg.results_from!r}"
    if src is None:
        return f"{what}: not a params file of this sweep ({target})"
    if src.cfg is None:
        return f"{what}: that params file does not load"
    if src.derived:
        return f"{what}: that run is itself derived; point at the run that trains"
    if config_hash(src.cfg) != config_hash(run.cfg):
        return (f"{what}: its training fields differ from this file's (config_hash "
                f"{config_hash(src.cfg)} != {config_hash(run.cfg)})")
    missing = sorted(set(run.cfg.seeds) - set(src.cfg.seeds))
    if missing:
        return f"{what}: it does not train seeds {missing}"
    return None


def _select(runs: list[Run], only: str | None, params_root: Path, root: Path) -> list[Run]:
    if not only:
        return list(runs)
    chosen = []
    for r in runs:
        names: tuple[str, ...] = (r.name, r.name + ".yaml")
        if r.variant is None:  # a variant's run shares its params file: match it by name only
            names += (relative_path(r.params, root), r.params.name, r.params.stem)
        if any(fnmatch.fnmatch(n, only) for n in names):
            chosen.append(r)
    for r in list(chosen):  # a derived run needs its source (skipped if up to date)
        if r.source is not None and r.source not in chosen:
            chosen.append(r.source)
    return chosen


def up_to_date(run: Run) -> bool:
    meta = run.out_dir / "meta.json"
    if not meta.is_file():
        return False
    try:
        return json.loads(meta.read_text()).get("inputs_hash") == run.inputs_hash
    except (OSError, ValueError):
        return False


# --------------------------------------------------------------------------- execution


@dataclass
class Outcome:
    run: Run
    ok: bool
    wall_s: float
    message: str = ""


def _summary(run: Run) -> str:
    """'regret m ± s over N seeds' from a finished run's files."""
    from rlstudy.results import load_run
    from rlstudy.runfiles import regret_line

    try:
        returns, meta = load_run(run.out_dir)
        return regret_line(returns, float(meta["config"]["optimal_return"]))
    except Exception as err:  # a summary must never fail the sweep
        return f"(no summary: {err})"


def _run_meta(run: Run, profile: str, root: Path) -> dict[str, Any]:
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
                              "run_meta": _run_meta(run, profile, root),
                              "episodes": None, "seeds": None}
    params.update(overrides)  # episodes, seeds (notebook parameters), eval_episodes (a field)
    params.update(run.fields)  # a variant's config fields
    return PapermillJob(relative_path(run.notebook, root), relative_path(run.params, root),
                        relative_path(run.out_dir, root), params)


def papermill_env() -> dict[str, str]:
    """The environment of a papermill process: one thread per math library, unbuffered."""
    return {**os.environ, "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
            "OPENBLAS_NUM_THREADS": "1", "PYTHONUNBUFFERED": "1"}


def _derive(run: Run, profile: str, root: Path) -> None:
    """Write a results_from run: its seeds' rows of the source run, and a meta.json saying so."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    from rlstudy.results import RunResult, load_evaluation, load_run
    from rlstudy.runfiles import write_run

    returns, src_meta = load_run(run.source.out_dir)
    mine = returns[returns["seed"].isin(run.cfg.seeds)].reset_index(drop=True)
    evaluation = load_evaluation(run.source.out_dir)
    if evaluation is not None:
        evaluation = evaluation[evaluation["seed"].isin(run.cfg.seeds)].reset_index(drop=True)
    result = RunResult(config=run.cfg, returns=mine, wall_time_s=0.0,
                       device=str(src_meta.get("device", "cpu")),
                       seed_steps=int(mine["length"].sum()), evaluation=evaluation)
    extra = {**_run_meta(run, profile, root),
             "results_from": {"params_file": relative_path(run.source.params, root),
                              "run_dir": relative_path(run.source.out_dir, root),
                              "inputs_hash": src_meta.get("inputs_hash"),
                              "seeds": list(src_meta.get("seeds", [])),
                              "wall_time_s": src_meta.get("wall_time_s")}}
    params_file = extra.pop("params_file")
    ax = write_run(result, run.cfg, run.out_dir, params_file, extra, title=run.name)
    plt.close(ax.figure)


def _log_error(run: Run, text: str) -> None:
    run.out_dir.mkdir(parents=True, exist_ok=True)
    run.log.write_text(text.rstrip() + "\n")


def _error_line(log: Path) -> str:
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


def _kill(proc: subprocess.Popen[bytes]) -> None:
    """End a papermill process we started and its kernel (its own process group)."""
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


def _fmt_line(status: str, run: Run, wall: float, detail: str) -> str:
    return f"{status:<7} {run.name:<48} {wall:>8.1f} s  {detail}"


@dataclass
class Ended:
    """A run whose notebook stopped: papermill's exit code (its files are in the run folder,
    meta.json last) and its wall time."""

    run: Run
    returncode: int
    wall_s: float


class Executor(Protocol):
    """Where a sweep's notebooks run. :func:`execute` keeps the books (order, derived runs,
    meta.json, progress lines); an executor only starts, waits for and stops papermill."""

    slots: int | None  # runs at a time (None: as many as it takes; it queues the rest)

    def describe(self) -> str: ...  # for the sweep's header line, e.g. "2 at a time"

    def open(self) -> None: ...  # before the first start

    def start(self, run: Run, job: PapermillJob) -> None: ...

    def wait(self, timeout: float) -> list[Ended]: ...  # runs that ended (blocks <= timeout)

    def stop(self) -> None: ...  # end every run still going (interrupted)

    def close(self) -> None: ...  # after the last run, or after stop


class LocalExecutor:
    """``jobs`` papermill processes at a time on this machine, each its own process group."""

    def __init__(self, jobs: int, root: Path) -> None:
        self.slots: int | None = jobs
        self.root = root
        self._running: dict[Run, tuple[subprocess.Popen[bytes], float, Any]] = {}

    def describe(self) -> str:
        return f"{self.slots} at a time"

    def open(self) -> None:
        pass

    def start(self, run: Run, job: PapermillJob) -> None:
        log = run.log.open("wb")
        proc = subprocess.Popen(job.command(self.root), cwd=self.root, stdout=log,
                                stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                env=papermill_env(), start_new_session=True)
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


def execute(todo: list[Run], executor: Executor, profile: str, overrides: dict[str, Any],
            root: Path, out: Any = None) -> list[Outcome]:
    """Run ``todo`` on ``executor`` (most expensive first; a derived run on this machine once
    its source is done); one line per run."""
    out = out or sys.stdout
    queue = sorted(todo, key=lambda r: (-r.cost, r.name))
    active: set[Run] = set()
    outcomes: dict[Run, Outcome] = {}

    def finish(o: Outcome) -> None:
        outcomes[o.run] = o
        if o.ok:
            print(_fmt_line("done", o.run, o.wall_s, o.message or _summary(o.run)), file=out,
                  flush=True)
        else:
            (o.run.out_dir / "meta.json").unlink(missing_ok=True)
            print(_fmt_line("FAILED", o.run, o.wall_s, o.message), file=out, flush=True)

    def start(run: Run) -> None:
        run.out_dir.mkdir(parents=True, exist_ok=True)
        (run.out_dir / "meta.json").unlink(missing_ok=True)
        if not run.notebook.is_file():
            folder = run.name.split("/")[0]
            _log_error(run, f"no notebook {run.notebook} for params folder {folder}")
            finish(Outcome(run, False, 0.0, f"no notebook {run.notebook}"))
            return
        executor.start(run, papermill_job(run, profile, overrides, root))
        active.add(run)

    def judge(e: Ended) -> None:
        run, rc, wall = e.run, e.returncode, e.wall_s
        done = rc == 0 and up_to_date(run)
        trained = _trained_config_mismatch(run) if done else None
        if done and trained is None:
            finish(Outcome(run, True, wall))
        elif trained is not None:
            _log_error(run, trained)
            finish(Outcome(run, False, wall, trained))
        else:
            why = _error_line(run.log) or f"papermill exited with {rc}"
            finish(Outcome(run, False, wall, why))

    def derive(run: Run) -> None:
        t = time.perf_counter()
        src = outcomes.get(run.source) if run.source else None
        if run.source_error or (src is not None and not src.ok):
            why = run.source_error or f"source run {run.source.name} failed"
            _log_error(run, why)
            finish(Outcome(run, False, 0.0, why))
            return
        try:
            run.out_dir.mkdir(parents=True, exist_ok=True)
            (run.out_dir / "meta.json").unlink(missing_ok=True)
            _derive(run, profile, root)
            run.log.write_text(f"seeds {list(run.cfg.seeds)} taken from "
                               f"{run.source.out_dir}\n")
        except Exception as err:
            _log_error(run, f"{type(err).__name__}: {err}")
            finish(Outcome(run, False, time.perf_counter() - t, f"{type(err).__name__}: {err}"))
            return
        finish(Outcome(run, True, time.perf_counter() - t,
                       f"{_summary(run)}, from {run.source.name}"))

    def on_term(signum: int, frame: Any) -> None:
        raise KeyboardInterrupt

    in_main = _is_main_thread()
    old_term: Any = None
    opened = False
    try:
        if any(not r.derived for r in queue):
            opened = True
            executor.open()
        if in_main:  # after open: Ray installs a SIGTERM handler of its own
            old_term = signal.getsignal(signal.SIGTERM)
            signal.signal(signal.SIGTERM, on_term)
        while queue or active:
            for run in list(queue):
                if run.derived:
                    waiting = run.source is not None and (run.source in active or
                                                          run.source in queue)
                    if not waiting:
                        queue.remove(run)
                        derive(run)
                elif executor.slots is None or len(active) < executor.slots:
                    queue.remove(run)
                    start(run)
            for e in executor.wait(0.2) if active else []:
                active.discard(e.run)
                judge(e)
    except KeyboardInterrupt:
        executor.stop()
        for run in active:
            (run.out_dir / "meta.json").unlink(missing_ok=True)
        raise
    finally:
        if old_term is not None:
            signal.signal(signal.SIGTERM, old_term)
        if opened:
            executor.close()
    return [outcomes[r] for r in todo if r in outcomes]


def _trained_config_mismatch(run: Run) -> str | None:
    """None if the notebook trained exactly the config the sweep planned, else why not."""
    trained = json.loads((run.out_dir / "meta.json").read_text()).get("config", {})
    planned = config_to_dict(run.cfg)
    diff = sorted(k for k in planned if k != "device" and trained.get(k) != planned[k])
    if not diff:
        return None
    shown = ", ".join(f"{k}={trained.get(k)!r} (planned {planned[k]!r})" for k in diff[:3])
    return f"the notebook trained another config than planned: {shown}"


def _is_main_thread() -> bool:
    import threading

    return threading.current_thread() is threading.main_thread()


def run_sweep(profile: str = FULL_PROFILE, jobs: int = 2, only: str | None = None,
              force: bool = False, root: str | Path = ".", params_root: str | Path = "params",
              reports_root: str | Path = "reports", notebooks: str | Path = "notebooks",
              dry_run: bool = False, out: Any = None, executor: Executor | None = None) -> int:
    """The sweep; returns the exit code (0: every selected run done, 1: some failed).

    ``executor`` runs the notebooks (default: ``jobs`` papermill processes on this machine).
    """
    out = out or sys.stdout
    root = Path(root).resolve()
    under = lambda p: Path(p) if Path(p).is_absolute() else root / p  # noqa: E731
    params_root, reports_root, notebooks = under(params_root), under(reports_root), under(notebooks)
    if jobs < 1:
        raise ConfigError(f"--jobs {jobs}: must be >= 1")
    executor = executor or LocalExecutor(jobs, root)
    pname, overrides = load_profile(profile, params_root)
    runs = plan(params_root, reports_root, notebooks, pname, overrides, root)
    selected = _select(runs, only, params_root, root)
    if not selected:
        print(f"no params file under {params_root} matches {only!r}", file=out)
        return 1
    todo = [r for r in selected if force or not up_to_date(r)]
    print(f"sweep: profile {pname} {overrides or '(as written)'}, {len(selected)} runs: "
          f"{len(selected) - len(todo)} up to date, {len(todo)} to run, {executor.describe()}",
          file=out, flush=True)
    if dry_run:
        for r in sorted(todo, key=lambda r: (-r.cost, r.name)):
            print(f"  would run {r.name} -> {relative_path(r.out_dir, root)}", file=out)
        return 0
    t = time.perf_counter()
    with _sweep_lock(reports_root, pname) as held:
        if not held:
            print(f"error: another sweep of profile {pname} is running on {reports_root}; "
                  "wait for it to finish", file=out)
            return 2
        outcomes = execute(todo, executor, pname, overrides, root, out)
    failed = [o for o in outcomes if not o.ok]
    print(f"total: {len(outcomes) - len(failed)} done, {len(failed)} failed, "
          f"{len(selected) - len(todo)} up to date, {time.perf_counter() - t:.1f} s",
          file=out, flush=True)
    if failed:
        print(f"{len(failed)} failed run(s):", file=out)
        for o in failed:
            nb = o.run.executed if o.run.executed.is_file() else "(none)"
            print(f"  {o.run.name}: {o.message}\n    log {relative_path(o.run.log, root)}\n"
                  f"    notebook {nb if nb == '(none)' else relative_path(nb, root)}", file=out)
        return 1
    return 0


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
        from rlstudy.ray_executor import RayExecutor, ray_missing

        if (why := ray_missing()) is not None:
            print(f"error: {why}", file=sys.stderr)
            return 2
        executor = RayExecutor(args.address, max_retries=args.max_retries)
    return run_sweep(profile=args.profile, jobs=args.jobs, only=args.only, force=args.force,
                     root=args.root, params_root=args.params_root,
                     reports_root=args.reports_root, notebooks=args.notebooks,
                     dry_run=args.dry_run, executor=executor)


def add_parser(sub: Any) -> None:
    p = sub.add_parser("sweep", help="run every params file through its notebook (cached, "
                                     "parallel)", description=__doc__.split("\n\n")[0],
                       formatter_class=argparse.RawDescriptionHelpFormatter)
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
    p.add_argument("--dry-run", action="store_true", help="list what would run and stop")
    p.set_defaults(func=_cmd)
