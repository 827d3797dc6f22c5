"""The house: imports point down (no circle), no private name crosses a module, and the three
sides keep apart: training knows no sweep and no report, the sweep no report, the report no
agent and no torch."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

LIB = Path(__file__).resolve().parents[1] / "lib"
TRAINING = ("config", "envs", "envfacts", "nets", "stacked", "buffers", "exploration", "agents",
            "loops", "train", "algorithms", "results", "metrics", "stats", "layout")


def _modules() -> dict[str, Path]:
    out = {}
    for path in sorted((LIB / "rlstudy").rglob("*.py")):
        parts = path.relative_to(LIB).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        out[name] = path
    return out


MODULES = _modules()


def _imports(path: Path) -> list[tuple[str, list[str]]]:
    """(module, names) of every rlstudy import in a file, at any depth (lazy imports too)."""
    out = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("rlstudy"):
            out.append((node.module, [a.name for a in node.names]))
        elif isinstance(node, ast.Import):
            out += [(a.name, []) for a in node.names if a.name.startswith("rlstudy")]
    return out


def _targets(module: str, names: list[str]) -> set[str]:
    """The rlstudy modules an import reaches: 'from rlstudy import report' reaches
    rlstudy.report; 'from rlstudy.report.claims import Claim' reaches rlstudy.report.claims."""
    out = {f"{module}.{n}" for n in names if f"{module}.{n}" in MODULES}
    return out or ({module} if module in MODULES else set())


def _side(module: str) -> str:
    parts = module.split(".")
    if len(parts) < 2:
        return "package"
    return {"sweep": "sweep", "report": "report"}.get(
        parts[1], "training" if parts[1] in TRAINING else parts[1])


@pytest.mark.parametrize("name", sorted(MODULES))
def test_no_private_name_crosses_a_module(name):
    for module, names in _imports(MODULES[name]):
        private = [n for n in names if n.startswith("_")]
        assert not private, f"{name} imports {private} from {module}"


@pytest.mark.parametrize("name", sorted(MODULES))
def test_the_sides_keep_apart(name):
    side = _side(name)
    for module, names in _imports(MODULES[name]):
        for target in _targets(module, names):
            other = _side(target)
            if side == "training":
                assert other not in ("sweep", "report", "runfiles", "cli"), (name, target)
            if side == "sweep":
                assert other != "report", (name, target)
            if side == "report":
                assert target.split(".")[1] not in ("sweep", "train", "agents", "loops", "stacked",
                                                    "nets", "buffers", "exploration", "envs",
                                                    "config", "runfiles"), \
                    (name, target)


def test_no_import_circle():
    graph = {name: set() for name in MODULES}
    for name, path in MODULES.items():
        for module, names in _imports(path):
            graph[name] |= {t for t in _targets(module, names) if t != name and
                            not name.startswith(t + ".") and t != "rlstudy"}
    state: dict[str, int] = {}

    def visit(node: str, trail: list[str]) -> None:
        state[node] = 1
        for nxt in graph[node]:
            if state.get(nxt) == 1:
                raise AssertionError(" -> ".join(trail + [node, nxt]))
            if nxt not in state:
                visit(nxt, trail + [node])
        state[node] = 2

    for name in graph:
        if name not in state:
            visit(name, [])


def test_the_report_imports_no_torch():
    for name, path in MODULES.items():
        if _side(name) == "report":
            text = path.read_text()
            assert "import torch" not in text, name


def test_report_modules_import_only_those_above_them_in_the_package_docstring():
    """rlstudy/report/__init__.py lists its modules so that each imports only modules named
    before it: the list is the map, and it stays true."""
    import ast
    import re

    root = Path(__file__).resolve().parents[1] / "lib/rlstudy/report"
    doc = ast.get_docstring(ast.parse((root / "__init__.py").read_text())) or ""
    order = [m for m in re.findall(r"``(\w+)``", doc) if (root / f"{m}.py").exists()]
    modules = {p.stem for p in root.glob("*.py")} - {"__init__"}
    assert set(order) == modules, modules ^ set(order)
    for i, m in enumerate(order):
        for node in ast.walk(ast.parse((root / f"{m}.py").read_text())):
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith(
                    "rlstudy.report."):
                dep = node.module.rsplit(".", 1)[1]
                assert order.index(dep) < i, f"{m} imports {dep}, listed after it"


def test_every_report_module_has_a_test_file_or_a_reason():
    """Tests mirror modules on the report side: lib/rlstudy/report/<module>.py has its
    tests/test_<module>.py, or REASONS says why it has none."""
    #: module -> why it has no test file of its own (none lacks one today; name it here first)
    REASONS: dict[str, str] = {}
    tests = Path(__file__).resolve().parent
    modules = sorted(p.stem for p in (LIB / "rlstudy/report").glob("*.py") if p.stem != "__init__")
    assert set(REASONS) <= set(modules), set(REASONS) - set(modules)  # no stale reason
    lacking = [m for m in modules if not (tests / f"test_{m}.py").is_file() and m not in REASONS]
    assert not lacking, f"report modules with no tests/test_<module>.py and no reason: {lacking}"
    assert all(REASONS.values())
