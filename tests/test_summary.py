"""rlstudy.report.summary: the first page's findings, in at most ten sentences."""

import re

from rlstudy import report as R


def test_the_summary_gives_findings_in_at_most_ten_sentences(store):
    """Findings, not tallies: the replica, the corrected code per algorithm, the defects by
    name, the claims in their own words; one sentence per bullet."""
    matched = R.check_claims(store)
    sentences = R.summary_sentences(store, matched, R.check_claims(store, series=R.REPLICA))
    assert 5 <= len(sentences) <= 10
    for s in sentences:  # one sentence per bullet: no full stop before its end
        assert not re.search(r"[a-z0-9)]\. [A-Z]", s), s
    assert sentences[0].startswith("Run as the original's code ran")
    text = " ".join(sentences)
    for algo in ("Dueling DQN", "REINFORCE"):
        assert f"{algo}'s" in text
    said = [c for c in matched if c.verdict != "inconclusive"]
    from rlstudy.report.facts import claim_words

    assert said and all(f"“{claim_words(c.text)}”" in text for c in said)
