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
    assert list(claims.columns) == ["claim_id", "claim", "quantity", "runs", "n_a", "n_b",
                                    "estimate", "low", "high", "clipped", "test", "p", "p_holm",
                                    "outcome_ours", "outcome_replica"]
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


def test_claims_frame_without_the_replica_leaves_its_outcome_empty(store):
    ours = R.check_claims(store)
    frame = R.claims_frame(ours)
    assert list(frame.columns) == R.findings.CLAIM_COLUMNS and len(frame) == len(ours)
    assert (frame["outcome_replica"] == "").all()
    assert list(frame["runs"]) == [";".join(c.runs) for c in ours]
    assert list(frame["outcome_ours"]) == [c.verdict for c in ours]
    both = R.claims_frame(ours, ours)  # the same claims as the "replica": every id matched
    assert list(both["outcome_replica"]) == [c.verdict for c in ours]
    assert list(R.claims_frame([]).columns) == R.findings.CLAIM_COLUMNS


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
