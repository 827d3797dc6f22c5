"""The plan: every params file as a :class:`Run` (and each variant's), with its inputs hash.

Layout. ``params/<algorithm>/<env>/<name>.yaml`` runs through ``notebooks/<algorithm>.ipynb``
(the notebook of the file's ``algorithm``, so ``params/ablations/...`` files work alike)
into its run folder (:mod:`rlstudy.layout`: ``reports/runs/<run id>/`` for the profile
``full``, ``reports/profiles/<profile>/runs/<run id>/`` for any other), which then holds
run.ipynb (the executed notebook), run.log (papermill's output), returns.csv, meta.json and
curve.png. ``params/profiles/`` holds the profiles (budget overrides), ``params/variants/``
the variants (config fields set on top of the params files they cover), not runs.

Cache. A run is up to date when its meta.json exists and records the same ``inputs_hash``:
a SHA-256 over the digests (:mod:`rlstudy.sweep.hashing`) of the params file, the profile's
overrides, the resolved config (every field, defaults included), the variant's name, the
notebook, the training modules' code and ``environment.txt``. A run derived with
``results_from`` (it takes its seeds' rows from another params file's run instead of
training) hashes its own params file, the profile, its config and its source run's
``inputs_hash``.

Validity. A run whose params file does not load (with the profile and its variant), whose
``results_from`` cannot be honoured or whose notebook is missing is known invalid at plan
time (:func:`why_invalid`): the sweep lists it and never starts it.

Cost. Each run's rough seconds (:func:`~rlstudy.sweep.cost.estimate_cost`, with its variant),
so that the sweep can start the longest first.
"""

from __future__ import annotations

import fnmatch
import json
import os
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import yaml

from rlstudy import algorithms
from rlstudy.config import Config, ConfigError, config_hash, config_to_dict, load_config
from rlstudy.layout import (
    params_files,
    profile_names,
    relative_path,
    run_dir,
    run_id,
    variant_run_id,
)
from rlstudy.results import damaged
from rlstudy.sweep.cost import estimate_cost
from rlstudy.sweep.hashing import (
    canonical,
    environment_digest,
    file_digest,
    library_digest,
    notebook_digest,
    params_digest,
    resolved_device,
    sha,
)

__all__ = ["BUDGET_FIELDS", "load_profile", "Run", "Variant", "load_variants", "plan",
           "select", "up_to_date", "damage", "why_invalid", "duplicate_rows", "confirm_codes"]

#: The only fields a profile may override.
BUDGET_FIELDS = ("episodes", "seeds", "eval_episodes")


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
        have = ", ".join(profile_names(params_root)) or "none"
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
        _check_budget_field(source, key, value)
    return path.stem, dict(raw)


def _check_budget_field(source: str, key: str, value: Any) -> None:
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


# --------------------------------------------------------------------------- runs and variants


@dataclass(eq=False)
class Run:
    """One params file of the sweep and where its results go."""

    name: str  # e.g. "dqn/cartpole/type1-softmax-t1-lr1e-4" (relative to the params root)
    params: Path
    notebook: Path
    out_dir: Path
    cfg: Config | None = None  # None when the file does not load (then the run is invalid)
    error: str | None = None  # why it does not load
    source: Run | None = None  # results_from: the run whose seeds this one takes
    source_error: str | None = None  # a results_from that cannot be honoured
    inputs: dict[str, str | None] = field(default_factory=dict)  # config None: does not load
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
    reproduce a table row; ``of: study`` every file of the study (table rows, figures, fresh
    seeds: not the ablations) of an algorithm the variant sets fields for; ``of: all`` every
    params file."""

    name: str
    path: Path
    of: Literal["table_rows", "study", "all"]
    fields: dict[str, dict[str, Any]]  # algorithm -> {field: value}

    def covers(self, run_name: str, cfg: Config | None) -> bool:
        """Whether a params file (its run id, its config; None: it does not load) is one of
        this variant's."""
        if cfg is None:
            return False
        if self.of == "study":
            return not run_name.startswith("ablations/") and cfg.algorithm in self.fields
        return self.of == "all" or cfg.table is not None


def load_variants(params_root: str | Path) -> list[Variant]:
    """Every variant in ``params_root/variants/`` (sorted by name); ConfigError if one is bad.

    Its config fields are checked against each params file when the runs are planned.
    """
    return [_load_variant(path)
            for path in sorted((Path(params_root) / "variants").glob("*.yaml"))]


