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


def test_a_directional_claim_shown_negligible_is_worded_as_equal_within_the_margin():
    """'Type 1 has lower regret' decided equivalent contradicts the claim, and says why in
    words a student can repeat."""
    from rlstudy.report.facts import ClaimFact
    from rlstudy.report.numbering import REPORT
    from rlstudy.report.summary import _claims_findings

    def fact(section: str, ours: str) -> ClaimFact:
        return ClaimFact("x", "Type 1 has lower regret than type 2", section, ours, None,
                         "undecided", False)

    text = " ".join(_claims_findings((fact("Dueling DQN on CartPole-v1", "refuted"),
                                      fact("Dueling DQN on Acrobot-v1", "equivalent")), REPORT))
    assert ("“Type 1 has lower regret than type 2” (CartPole-v1; Acrobot-v1, the two sides "
            "equal within the margin)") in text
    assert text.startswith("They contradict")
