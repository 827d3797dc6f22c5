"""Content digests: what a run's inputs hash is made of, and nothing that does not matter.

Only file *contents* and paths relative to the project enter a digest (no mtimes, no
absolute paths), so a fresh clone with committed results re-runs nothing:

- a params file by its parsed YAML (comments and layout do not count),
- a notebook by its code cells (:func:`notebook_digest`): not its markdown, outputs or
  metadata, and of the cell tagged ``parameters`` only the parameters' names — the sweep
  injects every parameter, so the defaults a user edits to explore never stale a run,
- the library by the *code* of the modules whose code can change a run's files
  (:func:`algorithm_modules`: the registry entry's loop module, ``rlstudy.train``, and the
  run notebook's writer ``rlstudy.runfiles`` with ``rlstudy.results``, then every rlstudy
  module their imports reach, found from the source, less :data:`NOT_HASHED`): each
  module's AST without docstrings, keyed by module name. So a REINFORCE edit leaves DQN
  runs up to date (and the reverse), a new module that training imports enters the key by
  itself, and editing the report, the plots, the sweep, any docstring or comment, or moving
  a module that keeps its name, changes nothing,
- the environment by the *installed* versions of the packages that code imports and
  Python's major.minor (:func:`environment_digest`: torch 2.13.0+cpu, numpy, gymnasium,
  ...; a CUDA wheel or ``pip -U`` stales every run, a report-only package such as
  statsmodels or a linter retrains nothing); a sweep refuses to start while an installed
  version differs from environment.txt's pin (:func:`pin_mismatch`),
- the device a run trains on, resolved (``auto`` -> ``cpu`` or ``cuda``:
  :func:`resolved_device`),
- any other file by its bytes, line endings normalised.

Every digest is a SHA-256 hex string; :func:`canonical` is the one serialisation of a
Python value that enters one.
"""

from __future__ import annotations

import ast
import hashlib
import importlib.metadata
import importlib.util
import json
import re
import sys
from pathlib import Path
from typing import Any

import yaml

from rlstudy import algorithms

__all__ = ["NOT_HASHED", "sha", "canonical", "code_digest", "module_file", "imported_modules",
           "algorithm_modules", "module_digests", "library_digest", "third_party_imports",
           "training_pins", "installed_versions", "environment_digest", "pin_mismatch",
           "resolved_device", "ROOTS", "notebook_digest",
           "params_digest",
           "file_digest"]

#: Modules that training imports but whose code cannot change a run's numbers, with why.
#: Everything else that an algorithm's loop reaches is hashed.
NOT_HASHED: dict[str, str] = {
    "rlstudy": "the package root only re-exports the public names, lazily",
    "rlstudy.config": "the resolved config (every field, defaults included) enters the hash "
                      "instead, so adding a field to one algorithm leaves the others' runs be",
    "rlstudy.algorithms": "the registry holds names and import paths; the loop it names is "
                          "the root of the key",
    "rlstudy.plots": "draws curve.png, a picture of returns.csv: no data file depends on it",
    "rlstudy.layout": "where params files and run folders lie; what a run's files hold does "
                      "not depend on it",
    "rlstudy.metrics": "the regret the run notebook shows; runfiles writes none of it into a "
                       "file",
    "rlstudy.envfacts": "known facts of the envs (best return, time limit, action count); "
                        "those a run uses enter through the resolved config, no loop reads "
                        "them",
}

#: The rlstudy package folder (this module lives in rlstudy/sweep/).
_PACKAGE_DIR = Path(__file__).resolve().parents[1]


def sha(data: bytes) -> str:
    """SHA-256 hex digest of ``data``."""
    return hashlib.sha256(data).hexdigest()


def canonical(obj: Any) -> bytes:
    """``obj`` as compact JSON with sorted keys (``str()`` for anything JSON lacks)."""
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
    return sha(ast.dump(tree, annotate_fields=False, include_attributes=False).encode())


def module_file(name: str, package_dir: str | Path | None = None) -> Path:
    """The source file of module ``name`` (``rlstudy.a.b``) in the package at ``package_dir``
    (default: this one): ``a/b.py`` or ``a/b/__init__.py``; a module outside rlstudy (a
    loop registered from elsewhere) is found on ``sys.path``."""
    if name.split(".")[0] != "rlstudy":
        try:
            spec = importlib.util.find_spec(name)
        except (ImportError, ValueError):
            spec = None
        if spec is None or spec.origin is None:
            raise FileNotFoundError(f"no module {name}")
        return Path(spec.origin)
    root = Path(package_dir) if package_dir else _PACKAGE_DIR
    parts = name.split(".")[1:]
    for path in (root.joinpath(*parts).with_suffix(".py") if parts else None,
                 root.joinpath(*parts, "__init__.py")):
        if path is not None and path.is_file():
            return path
    raise FileNotFoundError(f"no module {name} under {root}")


