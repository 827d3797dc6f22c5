"""rlstudy.report.conclusions: the discussion follows where the published values sit.

And it says nothing of runs that are not there (nor does the summary).
"""

import shutil

from rlstudy import report as R


def test_the_discussion_follows_where_the_published_values_sit(tmp_path, runs_root, store):
    """One sentence per algorithm and one for the claims; a replica that misses most rows
    says its code does not account for the published numbers; a defect is said to change
    regret after Holm's adjustment only where an adjusted comparison decides."""
    claims = R.check_claims(store)
    said = R.discussion(store, claims, R.check_claims(store, series=R.REPLICA))
    assert [s.split(":")[0] for s in said[:2]] == ["Dueling DQN", "REINFORCE"] and len(said) == 3
    rep, eff = R.reproduction(store), R.ablation_effects(store)
    for s, algo in zip(said, ("dqn", "reinforce")):
        part = rep[rep["algorithm"] == algo]
        held = int((part["replica_position"] == "within").sum())
        assert f"holds the published value on {held} of {len(part)} rows" in s
        assert ("does not account" in s) == (2 * held <= len(part))
        mine = eff[eff["single"].astype(bool) & eff["reference"].map(
            lambda r, algo=algo: store.runs.loc[r, "algorithm"] == algo).astype(bool)]
        assert ("after Holm's adjustment (" in s) == bool(
            (mine["holm_direction"] != "inconclusive").any())
    assert said[2].startswith("Of the ") and "turn" in said[2]


def test_the_discussion_and_summary_say_nothing_of_runs_that_are_not_there(tmp_path, runs_root):
    root = tmp_path / "runs"  # the study alone: no replica, no ablation
    shutil.copytree(runs_root, root, ignore=shutil.ignore_patterns("replica", "ablations"))
    store = R.load_runs(root)
    claims = R.check_claims(store)
    replica = R.check_claims(store, series=R.REPLICA)
    said = R.discussion(store, claims, replica)
    assert len(said) == 2  # no claims sentence: the replica checks none
    assert not any("replica" in s or "Figure 10" in s for s in said), said
    rep = R.reproduction(store)
    within = int((rep[rep["algorithm"] == "dqn"]["ours_position"] == "within").sum())
    assert said[0].startswith(f"Dueling DQN: our corrected code holds the published value on "
                              f"{within or 'none'} of {int((rep['algorithm'] == 'dqn').sum())}")
    summary = " ".join(R.summary_sentences(store, claims, replica))
    assert "replica" not in summary and "ablations" not in summary