def _load_variant(path: Path) -> Variant:
    source = str(path)
    try:
        raw = yaml.safe_load(path.read_text())
    except yaml.YAMLError as err:
        raise ConfigError(f"{source}: malformed YAML: {getattr(err, 'problem', err)}") from None
    raw = {} if raw is None else raw
    if not isinstance(raw, dict):
        raise ConfigError(f"{source}: expected a mapping, got {type(raw).__name__}")
    of = raw.get("of", "all")
    if of not in ("table_rows", "study", "all"):
        raise ConfigError(f"{source}: field 'of': {of!r} is not allowed; use table_rows, study "
                          "or all")
    fields: dict[str, dict[str, Any]] = {}
    for key, value in raw.items():
        if key == "of":
            continue
        if key not in algorithms.names() or not isinstance(value, dict):
            named = " or ".join(repr(a) for a in algorithms.names())
            raise ConfigError(f"{source}: field '{key}': a variant sets 'of' and, under "
                              f"{named}, config fields (a mapping)")
        bad = sorted(set(value) & {"algorithm", "env", "seeds", "episodes", "table", "row"})
        if bad:
            raise ConfigError(f"{source}: field '{key}.{bad[0]}': a variant may not change "
                              "what a params file is (algorithm, env, budget, table row)")
        fields[key] = dict(value)
    return Variant(path.stem, path, of, fields)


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
    run.cost = estimate_cost(run.cfg, variant.name)
    return run


# --------------------------------------------------------------------------- the plan


def confirm_codes(params_root: str | Path) -> dict[str, dict[str, list[int]]]:
    """The confirmatory plan's runs (``params/confirm/plan.yaml``): their params file's run
    id -> {code: seeds} ('study' for ours, a variant's name for its runs); {} without a plan.
    The plan, not the variant's ``of``, decides which codes run such a file, on which seeds."""
    path = Path(params_root) / "confirm" / "plan.yaml"
    if not path.is_file():
        return {}
    try:
        raw = yaml.safe_load(path.read_text()) or {}
        out: dict[str, dict[str, list[int]]] = {}
        for r in raw.get("runs", []):
            code, rid, (first, last) = str(r["code"]), str(r["id"]), r["seeds"]
            if code != "study" and not rid.startswith(f"{code}/"):
                raise ValueError(f"run {rid!r} of code {code!r} is not named {code}/...")
            base = rid if code == "study" else rid.split("/", 1)[1]
            out.setdefault(base, {})[code] = list(range(int(first), int(last) + 1))
    except (yaml.YAMLError, KeyError, TypeError, ValueError, AttributeError) as err:
        raise ConfigError(f"{path}: malformed confirmatory plan ({type(err).__name__}: {err}); "
                          "each run needs id, code and seeds: [first, last]") from None
    return out


def plan(params_root: Path, reports_root: Path, notebooks: Path, profile: str,
         overrides: dict[str, Any], root: Path) -> list[Run]:
    """Every params file under ``params_root`` as a Run, then each variant's runs, with hashes.
    A file of the confirmatory plan runs only for the codes the plan names, each on the seeds
    it gives (unless the profile sets the seeds)."""
    confirm = confirm_codes(params_root)
    bases = [_params_run(path, params_root, reports_root, notebooks, profile, overrides)
             for path in params_files(params_root)]
    runs = [r for r in bases if r.name not in confirm or "study" in confirm[r.name]]
    for variant in load_variants(params_root):
        for base in bases:
            codes = confirm.get(base.name)
            if codes is None and variant.covers(base.name, base.cfg):
                runs.append(_variant_run(variant, base, overrides, profile, reports_root))
            elif codes is not None and variant.name in codes and base.cfg is not None:
                seeds = {} if "seeds" in overrides else {"seeds": codes[variant.name]}
                runs.append(_variant_run(variant, base, {**overrides, **seeds}, profile,
                                         reports_root))
    # a derived run takes its seeds from the study's run of that file, never a variant's
    by_path = {r.params.resolve(): r for r in runs if r.variant is None}
    for run in runs:
        if run.derived:
            assert run.cfg is not None and run.cfg.results_from is not None  # derived: both set
            target = Path(run.cfg.results_from)
            target = target if target.is_absolute() else root / target
            src = by_path.get(target.resolve())
            run.source, run.source_error = src, _check_source(run, src, target)
    _hash_inputs(runs, overrides, root)
    return runs


def _params_run(path: Path, params_root: Path, reports_root: Path, notebooks: Path,
                profile: str, overrides: dict[str, Any]) -> Run:
    name = run_id(path, params_root)
    run = Run(name=name, params=path, notebook=notebooks / f"{name.split('/')[0]}.ipynb",
              out_dir=run_dir(name, profile, reports_root))
    try:
        run.cfg = load_config(path, **overrides)
        run.notebook = notebooks / algorithms.get(run.cfg.algorithm).notebook
    except ConfigError as err:
        run.error = str(err)
    run.cost = estimate_cost(run.cfg)
    return run


