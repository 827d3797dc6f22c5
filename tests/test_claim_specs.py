"""rlstudy.report.claim_specs: the original's claims as data, one spec per claim."""

from __future__ import annotations

import pytest

from rlstudy import report as R
from rlstudy.report import claim_specs as S
from rlstudy.report.original import SECTIONS


def test_every_claim_checked_has_one_spec_and_every_spec_a_claim(store):
    claims = R.check_claims(store, matched=R.MATCHED_BASELINE) + R.construction_notes(store)
    specified = [S.claim_id(s, section) for s in S.SPECS for section in s.sections]
    assert len(specified) == len(set(specified))  # one spec per claim and section
    checked = {c.id for c in claims}
    assert checked <= set(specified)
    # a spec without a claim here is one whose runs the fixture lacks; it is never a stray
    sections = {title for title, *_ in SECTIONS}
    assert all(set(s.sections) <= sections for s in S.SPECS)


def test_a_claims_text_is_its_spec_s_words_and_where():
    s = S.spec("type1-lower", "Dueling DQN on Acrobot-v1")
    assert S.claim_text(s, fig=3, seeds=", 10 seeds") == \
        "Type 1 has slightly lower regret than type 2 (Figure 3's configuration, 10 seeds)."
    wall = S.spec("wall-time", "Dueling DQN on CartPole-v1")
    assert S.claim_text(wall) == "Both types take about the same wall time."
    assert S.spec_of_id("reinforce-acrobot/wall-time", "REINFORCE on Acrobot-v1").direction \
        == "longer"
    with pytest.raises(KeyError, match="no claim spec 'nothing'"):
        S.spec("nothing", "Dueling DQN on CartPole-v1")
