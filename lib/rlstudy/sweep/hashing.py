"""Content digests: what a run's inputs hash is made of, and nothing that does not matter.

Only file *contents* and paths relative to the project enter a digest (no mtimes, no
absolute paths), so a fresh clone with committed results re-runs nothing:

- a params file by its parsed YAML (comments and layout do not count),
- a notebook by its cells (type and source; not outputs or metadata),
- the library by the *code* of its training modules (:data:`HASHED_MODULES`): each module's
  AST without docstrings, keyed by module name. Editing the report, the plots, the metrics,
  the config's messages, the sweep itself, any docstring or comment, or moving a module that
  keeps its name does not invalidate finished runs; a change of code does,
- any other file (environment.txt) by its bytes, line endings normalised.

Every digest is a SHA-256 hex string; :func:`canonical` is the one serialisation of a
Python value that enters one.
"""

from __future__ import annotations

import ast
import hashlib
import json
from pathlib import Path
from typing import Any

import yaml

__all__ = ["HASHED_MODULES", "sha", "canonical", "code_digest", "module_file",
           "module_digests", "library_digest", "notebook_digest", "params_digest",
           "file_digest"]

#: The library modules a run's numbers come from, by module name: only their code (AST without
#: docstrings) enters the inputs hash, so editing the report, claims, plots, metrics, the CLI
#: or the sweep itself, or a docstring or comment anywhere, does not invalidate finished runs
#: (curve.png is a preview; the report draws from returns.csv). config.py is not among them:
#: the resolved config itself (every field, defaults included) enters the hash instead.
HASHED_MODULES = ("rlstudy.envs", "rlstudy.nets", "rlstudy.stacked", "rlstudy.buffers",
                  "rlstudy.exploration", "rlstudy.train", "rlstudy.agents",
                  "rlstudy.agents.dqn", "rlstudy.agents.reinforce")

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
    (default: this one): ``a/b.py`` or ``a/b/__init__.py``."""
    root = Path(package_dir) if package_dir else _PACKAGE_DIR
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
    return sha(canonical(module_digests(package_dir)))


def notebook_digest(path: str | Path) -> str:
    """SHA-256 over a notebook's cells (type and source only)."""
    nb = json.loads(Path(path).read_text())
    cells = [(c.get("cell_type"), "".join(c.get("source", "")) if isinstance(c.get("source"), list)
              else c.get("source", "")) for c in nb.get("cells", [])]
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
