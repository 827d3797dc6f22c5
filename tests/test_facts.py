"""report/facts.py: the headline facts, on hand-made stores (the fixture's synthetic runs),
against counts made here from the same store; and the summary worded from them."""

import math
import shutil

import pandas as pd
import pytest

from report_fixtures import rewrite, write_all_runs, write_extra_runs, write_replica_runs, write_run
from rlstudy import report as R
from rlstudy.report import facts as F
from rlstudy.report import plan


@pytest.fixture(scope="module")
def store(tmp_path_factory) -> R.RunStore:
    root = tmp_path_factory.mktemp("facts") / "runs"
    return R.load_runs(write_replica_runs(write_extra_runs(write_all_runs(root))))


def test_claim_words_come_from_the_claims_spec_not_its_text(store):
    """No claim is read by matching its words: the checks set each claim's words from its
    spec (report/claim_specs.py); a hand-made claim without them gives its text."""
    import dataclasses

    claims = R.check_claims(store)
    c = next(c for c in claims if c.id == "dqn-cartpole/type1-lower")
    assert F.claim_words(c) == "Type 1 has slightly lower regret than type 2"
    assert all(F.claim_words(c) and F.claim_words(c) != c.text for c in claims)
    assert F.claim_words(dataclasses.replace(c, words="")) == c.text.rstrip(".")


def test_parts_count_the_rows_as_the_reproduction_places_them(store):
    rep = R.reproduction(store)
    facts = F.report_facts(store, R.check_claims(store), R.check_claims(store, series=R.REPLICA))
    assert [p.algorithm for p in facts.parts] == ["dqn", "reinforce"]
    for p in facts.parts:
        part = rep[rep["algorithm"] == p.algorithm]
        assert p.rows == len(part)
        assert (p.below, p.within, p.above) == tuple(
            int((part["ours_position"] == k).sum()) for k in ("below", "within", "above"))
        ratio = part["ours_mean"] / part["published"]
        assert p.ratio_low == pytest.approx(ratio.min()) and p.ratio_high == pytest.approx(
            ratio.max())
        assert p.replica_held == int((part["replica_position"] == "within").sum())


def test_claims_carry_both_verdicts_and_whether_our_runs_support_them(store):
    ours, replica = R.check_claims(store), R.check_claims(store, series=R.REPLICA)
    facts = F.report_facts(store, ours, replica)
    assert [c.id for c in facts.claims] == [c.id for c in ours]
    for fact, claim in zip(facts.claims, ours):
        assert fact.ours == claim.verdict
        assert fact.holds is plan.supports(claim.kind, claim.verdict)
        assert (fact.holds is None) == (claim.verdict == "inconclusive")
        assert fact.words == F.claim_words(claim)


def test_unexplained_rows_are_those_neither_code_holds(store):
    rep = R.reproduction(store)
    facts = F.report_facts(store, [])
    missed = rep[rep["replica_position"].isin(["below", "above"])
                 & (rep["ours_position"] != "within")]
    assert [u.row for u in facts.unexplained] == list(missed["name"])
    for u, (_, r) in zip(facts.unexplained, missed.iterrows()):
        ci = r["replica_ci"]
        edge = ci.high if u.side == "below" else ci.low
        assert u.gap == pytest.approx(abs(edge - r["published"])) and u.gap >= 0


def test_a_stuck_seed_is_counted_where_it_is(tmp_path):
    raw = dict(algorithm="reinforce", env="Acrobot-v1", episodes=60, table=7, row=1,
               published_regret=150000.0, seeds=[0, 1, 2])
    run = write_run(tmp_path / "reinforce/acrobot/a", raw, speed=2.0, seed=3)
    store = R.load_runs(tmp_path)
    assert F.report_facts(store, []).stuck.rows == ()
    returns = pd.read_csv(run / "returns.csv")
    returns.loc[returns["seed"] == 1, "return"] = -500.0
    rewrite(run, "returns.csv", returns)
    stuck = F.report_facts(R.load_runs(tmp_path), []).stuck
    assert stuck.rows == (("T7.1", 1, 3),) and stuck.dqn == (0, 0, 0)
    said = R.summary_sentences(R.load_runs(tmp_path), [])
    assert any("1 of 3 in T7.1" in s for s in said)


def test_each_defect_is_named_with_its_costliest_effect_first(tmp_path, store):
    """Every defect with a single-defect run has its effects, the largest first in the
    summary's sentence."""
    root = tmp_path / "runs"
    shutil.copytree(store.root, root)
    base = R.load_runs(root)
    facts = F.report_facts(base, [])
    for d in facts.defects:
        assert d.comparisons == len(d.effects) and abs(d.largest) == max(map(abs, d.effects))
        assert all(not math.isnan(e) for e in d.effects)
    costliest = sorted(facts.defects, key=lambda d: -abs(d.largest))
    assert costliest, "the fixture has single-defect ablation runs"
    said = " ".join(R.summary_sentences(base, []))
    assert f"({costliest[0].number}) {costliest[0].name}" in said