def _is_module(name: str, package_dir: str | Path | None) -> bool:
    try:
        module_file(name, package_dir)
    except FileNotFoundError:
        return False
    return True


def imported_modules(name: str, package_dir: str | Path | None = None) -> set[str]:
    """The rlstudy modules that module ``name``'s source imports, at any depth of its code
    (lazy imports too), with the packages above each (``rlstudy.agents`` for
    ``rlstudy.agents.dqn``): ``from rlstudy.x import y`` reaches ``rlstudy.x.y`` when that
    is a module, else ``rlstudy.x``."""
    path = module_file(name, package_dir)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        targets: list[str] = []
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:  # a relative import
                up = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*up, base] if base else up)
            if base.split(".")[0] != "rlstudy":
                continue
            subs = [f"{base}.{a.name}" for a in node.names]
            targets = [t for t in subs if _is_module(t, package_dir)] or [base]
        for target in targets:
            parts = target.split(".")
            if parts[0] == "rlstudy":
                found.update(".".join(parts[:k]) for k in range(1, len(parts) + 1))
    return {m for m in found if _is_module(m, package_dir)}


#: The roots of every algorithm's key beside its loop: training, and what writes a run's
#: files (the run notebooks call ``runfiles.write_run``, which calls ``results.save_run``).
ROOTS = ("rlstudy.train", "rlstudy.runfiles", "rlstudy.results")


def algorithm_modules(algorithm: str, package_dir: str | Path | None = None
                      ) -> tuple[str, ...]:
    """Sorted names of the modules whose code enters ``algorithm``'s runs' key: its registry
    entry's loop module and :data:`ROOTS`, then every rlstudy module their imports reach,
    less :data:`NOT_HASHED` (whose own imports are not followed either)."""
    todo = [*ROOTS, algorithms.get(algorithm).loop_module]
    seen: set[str] = set()
    while todo:
        name = todo.pop()
        if name in seen or name in NOT_HASHED:
            continue
        seen.add(name)
        todo.extend(imported_modules(name, package_dir) - seen)
    return tuple(sorted(seen))


def module_digests(algorithm: str, package_dir: str | Path | None = None) -> dict[str, str]:
    """{module name: :func:`code_digest`} of every module in :func:`algorithm_modules`."""
    return {name: code_digest(module_file(name, package_dir).read_text())
            for name in algorithm_modules(algorithm, package_dir)}


def library_digest(algorithm: str, package_dir: str | Path | None = None) -> str:
    """One SHA-256 over :func:`module_digests`: the code ``algorithm``'s runs come from, keyed
    by module name (not file path), so moving a module that keeps its name changes nothing."""
    return sha(canonical(module_digests(algorithm, package_dir)))


