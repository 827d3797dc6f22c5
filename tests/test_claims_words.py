"""The claims' words compute nothing: the module imports no numpy, no test and no check of
the plan, only the Result it reads and the number formats; its facts are frozen, and the
estimate text reads an interval, a point alone, or none."""

import ast
import dataclasses
import math
from pathlib import Path

import pytest

from rlstudy.report import claims_words as W
from rlstudy.report.plan import Result

SOURCE = Path(W.__file__).read_text()


def test_the_words_import_nothing_that_computes():
    imported = {}
    for node in ast.walk(ast.parse(SOURCE)):
        if isinstance(node, ast.Import):
            imported |= {a.name: [] for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            imported[node.module or ""] = [a.name for a in node.names]
    assert not {"numpy", "scipy", "pandas"} & {m.split(".")[0] for m in imported}
    assert imported["rlstudy.report.plan"] == ["Result"]
    assert imported["rlstudy.stats"] == ["Interval"]  # a container, to format an interval


@pytest.mark.parametrize("cls", [W.Words, W.Share, W.Learned, W.Timings, W.Smoothness])
def test_the_facts_are_frozen(cls):
    assert dataclasses.is_dataclass(cls) and cls.__dataclass_params__.frozen


def test_estimate_text():
    r = Result("q", "t", 1.0, 0.5, 1.5, 0.01, "confirmed", 5)
    assert W.estimate_text(r, lambda x: f"{x:.1f}") == "1.0 [0.5, 1.5]"
    assert W.estimate_text(dataclasses.replace(r, clipped=True),
                           lambda x: f"{x:.1f}").endswith(" †")
    assert W.estimate_text(dataclasses.replace(r, low=math.nan), lambda x: f"{x:.1f}") == "1.0"
    assert W.estimate_text(dataclasses.replace(r, estimate=math.nan, low=math.nan), str) == "–"
