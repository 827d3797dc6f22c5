"""rlstudy.report.original: the original report as data.

Its tables, figures and sections agree with each other, its defects are numbered, and each
inference is checked or says why not.
"""

import dataclasses

import pytest

from rlstudy import report as R
from rlstudy.report.original import DEFECT_NAMES


def test_every_inference_of_the_original_is_checked_or_says_why_not(store):
    """The appendix's list: each inference names checks that exist, or why none does; and
    every check the report runs covers some inference."""
    from rlstudy.report.original import INFERENCES

    ids = {c.id for c in R.check_claims(store)}
    named = {cid for inf in INFERENCES for cid in inf.checks}
    matched = {f"reinforce-{env}/baseline-matched" for env in ("cartpole", "acrobot")}
    assert named - ids <= matched, named - ids  # those need the matched ablation runs
    assert ids <= named, ids - named
    assert all(bool(inf.checks) != bool(inf.untested) for inf in INFERENCES)
    table = R.inferences_table(R.check_claims(store))
    assert len(table) == len(INFERENCES)
    assert table["Checked by (our verdict)"].str.startswith("not tested: ").sum() == sum(
        not inf.checks for inf in INFERENCES)


def test_the_sections_cover_every_table_and_figure_once_in_the_originals_order():
    tables = [t for *_, ts, _ in R.SECTIONS for t in ts]
    figures = [f for *_, fs in R.SECTIONS for f in fs]
    assert tables == sorted(R.SEED_TABLES) == list(range(1, 9))
    assert figures == sorted(R.SEED_FIGURES) == list(range(2, 7))
    for title, algo, env, ts, fs in R.SECTIONS:
        assert title == f"{dict(R.ALGORITHMS)[algo]} on {env}"
        assert all((R.SEED_TABLES[t].algorithm, R.SEED_TABLES[t].env) == (algo, env) for t in ts)
        assert all((R.SEED_FIGURES[f].algorithm, R.SEED_FIGURES[f].env) == (algo, env)
                   for f in fs)
    assert [a for a, _ in R.ALGORITHMS] == list(dict.fromkeys(s[1] for s in R.SECTIONS))


def test_a_figures_default_rows_are_rows_of_its_own_part():
    for spec in R.SEED_FIGURES.values():
        for t, r in spec.default_rows:
            table = R.SEED_TABLES[t]
            assert (table.algorithm, table.env) == (spec.algorithm, spec.env)
            assert 1 <= r <= table.n_rows
    assert sum(t.n_rows for t in R.SEED_TABLES.values()) == 27
    assert set(R.SEED_SOLVED) == {t.env for t in R.SEED_TABLES.values()}
    with pytest.raises(dataclasses.FrozenInstanceError):
        R.SEED_TABLES[1].n_rows = 5


def test_the_defects_are_numbered_from_one_and_named():
    assert [d.number for d in R.DEFECTS] == list(range(1, len(R.DEFECTS) + 1))
    assert DEFECT_NAMES[2] == "target sync by episode"
    assert all(d.listing.startswith("Listing ") for d in R.DEFECTS if d.quote)


@pytest.mark.parametrize(("table", "row", "episodes"), [
    (1, 1, 500), (2, 4, 500), (3, 1, 1000), (4, 3, 1000),  # DQN: by env
    (5, 1, 1000), (5, 2, 500), (6, 5, 500), (8, 3, 1000), (8, 4, 500)])  # REINFORCE: last row
def test_seed_episodes_by_table_and_row(table, row, episodes):
    assert R.seed_episodes(table, row) == episodes


def test_the_citation_names_the_original():
    assert "CS6700" in R.CITATION and "Gadipudi" in R.CITATION and "2024" in R.CITATION
