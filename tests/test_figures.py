"""rlstudy.report.figures: which curves each figure draws, and its caption from the data.

And every figure's alt text and numbered caption (through rlstudy.report.html.figure_html).
"""

from report_fixtures import write_run
from rlstudy import report as R


def test_figure_falls_back_to_the_seed_rows(tmp_path):
    for name, agg, table in [("a", "mean", 1), ("b", "max", 2)]:
        write_run(tmp_path / "dqn/cartpole" / name,
                  dict(algorithm="dqn", env="CartPole-v1", aggregation=agg, episodes=20,
                       table=table, row=1))
    store = R.load_runs(tmp_path)
    assert [k.split(",")[0] for k in R.figure_curves(store, 2)] == ["type 1 (mean)",
                                                                     "type 2 (max)"]


def test_every_figure_has_alt_text_and_a_numbered_caption(store):
    import matplotlib
    matplotlib.use("Agg")

    html = R.figure_html(*R.scatter_plot(store, 7))
    assert html.startswith('<figure class="rl-figure"><img alt="Figure 7: ')
    assert "<b>Figure 7:</b>" in html
    fig, caption = R.claims_forest(R.check_claims(store), 8)
    assert fig is not None and caption.startswith("Figure 8:")
    fig.clf()


def test_figure_caption_counts_the_seeds_of_both_codes(store):
    two = R.figure_caption(store, 2)
    assert two.startswith("Figure 2: Episodic return against episode for both types on "
                          "CartPole-v1, Dueling DQN, 5 seeds; left: our corrected code, right: "
                          "the replica (the original's code), 5 seeds. ")
    assert two.endswith("dotted: the original's solved bar (195).")
    four = R.figure_caption(store, 4)  # the replica has no 10-seed runs
    assert ", 10 seeds; ours only: the replica ran the original's table rows" in four
    assert four.endswith("dotted: the original's solved bar (−100).")