def third_party_imports(algorithm: str, package_dir: str | Path | None = None) -> set[str]:
    """The top-level names of the packages (not rlstudy, not the standard library) that the
    code of ``algorithm``'s modules imports: {'torch', 'numpy', 'gymnasium', ...}."""
    names: set[str] = set()
    for module in algorithm_modules(algorithm, package_dir):
        tree = ast.parse(module_file(module, package_dir).read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                names.update(a.name.split(".")[0] for a in node.names)
            elif isinstance(node, ast.ImportFrom) and not node.level and node.module:
                names.add(node.module.split(".")[0])
    return {n for n in names if n not in sys.stdlib_module_names and n != "rlstudy"
            and n != "__future__" and not n.startswith("rlstudy")}


def _normalise(name: str) -> str:
    return re.sub(r"[-_.]+", "-", name).lower()


def training_pins(environment_txt: str, algorithm: str,
                  package_dir: str | Path | None = None) -> list[tuple[str, str]]:
    """The (distribution, pin) lines of an environment.txt text that ``algorithm``'s code
    imports (import names mapped to distributions: yaml -> PyYAML), sorted; a package the
    code imports that the file does not pin appears as (name, 'unpinned')."""
    pins: dict[str, str] = {}
    for line in environment_txt.splitlines():
        line = line.split("#", 1)[0].strip()
        if line:
            name, _, version = line.partition("==")
            pins[_normalise(name)] = version.strip()
    dists = importlib.metadata.packages_distributions()
    out = set()
    for name in third_party_imports(algorithm, package_dir):
        for dist in dists.get(name, [name]):
            out.add((_normalise(dist), pins.get(_normalise(dist), "unpinned")))
    return sorted(out)


def installed_versions(algorithm: str, package_dir: str | Path | None = None
                       ) -> list[tuple[str, str]]:
    """The (distribution, installed version) of every package ``algorithm``'s code imports
    (import names mapped to distributions: yaml -> pyyaml), sorted, and ('python',
    major.minor); a package that is not installed appears as (name, 'missing')."""
    dists = importlib.metadata.packages_distributions()
    out = {("python", ".".join(str(v) for v in sys.version_info[:2]))}
    for name in third_party_imports(algorithm, package_dir):
        for dist in dists.get(name, [name]):
            try:
                version = importlib.metadata.version(dist)
            except importlib.metadata.PackageNotFoundError:
                version = "missing"
            out.add((_normalise(dist), version))
    return sorted(out)


def environment_digest(algorithm: str, package_dir: str | Path | None = None) -> str:
    """SHA-256 of :func:`installed_versions`: what ``algorithm``'s runs are computed with."""
    return sha(canonical(installed_versions(algorithm, package_dir)))


def pin_mismatch(environment_txt: Path) -> str | None:
    """One line naming the first package the runs' code imports (any algorithm's) whose
    installed version is not its pin in ``environment_txt`` (a local label such as ``+cpu``
    aside; a linter's or the report's pins are not checked), or None (all agree, or there is
    no such file)."""
    if not environment_txt.is_file():
        return None
    training = {d for alg in algorithms.names() for d, _ in installed_versions(alg)}
    for line in environment_txt.read_text().splitlines():
        line = line.split("#", 1)[0].split(";", 1)[0].strip()
        if _normalise(line.partition("==")[0].strip()) not in training:
            continue
        name, sep, pin = line.partition("==")
        if not sep:
            continue
        name, pin = name.strip(), pin.strip()
        try:
            installed = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            installed = None
        if installed is None or installed.split("+", 1)[0] != pin.split("+", 1)[0]:
            return (f"{environment_txt}: {name} is pinned at {pin} but "
                    f"{'not installed' if installed is None else installed + ' is installed'}; "
                    "run make setup (or pip install -r environment.txt) so that runs are "
                    "computed with the pinned versions")
    return None


def resolved_device(device: str) -> str:
    """The device a run of ``device`` trains on here: 'auto' -> 'cuda' when torch sees a
    GPU, else 'cpu' (torch is imported only for 'auto'); any other value as it is."""
    if device != "auto":
        return device
    import torch

    return "cuda" if torch.cuda.is_available() else "cpu"


def _parameter_names(source: str, fields: frozenset[str] | tuple[str, ...] = ()) -> list[str]:
    """The names a parameters cell assigns (annotated or not), in order; a config field the
    notebook declares (``fields``: its algorithm's ``notebook_fields``) left out while its
    default is None (its value, when a run sets it, enters through the resolved config),
    kept with its default otherwise (a default every run gets that does not inject it)."""
    try:
        body = ast.parse(source).body
    except SyntaxError:
        return [source]
    names: list[str] = []
    for stmt in body:
        targets = stmt.targets if isinstance(stmt, ast.Assign) else \
            [stmt.target] if isinstance(stmt, ast.AnnAssign) else []
        value = getattr(stmt, "value", None)
        for t in targets:
            if not isinstance(t, ast.Name):
                continue
            if t.id not in fields:
                names.append(t.id)
            elif not (isinstance(value, ast.Constant) and value.value is None):
                names.append(f"{t.id} = {ast.unparse(value) if value else ''}")
    return names


def notebook_digest(path: str | Path) -> str:
    """SHA-256 over a notebook's code cells: their source, except the cell tagged
    ``parameters``, of which only the names of the notebook's own parameters count (the
    sweep injects every parameter, so the defaults never reach a sweep's run). A config
    field declared there at None (so that papermill knows its type) does not count either:
    its value enters the key through the resolved config (:func:`_parameter_names`)."""
    nb = json.loads(Path(path).read_text())
    stem = Path(path).stem  # notebooks/<algorithm>.ipynb
    fields = algorithms.get(stem).notebook_fields if stem in algorithms.names() else ()
    cells: list[Any] = []
    for cell in nb.get("cells", []):
        if cell.get("cell_type") != "code":
            continue
        source = cell.get("source", "")
        source = "".join(source) if isinstance(source, list) else source
        if "parameters" in cell.get("metadata", {}).get("tags", []):
            cells.append(["parameters", _parameter_names(source, fields)])
        else:
            cells.append(source)
    return sha(canonical(cells))


def params_digest(path: str | Path) -> str:
    """SHA-256 of a params file's parsed YAML (its raw bytes if it does not parse)."""
    data = Path(path).read_bytes()
    try:
        return sha(canonical(yaml.safe_load(data)))
    except yaml.YAMLError:
        return sha(data)


def file_digest(path: Path) -> str:
    """SHA-256 of a file's bytes with CRLF read as LF; ``"missing"`` when there is none."""
    return sha(path.read_bytes().replace(b"\r\n", b"\n")) if path.is_file() else "missing"
