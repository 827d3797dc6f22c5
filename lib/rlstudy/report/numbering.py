"""The numbers of the report's own tables and figures, by reference.

One registry holds them in the order they appear, so a caption or a sentence asks
``refs.ref("claims")`` → ``"Table 10"`` and no number is typed in a string or computed in the
notebook. The original report's Tables 1–8 and Figures 2–6 keep their own numbers (its tables
and figures are re-drawn under them); ours follow, from :data:`FIRST_TABLE` and
:data:`FIRST_FIGURE` on.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from rlstudy.report.ablation_plan import ABLATIONS

__all__ = ["FIRST_TABLE", "FIRST_FIGURE", "Numbering", "numbering", "report_numbering",
           "REPORT"]

FIRST_TABLE = 9  # the original's Tables 1-8 keep their numbers
FIRST_FIGURE = 7  # the original's Figures 1-6 keep theirs

#: the report's own tables and figures before the ablations, in the order they appear
_HEAD: tuple[tuple[str, str], ...] = (
    ("Table", "summary"), ("Figure", "scatter"), ("Table", "claims"), ("Figure", "claims-forest"),
    ("Table", "solved"), ("Table", "failures"), ("Figure", "entropy"), ("Table", "fail-rates"),
    ("Table", "explain"), ("Figure", "effects"))
#: ... and after the ablations and the other runs (the claims' details in the appendix)
_TAIL: tuple[tuple[str, str], ...] = (("Table", "timing"), ("Table", "claims-detail"),
                                      ("Table", "inferences"))


@dataclass(frozen=True)
class Numbering:
    """Key → (kind, number) of every table and figure of ours, numbered in order of appearance."""

    numbers: tuple[tuple[str, str, int], ...]  # (key, "Table" | "Figure", number)

    def _find(self, key: str) -> tuple[str, int]:
        for k, kind, n in self.numbers:
            if k == key:
                return kind, n
        raise KeyError(f"no table or figure '{key}' in the report's numbering; known: "
                       + ", ".join(k for k, _, _ in self.numbers))

    def number(self, key: str) -> int:
        """The number of table or figure ``key`` (KeyError for an unknown key)."""
        return self._find(key)[1]

    def ref(self, key: str) -> str:
        """'Table 10': how the text names table or figure ``key``."""
        kind, n = self._find(key)
        return f"{kind} {n}"

    def in_order(self, kind: str) -> list[int]:
        """The numbers of one kind in order of appearance (consecutive by construction)."""
        return [n for _, k, n in self.numbers if k == kind]


def numbering(order: Sequence[tuple[str, str]]) -> Numbering:
    """Number ``order`` [(kind, key)] in turn, tables from :data:`FIRST_TABLE`, figures from
    :data:`FIRST_FIGURE`; a key twice is an error."""
    nxt = {"Table": FIRST_TABLE, "Figure": FIRST_FIGURE}
    out: list[tuple[str, str, int]] = []
    for kind, key in order:
        if any(k == key for k, _, _ in out):
            raise ValueError(f"the report's numbering names '{key}' twice")
        out.append((key, kind, nxt[kind]))
        nxt[kind] += 1
    return Numbering(tuple(out))


def report_numbering(others: int = 0, cross: bool = False) -> Numbering:
    """The report's numbering: the fixed tables and figures, one figure per ablation (key
    ``ablation-figure:<key>``), the other runs' table and ``others`` figures (``other:<k>``,
    when there are other runs), timing, then the appendix's tables: the claims' checks, the
    inferences, one table per ablation (``ablation:<key>``), the two tables of a retrain on
    another kind of CPU (``cross-cpu-rows``, ``cross-cpu-claims``; when ``cross``) and the
    provenance."""
    order = list(_HEAD) + [("Figure", f"ablation-figure:{ab.key}") for ab in ABLATIONS]
    if others:
        order += [("Table", "others")] + [("Figure", f"other:{k}") for k in range(others)]
    cpu = [("Table", "cross-cpu-rows"), ("Table", "cross-cpu-claims")] if cross else []
    return numbering(order + list(_TAIL) + [("Table", f"ablation:{ab.key}") for ab in ABLATIONS]
                     + cpu + [("Table", "provenance")])


#: the numbering of everything up to the ablations, which depends on no run (library
#: sentences refer to these by default)
REPORT = report_numbering()
