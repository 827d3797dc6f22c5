"""rlstudy.report.explain: what explains the original's numbers.

One sentence per row the replica misses, the closest single defect, and the claims under
both codes.
"""

from rlstudy import report as R


def test_each_row_the_replica_misses_gets_one_sentence_that_says_which_way(store, monkeypatch):
    rep = R.reproduction(store)
    missed = rep[rep["replica_position"].isin(["below", "above"])]
    sentences = R.unexplained_sentences(store)
    assert len(sentences) == len(missed) > 0
    for (_, r), s in zip(missed.iterrows(), sentences):
        assert s.startswith(f"{r['name']}: the replica's") and f"is {r['replica_position']}" in s
        if r["ours_position"] == "within":
            assert "no defect is needed" in s
        else:
            assert ("short of it" in s) == (r["replica_position"] == "below")
            assert ("overshoot" in s) == (r["replica_position"] == "above")
    # the single defect named is Table 14's: the one closest to the published value
    from rlstudy.report import explain

    row = missed[missed["ours_position"] != "within"].iloc[0]
    others = [i for i in store.runs.index if i.startswith("dqn/") and i != row["run_id"]][:3]
    singles = {row["run_id"]: [(f"defect {k + 1} (x)", run) for k, run in enumerate(others)]}
    monkeypatch.setattr(explain, "single_defects", lambda _store: singles)
    label, per_episode = explain.closest_single(store, row, singles)
    pub = row["published_per_episode"]
    assert all(abs(per_episode - pub) <= abs(store.seed_regrets(r).mean()
                                              / store.matrix(r).shape[1] - pub) for r in others)
    fresh = R.load_runs(store.root)  # the missed rows are derived once per store
    said = explain.unexplained_sentences(fresh)[list(missed["name"]).index(row["name"])]
    assert f"{label} comes closest" in said
    table = explain.explain_table(fresh).set_index("Row")
    assert table.loc[row["name"], "Closest single defect (per episode)"].startswith(label)
    short = explain.explain_table(fresh, missed_only=True)
    assert list(short["Row"]) == list(missed["name"])  # here the replica misses every row


def test_claims_on_the_replica_and_what_changes(store):
    ours, replica = R.check_claims(store), R.check_claims(store, series="replica")
    assert len(replica) > 10 and all(c.verdict in ("confirmed", "refuted", "equivalent",
                                                   "inconclusive") for c in replica)
    compared = R.claims_compared(ours, replica)
    assert len(compared) == len(ours)
    assert set(compared["Reading"]) <= {"true of both codes", "true of the original's code only",
                                        "true of the corrected code only", "true of neither",
                                        "undecided"}
    changed = R.changed_claims(ours, replica)
    assert all(c.verdict != q.verdict for c, q in changed)


def test_compared_sentence_counts_what_the_replica_cannot_check(store):
    ours = R.check_claims(store)
    n = len(ours)
    assert R.compared_sentence(ours, []) == (
        f"Under the original's own code, 0 of the {n} claims get another verdict than under "
        f"ours ({n} cannot be checked on the replica's runs); Table 10 reads each pair.")
    same = R.compared_sentence(ours, ours)
    assert same.startswith(f"Under the original's own code, 0 of the {n} claims")


def test_the_missed_rows_are_those_the_replica_misses_each_with_its_closest_single(store):
    """missed_rows(): one fact per row outside the replica's interval, derived once per store,
    which the explain table, its sentences and the summary's unexplained rows read."""
    import pytest

    from rlstudy.report import explain
    from rlstudy.report import facts as F

    rep = R.reproduction(store)
    missed = rep[rep["replica_position"].isin(["below", "above"])]
    rows = explain.missed_rows(store)
    assert rows is explain.missed_rows(store)
    assert [m.name for m in rows] == list(missed["name"]) and rows
    singles = explain.single_defects(store)
    for m, (_, r) in zip(rows, missed.iterrows()):
        assert m.side == r["replica_position"]
        assert m.ours_within == (r["ours_position"] == "within")
        ci = r["replica_ci"]
        edge = ci.high if m.side == "below" else ci.low
        assert m.gap == pytest.approx(abs(edge - r["published"])) and m.gap >= 0
        assert m.closest == explain.closest_single(store, r, singles)
    assert [u.row for u in F.report_facts(store, []).unexplained] == [
        m.name for m in rows if not m.ours_within]
