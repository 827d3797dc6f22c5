"""rlstudy.report.summary: the first page's findings, in at most ten sentences."""

import re
from dataclasses import replace

import pytest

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

    assert said and all(f"“{claim_words(c)}”" in text for c in said)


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
    assert text.startswith("Of the original's conclusions, our corrected runs contradict")


OUTCOME_MIXES = {  # ours' headline outcome per claim, cycled over the claims
    "all confirmed": ["confirmed"], "none confirmed": ["refuted", "equivalent"],
    "all undecided": ["inconclusive"], "refuted and undecided": ["refuted", "inconclusive"],
    "confirmed and undecided": ["confirmed", "inconclusive"],
    "every outcome": ["confirmed", "refuted", "equivalent", "inconclusive"],
    "depends and undecided": ["depends", "inconclusive"],
    "only depends": ["depends"],
}
REPLICA_MIXES = {"replica not checked": None, "replica undecided": ["inconclusive"],
                 "replica the same": "same", "replica the other way": ["refuted", "confirmed"]}


@pytest.mark.parametrize("replica", REPLICA_MIXES, ids=str)
@pytest.mark.parametrize("ours", OUTCOME_MIXES, ids=str)
def test_the_summary_words_every_mix_of_outcomes(store, ours: str, replica: str):
    """Hand-made headline outcomes, on both codes: the summary builds, each finding one
    sentence, and every claim decided on our code is named in its own words (a summary cut
    out of another sentence broke when no claim was supported)."""
    from rlstudy.report.facts import claim_words

    real = R.check_claims(store)
    cycle = OUTCOME_MIXES[ours]
    mine = [replace(c, verdict=cycle[i % len(cycle)]) for i, c in enumerate(real)]
    rep_mix = REPLICA_MIXES[replica]
    theirs = (None if rep_mix is None else
              [replace(c, verdict=c.verdict) for c in mine] if rep_mix == "same" else
              [replace(c, verdict=rep_mix[i % len(rep_mix)]) for i, c in enumerate(real)])
    sentences = R.summary_sentences(store, mine, theirs)
    text = " ".join(sentences)
    for s in sentences:
        assert s.endswith(".") and not re.search(r"[a-z0-9)]\. [A-Z]", s), s
    decided = [c for c in mine if c.verdict != "inconclusive"]
    assert all(f"“{claim_words(c)}”" in text for c in decided)
    if any(c.verdict == "depends" for c in mine):
        assert "on another factor the rows differ in" in text
    undecided = sum(c.verdict == "inconclusive" for c in mine)
    if undecided and decided:
        assert f"{undecided} stay undecided" in text
    if not decided:
        assert f"All {len(mine)} checks of the original's conclusions stay undecided" in text
    elif any(c.verdict not in ("inconclusive", "depends") for c in mine):
        assert "our corrected runs support" in text or "our corrected runs contradict" in text
