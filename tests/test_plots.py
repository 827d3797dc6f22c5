"""Plots: learning curves with a band, equations as PNG."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from rlstudy.plots import plot_forest, plot_learning_curves, render_math, spread_labels  # noqa: E402


def _returns(level: float) -> pd.DataFrame:
    rows = [(s, e, level + s + e) for s in range(3) for e in range(5)]
    return pd.DataFrame(rows, columns=["seed", "episode", "return"])


def test_plot_learning_curves_one_line_and_band_per_label():
    ax = plot_learning_curves({"a": _returns(0.0), "b": _returns(10.0)}, optimal=20.0)
    lines = [ln for ln in ax.get_lines() if ln.get_linestyle() == "-"]
    assert len(lines) == 2
    # the mean of seeds 0, 1, 2 at episode e is level + 1 + e
    assert list(lines[0].get_ydata()) == [1.0, 2.0, 3.0, 4.0, 5.0]
    assert len(ax.collections) >= 2  # the ±1 std bands
    assert "3 seeds" in ax.get_legend().get_texts()[0].get_text()
    plt.close("all")


def test_a_read_only_matrix_draws_the_curve_its_tidy_frame_does():
    """The report hands the store's read-only [seeds, episodes] matrix: the same lines and
    bands as the tidy frame it came from, and the matrix unchanged."""
    tidy = _returns(0.0)
    m = tidy.pivot(index="seed", columns="episode", values="return").to_numpy()
    m.setflags(write=False)
    kept = m.copy()
    frame = plot_learning_curves({"a": tidy}, smooth=2, limits=(0.0, 6.0))
    array = plot_learning_curves({"a": m}, smooth=2, limits=(0.0, 6.0))
    for got, want in zip(array.get_lines(), frame.get_lines()):
        assert np.array_equal(got.get_xdata(), want.get_xdata())
        assert np.array_equal(got.get_ydata(), want.get_ydata())
    band = [c.get_paths()[0].vertices for ax in (array, frame) for c in ax.collections
            if c.get_paths()]
    assert len(band) == 2 and np.array_equal(band[0], band[1])
    assert array.get_legend().get_texts()[0].get_text() == "a (3 seeds)"
    assert np.array_equal(m, kept)
    plt.close("all")


def test_render_math_is_png():
    png = render_math(r"Q(s,a) = V(s) + A(s,a) - \max_{a'} A(s,a')")
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 500


def test_spread_labels_leaves_no_two_labels_overlapping():
    rng = np.random.default_rng(0)
    xs, ys = rng.uniform(0, 30, 12), rng.uniform(0, 10, 12)  # a tight cluster
    widths = np.full(12, 20.0)
    cy = spread_labels(xs, ys, widths, height=7.0)
    for i in range(12):
        for j in range(i + 1, 12):
            side_by_side = xs[i] + 20 <= xs[j] or xs[j] + 20 <= xs[i]
            assert side_by_side or abs(cy[i] - cy[j]) >= 7.0 - 0.011  # the tolerance: 0.01 pt
    # a label that overlaps nothing stays at its point
    far = spread_labels(np.array([0.0, 500.0]), np.array([5.0, 5.0]), np.array([10.0, 10.0]), 7.0)
    assert list(far) == [5.0, 5.0]


def test_plot_forest_cuts_at_its_limits_and_marks_the_cut():
    ax = plot_forest(["a", "b"], [0.5, 3.0], [0.2, 1.0], [0.8, 5.0], ["k", "r"],
                     limits=(-1.0, 2.0))
    cut = [ln for ln in ax.get_lines() if ln.get_marker() == ">"]
    assert len(cut) == 1 and list(cut[0].get_xdata()) == [2.0]  # only b's bar is cut
    assert max(max(ln.get_xdata()) for ln in ax.get_lines()) <= 2.0
    assert ax.get_xlim()[1] > 2.0
    plt.close("all")
