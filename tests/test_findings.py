"""rlstudy.report.findings: claims.csv and rows.csv, the findings as data.

With the issue's columns, and the same bytes from the same runs.
"""

import pandas as pd

from rlstudy import report as R


def test_the_findings_files_have_the_issues_columns_and_the_same_bytes_twice(store, tmp_path):
    ours, replica = R.check_claims(store), R.check_claims(store, series=R.REPLICA)
    first = R.write_findings(tmp_path / "a", store, ours, replica)
    again = R.write_findings(tmp_path / "b", R.load_runs(store.root), R.check_claims(store),
                             R.check_claims(store, series=R.REPLICA))
    for k in ("claims", "rows"):
        assert first[k].read_bytes() == again[k].read_bytes()
    claims = pd.read_csv(first["claims"])
    assert list(claims.columns) == ["claim_id", "claim", "said_in", "reads", "direction",
                                    "margin", "quantity", "runs", "n_a", "n_b",
                                    "estimate", "low", "high", "clipped", "test", "p", "p_holm",
                                    "outcome_ours", "outcome_replica", "estimate_replica",
                                    "low_replica", "high_replica", "p_replica",
                                    "p_holm_replica", "n_a_replica", "n_b_replica",
                                    "replica_not_checked", "seeds_needed", "runs_needed",
                                    "minutes_needed", "seeds_needed_replica",
                                    "runs_needed_replica", "minutes_needed_replica"]
    assert len(claims) == len(ours) and claims["claim_id"].is_unique
    tested = claims["p"].notna()
    assert (claims.loc[tested, "p_holm"] >= claims.loc[tested, "p"] - 1e-12).all()
    rows = pd.read_csv(first["rows"])
    assert list(rows.columns) == ["table", "row", "published", "ours_mean", "ours_sd",
                                  "ours_low", "ours_high", "replica_mean", "replica_sd",
                                  "replica_low", "replica_high", "n_seeds", "n_learned",
                                  "learned_low", "learned_high", "replica_n_seeds",
                                  "replica_n_learned", "replica_learned_low",
                                  "replica_learned_high"]
    assert (rows["n_learned"] <= rows["n_seeds"]).all()


def test_claims_frame_without_the_replica_says_not_checked_and_why(store):
    ours = R.check_claims(store)
    frame = R.claims_frame(ours)
    assert list(frame.columns) == R.findings.CLAIM_COLUMNS and len(frame) == len(ours)
    assert (frame["outcome_replica"] == "not checked").all()
    assert (frame["replica_not_checked"] == "the replica has no check of this claim").all()
    assert frame["p_replica"].isna().all()
    assert list(frame["runs"]) == [";".join(c.runs) for c in ours]
    assert list(frame["outcome_ours"]) == [c.verdict for c in ours]
    both = R.claims_frame(ours, ours)  # the same claims as the "replica": every id matched
    checked = R.explain.checked_claims(ours)
    assert list(both["outcome_replica"]) == [c.verdict if c.id in checked else "not checked"
                                             for c in ours]
    assert list(R.claims_frame([]).columns) == R.findings.CLAIM_COLUMNS


def test_the_replica_s_numbers_stand_beside_ours_so_its_verdicts_can_be_audited(store):
    ours, replica = R.check_claims(store), R.check_claims(store, series=R.REPLICA)
    frame = R.claims_frame(ours, replica).set_index("claim_id")
    checked = R.explain.checked_claims(replica)
    assert checked, "the fixture's replica checks some claims"
    for cid, q in checked.items():
        row = frame.loc[cid]
        assert row["outcome_replica"] == q.verdict and row["replica_not_checked"] == ""
        assert (row["n_a_replica"], row["n_b_replica"]) == (q.result.n_a, q.result.n_b)
        for col, value in (("estimate_replica", q.result.estimate), ("p_replica", q.result.p),
                           ("p_holm_replica", q.p_holm)):
            assert (pd.isna(row[col]) and pd.isna(value)) or row[col] == value, (cid, col)
    for cid in set(frame.index) - set(checked):
        assert frame.loc[cid, "outcome_replica"] == "not checked"
        assert frame.loc[cid, "replica_not_checked"] != ""


def test_claims_csv_names_only_runs_that_exist(store):
    ours, replica = R.check_claims(store), R.check_claims(store, series=R.REPLICA)
    for runs in R.claims_frame(ours, replica)["runs"]:
        assert all(r in store.runs.index for r in runs.split(";") if r), runs


def test_a_last_digit_difference_writes_the_same_file(store, tmp_path):
    """A regression's last digits follow the machine's BLAS: the files must not."""
    import dataclasses
    import math

    ours = R.check_claims(store)
    c = next(c for c in ours if math.isfinite(c.result.estimate) and c.result.estimate != 0)
    nudged = dataclasses.replace(c, result=dataclasses.replace(
        c.result, estimate=math.nextafter(c.result.estimate, math.inf)))
    a = R.write_findings(tmp_path / "a", store, ours)
    b = R.write_findings(tmp_path / "b", store, [nudged if x is c else x for x in ours])
    assert a["claims"].read_bytes() == b["claims"].read_bytes()
    # and it still tells numbers apart where they differ
    moved = dataclasses.replace(c, result=dataclasses.replace(
        c.result, estimate=c.result.estimate * (1 + 1e-9)))
    m = R.write_findings(tmp_path / "m", store, [moved if x is c else x for x in ours])
    assert a["claims"].read_bytes() != m["claims"].read_bytes()


def test_every_undecided_claim_names_the_seeds_it_would_need_or_why_none_would(store):
    ours = R.check_claims(store)
    frame = R.claims_frame(ours, None, store).set_index("claim_id")
    for c in ours:
        row = frame.loc[c.id]
        if c.verdict != "inconclusive":
            assert pd.isna(row["seeds_needed"]), c.id
        elif pd.isna(row["seeds_needed"]):
            assert c.reason and "would need about" not in c.reason, c.id  # says why not
        else:
            assert row["seeds_needed"] > max(c.result.n_a, c.result.n_b)
            n = int(row["seeds_needed"])
            assert (f"about {n:,} " if n <= 2000 else "more than 2,000 ") in c.reason
            if c.result.unit == "seeds a side":
                assert row["runs_needed"] == len(c.runs) and row["minutes_needed"] > 0


def test_claims_csv_is_written_from_the_claims_specs(store):
    """Each claim's row carries its spec: where the original says it, what the check reads,
    the direction and margin of its words; every claim checked has a spec, every spec a
    claim."""
    from rlstudy.report.claim_specs import SPECS, claim_id

    ours = R.check_claims(store) + R.construction_notes(store)
    frame = R.claims_frame(ours).set_index("claim_id")
    assert (frame["reads"] != "").all() and (frame["direction"] != "").all()
    assert frame.loc["dqn-cartpole/type1-lower", "direction"] == "slightly lower"
    assert frame.loc["dqn-cartpole/softmax-general", "said_in"] == "Tables 1, 2"
    specified = {claim_id(s, section) for s in SPECS for section in s.sections}
    assert {c.id for c in ours} <= specified

