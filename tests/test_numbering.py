"""The report's numbering registry: our tables and figures numbered in order of appearance
from Table 9 and Figure 7, asked for by key; and no library string or notebook cell types a
number of ours by hand."""

import ast
import json
import re
from pathlib import Path

import pytest

from rlstudy.report import ablations as A
from rlstudy.report import numbering as N

REPO = Path(__file__).resolve().parents[1]
#: a number of one of our own tables (9 on) or figures (7 on), as text would type it
OURS = re.compile(r"\b(Table (9|[1-9]\d)|Figure ([7-9]|[1-9]\d))\b")


def test_numbers_follow_the_order_of_appearance():
    refs = N.numbering([("Table", "a"), ("Figure", "x"), ("Table", "b")])
    assert (refs.ref("a"), refs.ref("x"), refs.ref("b")) == ("Table 9", "Figure 7", "Table 10")
    assert refs.in_order("Table") == [9, 10] and refs.number("x") == 7
    with pytest.raises(KeyError, match="no table or figure 'c'"):
        refs.ref("c")
    with pytest.raises(ValueError, match="twice"):
        N.numbering([("Table", "a"), ("Figure", "a")])


def test_the_reports_numbering_has_every_ablation_and_moves_the_tail_for_other_runs():
    plain, more = N.report_numbering(), N.report_numbering(others=2)
    assert plain.ref("claims") == "Table 10" and plain.ref("effects") == "Figure 10"
    for ab in A.ABLATIONS:  # figures in section 10; tables in the appendix, after the others'
        key = f"ablation-figure:{ab.key}"
        assert plain.number(key) == more.number(key)
        assert more.number(f"ablation:{ab.key}") == plain.number(f"ablation:{ab.key}") + 1
    assert more.number("timing") == plain.number("timing") + 1  # the other runs' table
    assert more.ref("other:1") == f"Figure {more.number('other:0') + 1}"
    with pytest.raises(KeyError):
        plain.ref("others")
    for refs in (plain, more):
        for kind, first in (("Table", N.FIRST_TABLE), ("Figure", N.FIRST_FIGURE)):
            numbers = refs.in_order(kind)
            assert numbers == list(range(first, first + len(numbers)))


def _strings(tree: ast.AST) -> list[str]:
    """Every string constant of a module but its docstrings (f-strings' literal parts too)."""
    docs = {id(n.body[0].value) for n in ast.walk(tree)
            if isinstance(n, (ast.Module, ast.FunctionDef, ast.ClassDef, ast.AsyncFunctionDef))
            and n.body and isinstance(n.body[0], ast.Expr)
            and isinstance(n.body[0].value, ast.Constant)}
    return [n.value for n in ast.walk(tree) if isinstance(n, ast.Constant)
            and isinstance(n.value, str) and id(n) not in docs]


def test_no_number_of_ours_is_typed_by_hand():
    typed = []
    for path in sorted((REPO / "lib/rlstudy/report").glob("*.py")):
        if path.name == "numbering.py":
            continue
        typed += [f"{path.name}: {s!r}" for s in _strings(ast.parse(path.read_text()))
                  if OURS.search(s)]
    cells = json.loads((REPO / "notebooks/report.ipynb").read_text())["cells"]
    typed += [f"report.ipynb cell {i}: {m.group(0)}" for i, c in enumerate(cells)
              for m in OURS.finditer("".join(c["source"]))]
    assert not typed, typed


def test_the_check_finds_a_number_typed_by_hand():
    tree = ast.parse('"""Table 12 in a docstring is fine."""\nx = f"see Table 12 below"\n')
    assert [s for s in _strings(tree) if OURS.search(s)] == ["see Table 12 below"]