def test_the_per_build_facts_are_computed_once_per_store(store, monkeypatch):
    """reproduction(), ablation_effects() and fail_rates() are derived once per store: a
    second call reuses the first (a copy of the frame, so a caller's edit cannot leak)."""
    from rlstudy.report import ablations, diagnosis, tables

    calls = []
    real = tables._reproduction
    monkeypatch.setattr(tables, "_reproduction", lambda s: calls.append(1) or real(s))
    fresh = R.load_runs(store.root)
    first = tables.reproduction(fresh)
    first["name"] = "edited"
    second = tables.reproduction(fresh)
    assert len(calls) == 1 and (second["name"] != "edited").all()
    assert ablations.ablation_effects(fresh).equals(ablations.ablation_effects(fresh))
    assert diagnosis.fail_rates(fresh) is diagnosis.fail_rates(fresh)


def test_defect_effects_split_each_defect_by_algorithm_and_feed_both_sections(store):
    """One entry per (defect, algorithm), counted here from ablation_effects; the summary's
    DefectCost adds them up across algorithms."""
    from rlstudy.report.ablations import ablation_effects

    eff = ablation_effects(store)
    eff = eff[eff["single"].astype(bool) & eff["defect"].map(F.is_number)]
    entries = F.defect_effects(store)
    assert sum(len(e.effects) for e in entries) == len(eff)
    assert len({(e.number, e.algorithm) for e in entries}) == len(entries)
    for e in entries:
        assert len(e.effects) == len(e.held) == len(e.raw) == len(e.runs)
        assert {str(store.runs.loc[ref, "algorithm"]) for _, ref in e.runs} == {e.algorithm}
    facts = F.report_facts(store, R.check_claims(store), R.check_claims(store, "replica"))
    for d in facts.defects:
        assert d.comparisons == sum(len(e.effects) for e in entries if e.number == d.number)


def test_the_discussion_reads_the_parts_the_summary_reads(store, monkeypatch):
    """part_facts() is derived once per store: the summary's facts, the discussion and the
    limitations read the same PartFacts, and the discussion's counts are theirs."""
    calls = []
    real = F._parts
    monkeypatch.setattr(F, "_parts", lambda rep: calls.append(1) or real(rep))
    fresh = R.load_runs(store.root)
    claims, replica = R.check_claims(fresh), R.check_claims(fresh, series=R.REPLICA)
    facts = F.report_facts(fresh, claims, replica)
    said = R.discussion(fresh, claims, replica)
    limits = R.limitations(fresh, claims)
    assert len(calls) == 1 and facts.parts is F.part_facts(fresh)
    for p, s in zip(facts.parts, said):
        assert s.startswith(f"{p.name}: the replica holds the published value on "
                            f"{p.replica_held} of {p.replica_rows} rows, our corrected code on "
                            f"{p.within or 'none'} ({p.below} below, {p.above} above)")
    seeds = sorted({s for p in facts.parts for s in p.seeds})
    assert limits[0].startswith(f"Seeds: each table row has {' or '.join(map(str, seeds))} seeds")


def test_section_facts_count_each_sections_rows_and_the_summary_table_words_them(store):
    """One fact per section of the original, then the whole study; the summary table's
    counts and its furthest row are those facts, and a section without rows is all zeros."""
    rep = R.reproduction(store)
    sections = F.section_facts(store)
    assert [p.name for p in sections] == [s[0] for s in R.original.SECTIONS] + ["All"]
    assert sections[-1].rows == len(rep) == sum(p.rows for p in sections[:-1])
    tables = {s[0]: s[3] for s in R.original.SECTIONS}
    table = R.summary_table(store, R.check_claims(store))
    for p, (_, line) in zip(sections, table.iterrows()):
        assert line["Rows"] == p.rows
        assert line["Ours: below / within / above published"] == \
            f"{p.below} / {p.within} / {p.above}"
        part = rep if p.name == "All" else rep[rep["table"].isin(tables[p.name])]
        if p.rows:
            ratio = part["ours_mean"] / part["published"]
            far = ratio.map(lambda r: abs(math.log(r))).idxmax()
            assert p.furthest_row == part.loc[far, "name"]
            assert p.furthest_ratio == pytest.approx(ratio[far])
            assert line["Largest gap (ours / published)"] == \
                f"{p.furthest_row}: {p.furthest_ratio:.2f}×"
        else:
            assert part.empty and (p.below, p.within, p.above, p.furthest_row) == (0, 0, 0, "")
            assert line["Largest gap (ours / published)"] == "–"


def test_a_store_without_table_rows_has_sections_of_zeros(tmp_path):
    sections = F.section_facts(R.load_runs(tmp_path))
    assert len(sections) == len(R.original.SECTIONS) + 1
    for p in sections:
        assert (p.rows, p.below, p.within, p.above, p.replica_rows, p.furthest_row) == \
            (0, 0, 0, 0, 0, "")
        assert math.isnan(p.ratio_low) and math.isnan(p.furthest_ratio)