def _hash_inputs(runs: list[Run], overrides: dict[str, Any], root: Path) -> None:
    """Set each run's ``inputs`` and ``inputs_hash`` (a derived run's after its source's)."""
    libs: dict[str, tuple[str, str]] = {}  # algorithm -> its (library, environment) digests
    devices: dict[str, str] = {}  # a config's device -> the one it resolves to here
    prof = sha(canonical(overrides))
    for run in runs:
        nb = file_digest(run.notebook) if not run.notebook.is_file() else \
            notebook_digest(run.notebook)
        run.inputs = {"params": params_digest(run.params), "profile": prof,
                      "config": sha(canonical(config_to_dict(run.cfg))) if run.cfg else None}
        if run.variant is not None:
            run.inputs["variant"] = run.variant
        if not run.derived and run.cfg is not None:
            alg = run.cfg.algorithm
            if alg not in libs:
                libs[alg] = (library_digest(alg), environment_digest(alg))
            if run.cfg.device not in devices:  # resolved once per value (auto imports torch)
                devices[run.cfg.device] = resolved_device(run.cfg.device)
            run.inputs.update(notebook=nb, library=libs[alg][0], environment=libs[alg][1],
                              device=devices[run.cfg.device])
    for run in runs:  # sources first: a derived run's hash includes its source's
        if not run.derived:
            run.inputs_hash = sha(canonical(run.inputs))
    for run in runs:
        if run.derived:
            run.inputs["source"] = run.source.inputs_hash if run.source else "missing"
            run.inputs_hash = sha(canonical(run.inputs))


def _check_source(run: Run, src: Run | None, target: Path) -> str | None:
    assert run.cfg is not None  # a derived run's file loaded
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


def why_invalid(run: Run) -> str | None:
    """Why ``run`` cannot start (one line), or None: its params file does not load with the
    profile (and its variant), its ``results_from`` cannot be honoured, or the notebook of
    its algorithm is missing."""
    if run.error is not None:
        return run.error
    if run.source_error is not None:
        return run.source_error
    if not run.derived and not run.notebook.is_file():
        return f"no notebook {run.notebook} for algorithm {run.cfg.algorithm if run.cfg else '?'}"
    return None


def duplicate_rows(params: Iterable[Path], root: Path) -> str | None:
    """One line naming the first two of ``params`` (the study's params files) that claim
    the same table row (``table`` and ``row``), or None when each row has one file. A
    user's variant of a row drops ``table`` and ``row``: then it is one of the other runs,
    set beside the row it resembles, instead of silently taking the row's place."""
    seen: dict[tuple[Any, Any], Path] = {}
    for path in sorted(params):
        try:
            raw = yaml.safe_load(path.read_text())
        except (OSError, yaml.YAMLError):
            continue  # the plan reports a file that does not load
        if not isinstance(raw, dict) or raw.get("table") is None or raw.get("row") is None:
            continue
        key = (raw["table"], raw["row"])
        if key in seen:
            return (f"{relative_path(seen[key], root)} and {relative_path(path, root)} both "
                    f"claim Table {key[0]}, row {key[1]}: one params file per table row (a "
                    f"variant of a row drops 'table' and 'row')")
        seen[key] = path
    return None


def select(runs: list[Run], only: str | None, root: Path) -> list[Run]:
    """The runs whose name, or params file (path, name or stem; not a variant's run), matches
    the glob ``only`` (all when None), plus the source of each derived run chosen."""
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


def _meta(run: Run) -> dict[str, Any] | None:
    """The run folder's meta.json as a mapping, or None (none, or unreadable)."""
    try:
        meta = json.loads((run.out_dir / "meta.json").read_text())
    except (OSError, ValueError):
        return None
    return meta if isinstance(meta, dict) else None


def damage(run: Run, root: Path) -> str | None:
    """Why the run folder's data files are not those its meta.json records (one line naming
    the file and how to restore it), or None (intact, or not finished)."""
    meta = _meta(run)
    return None if meta is None else damaged(run.out_dir, meta,
                                               relative_path(run.out_dir, root))


def up_to_date(run: Run) -> bool:
    """Whether the run folder's meta.json records this run's inputs hash and its data files
    are those it recorded (a damaged run is stale)."""
    meta = _meta(run)
    return (meta is not None and meta.get("inputs_hash") == run.inputs_hash
            and damaged(run.out_dir, meta) is None)
