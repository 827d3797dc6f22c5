"""rlstudy.report.ablation_plan: which runs each ablation compares, and with what.

Each variant's reference, which variants change one thing only, the runs the ablations read
and the matched baseline pair that a claim reads. (The analysis of the ablations is
tests/test_ablations.py's.)
"""

from rlstudy.report import ablation_plan as P
from rlstudy.report.original import DEFECT_NAMES


def test_each_variant_is_compared_with_its_groups_default_or_the_one_it_names():
    a, b = P.Variant("a", "x/a"), P.Variant("b", "x/b")
    c, d = P.Variant("c", "x/c", "b"), P.Variant("d", "x/d", None)
    g = P.Group("CartPole-v1", (a, b, c, d))
    assert P.reference(g, a) is None  # the default is the reference
    assert P.reference(g, b) is a and P.reference(g, c) is b
    assert P.reference(g, d) is None  # against None: a reference of its own
    assert g.title == "CartPole-v1" and P.Group("E", (a,), name="E, T1.3").title == "E, T1.3"


def test_only_the_replicas_run_changes_everything_at_once():
    assert P.Variant("x", "ablations/critic/cartpole-frozen").single
    assert not P.Variant("x", "replica/dqn/cartpole/type1-egreedy-e0.1-lr1e-3").single
    for ab in P.ABLATIONS:
        for g in ab.groups:
            assert g.variants[0].defect is None and g.variants[0].single  # ours, corrected
            for v in g.variants:
                assert v.defect is None or v.defect in DEFECT_NAMES, (ab.key, v.label)
                if v is not g.variants[0]:
                    assert v.against is None or P.reference(g, v) in g.variants


def test_ablation_runs_hold_every_variant_the_published_rows_and_the_matched_pair():
    runs = P.ablation_runs()
    for ab in P.ABLATIONS:
        for g in ab.groups:
            assert {v.run for v in g.variants} <= runs
            assert g.published_row is None or g.published_row in runs
    critic = next(ab for ab in P.ABLATIONS if ab.key == "critic")
    for g in critic.groups:
        with_b, without = P.MATCHED_BASELINE[g.env]
        assert with_b == g.variants[0].run and without in {v.run for v in g.variants}
    assert set(P.MATCHED_BASELINE) == {"CartPole-v1", "Acrobot-v1"}
    keys = [ab.key for ab in P.ABLATIONS]
    assert len(keys) == len(set(keys))
