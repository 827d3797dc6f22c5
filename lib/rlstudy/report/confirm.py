"""The pre-registered confirmatory round: ``params/confirm/plan.yaml`` as data (its runs:
id, the params file whose configuration it trains, the code, fresh seeds; its claims: id,
code, the runs and seeds each reads, the first round's verdict), loaded and checked for
shape. The plan is fixed before its seeds train; what holds it fixed is tested
(tests/test_confirm.py). No torch here.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

__all__ = ["PLAN", "PlannedRun", "PlannedClaim", "Plan", "load_plan", "plan_commit",
           "plan_sentence", "params_texts"]

#: where the plan lives, relative to the project root
PLAN = Path("params/confirm/plan.yaml")
CODES = ("study", "replica")


@dataclass(frozen=True)
class PlannedRun:
    """One configuration on fresh seeds first..last (inclusive), for one code."""

    id: str
    source: str  # the params file whose training fields it takes
    code: str  # "study" or "replica"
    seeds: tuple[int, ...]


@dataclass(frozen=True)
class PlannedClaim:
    """One claim's confirmatory check: the runs and seeds it reads, on one code."""

    claim: str
    code: str
    runs: tuple[str, ...]
    seeds: tuple[int, ...]
    first_round: dict[str, Any]


@dataclass(frozen=True)
class Plan:
    runs: tuple[PlannedRun, ...]
    claims: tuple[PlannedClaim, ...]

    def run(self, run_id: str) -> PlannedRun:
        return next(r for r in self.runs if r.id == run_id)


def _span(source: str, what: str, value: Any) -> tuple[int, ...]:
    if (not isinstance(value, list) or len(value) != 2
            or not all(isinstance(v, int) for v in value) or value[0] > value[1]):
        raise ValueError(f"{source}: {what}: give [first, last] seeds, first <= last")
    return tuple(range(value[0], value[1] + 1))


def load_plan(path: str | Path = PLAN) -> Plan:
    """The plan at ``path``; ValueError (one line: the file, the entry, what is wrong) when
    an entry is malformed or a claim reads a run the plan does not train or seeds it lacks."""
    try:
        return _load_plan(path)
    except (KeyError, TypeError, AttributeError) as err:
        raise ValueError(f"{path}: malformed entry ({type(err).__name__}: {err}); a run needs "
                         "id, from, code, seeds; a claim claim, code, runs, seeds_read") from None


def _load_plan(path: str | Path) -> Plan:
    source = str(path)
    raw = yaml.safe_load(Path(path).read_text())
    if not isinstance(raw, dict) or not isinstance(raw.get("runs"), list) \
            or not isinstance(raw.get("claims"), list):
        raise ValueError(f"{source}: expected a mapping with lists 'runs' and 'claims'")
    runs = []
    for r in raw["runs"]:
        if r.get("code") not in CODES:
            raise ValueError(f"{source}: run {r.get('id')!r}: code must be study or replica")
        runs.append(PlannedRun(str(r["id"]), str(r["from"]), r["code"],
                               _span(source, f"run {r['id']!r}", r.get("seeds"))))
    ids = {r.id: r for r in runs}
    if len(ids) != len(runs):
        raise ValueError(f"{source}: a run id is planned twice")
    claims = []
    for c in raw["claims"]:
        seeds = _span(source, f"claim {c.get('claim')!r}", c.get("seeds_read"))
        for rid in c.get("runs", []):
            run = ids.get(rid)
            if run is None or run.code != c.get("code") or not set(seeds) <= set(run.seeds):
                raise ValueError(f"{source}: claim {c.get('claim')!r} ({c.get('code')}): run "
                                 f"{rid!r} is not a planned run of that code with its seeds")
        claims.append(PlannedClaim(str(c["claim"]), str(c["code"]), tuple(c["runs"]), seeds,
                                   dict(c.get("first_round") or {})))
    return Plan(tuple(runs), tuple(claims))


def plan_commit(root: Path, path: Path = PLAN) -> str | None:
    """The short hash of the commit that added the plan, or None (not committed, no git)."""
    import subprocess

    try:
        out = subprocess.run(["git", "log", "--diff-filter=A", "--format=%h", "--", str(path)],
                             cwd=root, capture_output=True, text=True, timeout=10,
                             check=True).stdout.split()
    except (OSError, subprocess.SubprocessError):
        return None
    return out[-1] if out else None


def plan_sentence(plan: Plan, trained: int, commit: str | None) -> str:
    """The Method's sentence on the confirmatory round: what it checks, that it was fixed
    first (and where), and how far it is."""
    ours = sum(c.code == "study" for c in plan.claims)
    fixed = f"commit {commit}" if commit else "its file"
    state = ("none of its runs has trained yet, so every verdict below is the first round's"
             if not trained else
             f"{trained} of its {len(plan.runs)} runs have trained, and none of its claims is "
             f"judged on them yet: every verdict below is still the first round's")
    return (f"A confirmatory round is pre-registered: {len(plan.claims)} claim checks "
            f"({ours} on our code, {len(plan.claims) - ours} on the replica's), each on fresh "
            f"seeds (100 and up) that no earlier run of its configuration used, with its "
            f"first-round test and margin, fixed in {PLAN} ({fixed}) before any of its "
            f"{len(plan.runs)} runs trained; {state}.")


#: fields of a source params file that place it in the study; a confirmatory run drops them
_PLACING = ("table", "row", "figure", "results_from", "published_regret", "seeds", "label")


def params_texts(plan: Plan, root: Path) -> dict[str, str]:
    """{params file (relative to ``root``): its YAML} of every confirmatory run: the source
    file's configuration without what places it in the study (table, row, figure,
    results_from, published value), on the plan's seeds (ours where our code runs it, else
    the replica's: the sweep gives each code its own, :func:`rlstudy.sweep.plan.confirm_codes`).
    Written once, after the plan's commit; the sweep trains them."""
    by_base: dict[str, list[PlannedRun]] = {}
    for r in plan.runs:
        by_base.setdefault(r.id if r.code == "study" else r.id.split("/", 1)[1], []).append(r)
    out = {}
    for base, runs in sorted(by_base.items()):
        raw = yaml.safe_load((root / runs[0].source).read_text())
        kept = {k: v for k, v in raw.items() if k not in _PLACING}
        study = [r for r in runs if r.code == "study"]
        seeds = list((study or runs)[0].seeds)
        codes = " and ".join(sorted({"ours" if r.code == "study" else "the replica's"
                                     for r in runs}))
        head = (f"# The confirmatory round (params/confirm/plan.yaml): {runs[0].source}'s "
                f"configuration on fresh seeds, for {codes} code; generated from the plan, "
                f"not edited by hand\n")
        body = yaml.safe_dump({**kept, "seeds": seeds,
                               "label": f"{raw.get('label', base)}, confirmatory seeds"},
                              sort_keys=False, width=100, allow_unicode=True)
        out[f"params/{base}.yaml"] = head + body
    return out
