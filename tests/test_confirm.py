"""The pre-registered confirmatory round (params/confirm/plan.yaml): fixed before its seeds
trained, on seeds no earlier run of each configuration has used, and of claims that exist."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import pandas as pd
import pytest

from rlstudy.config import config_hash, load_config, with_overrides
from rlstudy.report.confirm import PLAN, load_plan
from rlstudy.sweep import load_variants

ROOT = Path(__file__).resolve().parents[1]
PLAN_FILE = ROOT / PLAN


def _git(*args: str) -> str:
    return subprocess.run(["git", *args], cwd=ROOT, capture_output=True, text=True,
                          check=True).stdout.strip()


def _in_git() -> bool:
    try:
        return bool(_git("rev-parse", "--git-dir"))
    except (OSError, subprocess.CalledProcessError):
        return False


def _first_round() -> pd.DataFrame:
    """claims.csv as it was when the plan was committed (today's, before that)."""
    import io

    added = _git("log", "--diff-filter=A", "--format=%H", "--", str(PLAN)).splitlines() \
        if _in_git() else []
    text = (_git("show", f"{added[-1]}:reports/claims.csv") if added
            else (ROOT / "reports/claims.csv").read_text())
    return pd.read_csv(io.StringIO(text)).set_index("claim_id")


def test_the_plan_names_claims_of_the_first_round_and_runs_it_trains():
    plan = load_plan(PLAN_FILE)
    claims = _first_round()
    assert plan.claims and plan.runs
    for c in plan.claims:
        assert c.claim in claims.index, c.claim
        outcome = claims.loc[c.claim, "outcome_ours" if c.code == "study" else "outcome_replica"]
        assert c.first_round["outcome"] == outcome  # the verdict it is judged beside
    for r in plan.runs:
        assert (ROOT / r.source).is_file(), r.source
        assert r.id.endswith("-confirm") and r.id.startswith("replica/") == (r.code == "replica")
    assert {rid for c in plan.claims for rid in c.runs} == {r.id for r in plan.runs}


def _config(run_source: str, code: str) -> str:
    cfg = load_config(ROOT / run_source)
    if code == "replica":
        (replica,) = load_variants(ROOT / "params")
        cfg = with_overrides(cfg, **replica.fields.get(cfg.algorithm, {}))
    return config_hash(cfg)


def test_its_seeds_are_disjoint_from_every_earlier_run_of_each_configuration():
    plan = load_plan(PLAN_FILE)
    earlier: dict[str, set[int]] = {}
    for meta in (ROOT / "reports/runs").rglob("meta.json"):
        m = json.loads(meta.read_text())
        rid = meta.parent.relative_to(ROOT / "reports/runs").as_posix()
        if any(r.id == rid for r in plan.runs):
            continue  # a planned run's own seeds
        earlier.setdefault(m["config_hash"], set()).update(m["seeds"])
    assert earlier
    for r in plan.runs:
        used = earlier.get(_config(r.source, r.code), set())
        assert used, f"{r.id}: no earlier run of its configuration (is its config right?)"
        assert not used & set(r.seeds), (r.id, sorted(used & set(r.seeds)))


@pytest.mark.skipif(not _in_git(), reason="needs the repository's history")
def test_the_plan_is_unchanged_since_its_commit_and_its_runs_came_after_it():
    added = _git("log", "--diff-filter=A", "--format=%H", "--", str(PLAN)).splitlines()
    if not added:
        pytest.skip("the plan is not committed yet")
    first = added[-1]
    assert _git("show", f"{first}:{PLAN}") == PLAN_FILE.read_text().rstrip("\n"), \
        "params/confirm/plan.yaml changed after it was committed"
    for r in load_plan(PLAN_FILE).runs:
        meta = ROOT / "reports/runs" / r.id / "meta.json"
        if not meta.is_file():
            continue  # not trained yet
        commit = json.loads(meta.read_text())["git_commit"].removesuffix("-dirty")
        done = subprocess.run(["git", "merge-base", "--is-ancestor", first, commit], cwd=ROOT)
        assert done.returncode == 0, f"{r.id} trained at {commit}, not after the plan ({first})"


def test_a_malformed_plan_is_one_line(tmp_path: Path):
    bad = tmp_path / "plan.yaml"
    bad.write_text("runs:\n- {id: a-confirm, from: x.yaml, code: study, seeds: [5, 1]}\n"
                   "claims: []\n")
    with pytest.raises(ValueError, match=r"plan.yaml: run 'a-confirm': give \[first, last\]"):
        load_plan(bad)
    bad.write_text("runs:\n- {id: a-confirm, from: x.yaml, code: study, seeds: [100, 104]}\n"
                   "claims:\n- {claim: c, code: replica, runs: [a-confirm], "
                   "seeds_read: [100, 104]}\n")
    with pytest.raises(ValueError, match="is not a planned run of that code"):
        load_plan(bad)


def test_the_method_says_the_plan_was_fixed_first_and_how_far_it_is():
    from rlstudy.report.confirm import plan_sentence

    plan = load_plan(PLAN_FILE)
    none = plan_sentence(plan, 0, "abc1234")
    assert "fixed in params/confirm/plan.yaml (commit abc1234) before any of its" in none
    assert f"{len(plan.claims)} claim checks" in none and "first round's" in none
    assert f"3 of its {len(plan.runs)} runs have trained" in plan_sentence(plan, 3, None)


def test_the_rounds_params_files_are_their_sources_configuration_on_the_plans_seeds(tmp_path):
    """Generated from the plan: each file trains its source's configuration (the same
    training fields) on the planned seeds, and places itself in no table or figure."""
    import yaml

    from rlstudy.report.confirm import params_texts

    plan = load_plan(PLAN_FILE)
    texts = params_texts(plan, ROOT)
    assert len(texts) == len({r.id.removeprefix("replica/") for r in plan.runs})
    for r in plan.runs:
        rel = f"params/{r.id.removeprefix('replica/')}.yaml"
        path = tmp_path / Path(rel).name
        path.write_text(texts[rel])
        cfg, src = load_config(path), load_config(ROOT / r.source)
        assert config_hash(cfg) == config_hash(src), rel
        assert cfg.table is None and cfg.figure is None and cfg.results_from is None
        raw = yaml.safe_load(texts[rel])
        if r.code == "study":
            assert tuple(raw["seeds"]) == r.seeds


def test_a_plan_entry_missing_a_field_is_one_line(tmp_path: Path):
    bad = tmp_path / "plan.yaml"
    bad.write_text("runs:\n- {id: a-confirm, code: study, seeds: [100, 101]}\nclaims: []\n")
    with pytest.raises(ValueError, match="malformed entry .*a run needs id, from, code, seeds"):
        load_plan(bad)
